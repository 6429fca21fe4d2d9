#include "mogras/parallel/work_queue.hpp"

#include <mpi.h>

#include <limits>

#include "mogras/core/error.hpp"

namespace mogras::parallel {

namespace {
MPI_Comm as_mpi(void* h) {
  return reinterpret_cast<MPI_Comm>(h);
}
/// Added to the counter by stop(): far beyond any count, far from overflow.
constexpr std::int64_t kStopped = std::numeric_limits<std::int64_t>::max() / 4;
}  // namespace

struct WorkQueue::Impl {
  Comm comm;
  std::int64_t count = 0;
  MPI_Win win = MPI_WIN_NULL;
  std::int64_t* counter = nullptr;  // rank 0's memory, exposed in the window
  bool open = false;
};

WorkQueue::WorkQueue(const Comm& comm, std::int64_t count)
    : impl_(std::make_unique<Impl>(Impl{comm, count})) {
  MOGRAS_CHECK(count >= 0, "WorkQueue: negative count " << count);
  auto& s = *impl_;
  const MPI_Aint bytes = comm.is_root() ? static_cast<MPI_Aint>(sizeof(std::int64_t)) : 0;
  void* base = nullptr;
  if (MPI_Win_allocate(bytes, static_cast<int>(sizeof(std::int64_t)), MPI_INFO_NULL,
                       as_mpi(comm.native()), &base, &s.win) != MPI_SUCCESS)
    throw Error("WorkQueue: MPI_Win_allocate failed");
  s.counter = static_cast<std::int64_t*>(base);
  if (comm.is_root()) {
    MPI_Win_lock(MPI_LOCK_EXCLUSIVE, 0, 0, s.win);
    *s.counter = 0;
    MPI_Win_unlock(0, s.win);
  }
  MPI_Barrier(as_mpi(comm.native()));  // the counter is 0 before anyone draws
  MPI_Win_lock_all(MPI_MODE_NOCHECK, s.win);
  s.open = true;
}

WorkQueue::~WorkQueue() {
  auto& s = *impl_;
  if (s.open && s.comm.size() == 1) {
    MPI_Win_unlock_all(s.win);
    MPI_Win_free(&s.win);
  }
}

std::optional<std::int64_t> WorkQueue::next() {
  auto& s = *impl_;
  MOGRAS_CHECK(s.open, "WorkQueue::next after close");
  const std::int64_t one = 1;
  std::int64_t got = 0;
  MPI_Fetch_and_op(&one, &got, MPI_INT64_T, 0, 0, MPI_SUM, s.win);
  MPI_Win_flush(0, s.win);
  if (got < 0 || got >= s.count) return std::nullopt;
  return got;
}

void WorkQueue::stop() {
  auto& s = *impl_;
  MOGRAS_CHECK(s.open, "WorkQueue::stop after close");
  const std::int64_t add = kStopped;
  std::int64_t got = 0;
  MPI_Fetch_and_op(&add, &got, MPI_INT64_T, 0, 0, MPI_SUM, s.win);
  MPI_Win_flush(0, s.win);
  if (got >= kStopped) {  // stopped already: undo this addition's overflow risk
    const std::int64_t back = -kStopped;
    MPI_Fetch_and_op(&back, &got, MPI_INT64_T, 0, 0, MPI_SUM, s.win);
    MPI_Win_flush(0, s.win);
  }
}

void WorkQueue::close() {
  auto& s = *impl_;
  if (!s.open) return;
  MPI_Win_unlock_all(s.win);
  MPI_Win_free(&s.win);
  s.open = false;
}

}  // namespace mogras::parallel
