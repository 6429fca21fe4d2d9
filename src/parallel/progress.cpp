#include "mogras/parallel/progress.hpp"

#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <deque>
#include <thread>
#include <vector>

#include "mogras/core/log.hpp"
#include "mogras/core/timer.hpp"

namespace mogras::parallel {

namespace {
constexpr int kProgressTag = 7301;
MPI_Comm as_mpi(void* h) {
  return reinterpret_cast<MPI_Comm>(h);
}
}  // namespace

struct ProgressReporter::Impl {
  Comm comm;
  std::int64_t total;
  std::string what;
  double interval;
  Stopwatch clock;
  double last_print = 0.0;
  std::int64_t printed_done = -1;  // global_done at the last line printed
  std::int64_t local_done = 0;
  std::int64_t global_done = 0;          // rank 0 only
  std::deque<std::int64_t> send_values;  // stable addresses for pending Isends
  std::vector<MPI_Request> requests;

  void print() {
    const double t = clock.seconds();
    const double rate = t > 0 ? static_cast<double>(global_done) / t : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total - global_done) / rate : 0.0;
    char buf[160];
    std::snprintf(
        buf, sizeof buf, "progress: %lld / %lld %s (%.1f%%), %.2f %s/s, elapsed %.1f s, ETA %.1f s",
        static_cast<long long>(global_done), static_cast<long long>(total), what.c_str(),
        total > 0 ? 100.0 * static_cast<double>(global_done) / static_cast<double>(total) : 100.0,
        rate, what.c_str(), t, eta);
    log::info(buf);
    last_print = t;
    printed_done = global_done;
  }

  /// A line is due every `interval` seconds (a heartbeat even without news); with interval 0,
  /// at every change of the count.
  bool due() const {
    return clock.seconds() - last_print >= interval &&
           (interval > 0 || global_done != printed_done);
  }

  /// Receives every pending report; returns true if any arrived.
  bool drain() {
    bool any = false;
    for (;;) {
      int flag = 0;
      MPI_Status st;
      MPI_Iprobe(MPI_ANY_SOURCE, kProgressTag, as_mpi(comm.native()), &flag, &st);
      if (!flag) return any;
      std::int64_t n = 0;
      MPI_Recv(&n, 1, MPI_INT64_T, st.MPI_SOURCE, kProgressTag, as_mpi(comm.native()),
               MPI_STATUS_IGNORE);
      global_done += n;
      any = true;
    }
  }
};

ProgressReporter::ProgressReporter(const Comm& comm, std::int64_t total, std::string what,
                                   double interval_s)
    : impl_(std::make_unique<Impl>(
          Impl{comm, total, std::move(what), interval_s, {}, 0.0, -1, 0, 0, {}, {}})) {}

ProgressReporter::~ProgressReporter() {
  // finish() normally completed every request; on an exception path, free what is pending so
  // MPI does not hold on to dangling buffers.
  for (auto& r : impl_->requests)
    if (r != MPI_REQUEST_NULL) MPI_Request_free(&r);
}

void ProgressReporter::completed() {
  auto& s = *impl_;
  ++s.local_done;
  if (s.comm.is_root()) {
    ++s.global_done;
    poll();
    return;
  }
  s.send_values.push_back(1);
  MPI_Request req;
  MPI_Isend(&s.send_values.back(), 1, MPI_INT64_T, 0, kProgressTag, as_mpi(s.comm.native()), &req);
  s.requests.push_back(req);
}

void ProgressReporter::poll() {
  auto& s = *impl_;
  if (!s.comm.is_root()) return;
  s.drain();
  if (s.due()) s.print();
}

std::int64_t ProgressReporter::finish() {
  auto& s = *impl_;
  // Every unit done was reported exactly once; a stopped run (a signal) does fewer than
  // `total`, so rank 0 waits for the reported sum, not for the total.
  const std::int64_t done = s.comm.allreduce(s.local_done, Op::sum);
  if (s.comm.is_root()) {
    while (s.global_done < done) {
      if (!s.drain()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (s.printed_done != s.global_done) s.print();  // the final count, once
  } else if (!s.requests.empty()) {
    MPI_Waitall(static_cast<int>(s.requests.size()), s.requests.data(), MPI_STATUSES_IGNORE);
  }
  s.requests.clear();
  return done;
}

}  // namespace mogras::parallel
