#pragma once
// Dynamic distribution of units of work over the ranks (docs/architecture.md, step 3): a
// counter that rank 0 exposes through MPI one-sided communication, advanced by an atomic
// fetch-and-add from whichever rank is free. No dispatcher process and no message per unit;
// a rank asks for its next unit only when it has finished the last one, so a rank that drew
// cheap units simply draws more. Which rank computes a unit never decides a result (the
// output is in catalogue order), so the dataset does not depend on the schedule.
//
// Progress: on one node the counter lives in shared memory (Open MPI's osc/sm) and every
// fetch completes at once; across nodes, a network without hardware atomics may complete a
// fetch only when rank 0 next enters MPI, i.e. after rank 0's current unit.
#include <cstdint>
#include <memory>
#include <optional>

#include "mogras/parallel/comm.hpp"

namespace mogras::parallel {

class WorkQueue {
 public:
  /// Collective: units 0 .. count-1.
  WorkQueue(const Comm& comm, std::int64_t count);
  /// Frees the window if close() was not called and nothing can wait for this rank (one
  /// rank); otherwise leaves it to MPI's end (an error path: a collective free could hang).
  ~WorkQueue();
  WorkQueue(const WorkQueue&) = delete;
  WorkQueue& operator=(const WorkQueue&) = delete;

  /// The next unit not yet handed out to any rank, or nothing when all are handed out or the
  /// queue was stopped. Each unit is handed out exactly once over all ranks.
  std::optional<std::int64_t> next();
  /// From now on every rank's next() returns nothing (units already handed out stay with
  /// their ranks). Not collective; any rank, any number of times.
  void stop();
  /// Collective: releases the window. next() and stop() must not be called afterwards.
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mogras::parallel
