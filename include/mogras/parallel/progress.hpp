#pragma once
// Global progress of a distribution of work over the ranks. Every rank calls `completed()` after
// each unit of work; other ranks post a small non-blocking message to rank 0, which drains them
// whenever it calls `poll()` (between its own units) and prints
// "done / total, rate, ETA" at most once per interval. `finish()` is collective.
// The interval is run.progress_interval (docs/configuration.md).
#include <cstdint>
#include <memory>
#include <string>

#include "mogras/parallel/comm.hpp"

namespace mogras::parallel {

class ProgressReporter {
 public:
  /// `total` units over all ranks; `what` names them in messages ("scenes").
  ProgressReporter(const Comm& comm, std::int64_t total, std::string what, double interval_s);
  ~ProgressReporter();
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  /// This rank finished one more unit.
  void completed();
  /// Rank 0: receive pending reports and print a line if the interval has passed.
  void poll();
  /// Collective: the global number of completed units (at most `total`: a stopped run does
  /// fewer) is summed, rank 0 receives every report and prints the final count, the others
  /// complete their outstanding sends. Returns that number.
  std::int64_t finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mogras::parallel
