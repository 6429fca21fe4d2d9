#include "mogras/parallel/comm.hpp"

#include <mpi.h>

#include <limits>

#include "mogras/core/error.hpp"

namespace mogras::parallel {

namespace {
MPI_Comm as_mpi(void* h) {
  return reinterpret_cast<MPI_Comm>(h);
}
MPI_Op as_mpi(Op op) {
  switch (op) {
    case Op::sum:
      return MPI_SUM;
    case Op::min:
      return MPI_MIN;
    case Op::max:
      return MPI_MAX;
  }
  return MPI_SUM;
}
void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) {
    char buf[MPI_MAX_ERROR_STRING];
    int len = 0;
    MPI_Error_string(rc, buf, &len);
    throw Error(std::string("MPI call failed: ") + what + ": " + std::string(buf, len));
  }
}
int to_int_count(std::size_t n) {
  MOGRAS_CHECK(n <= static_cast<std::size_t>(std::numeric_limits<int>::max()),
               "message of " << n << " bytes exceeds MPI's int count");
  return static_cast<int>(n);
}
}  // namespace

Comm Comm::world() {
  int r = 0, s = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return Comm(reinterpret_cast<void*>(MPI_COMM_WORLD), r, s);
}

Comm Comm::self() {
  return Comm(reinterpret_cast<void*>(MPI_COMM_SELF), 0, 1);
}

void Comm::barrier() const {
  check(MPI_Barrier(as_mpi(handle_)), "MPI_Barrier");
}

void Comm::abort(int code) const {
  MPI_Abort(as_mpi(handle_), code);
  std::abort();
}

double Comm::allreduce(double v, Op op) const {
  double out = 0;
  check(MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, as_mpi(op), as_mpi(handle_)), "MPI_Allreduce");
  return out;
}

std::int64_t Comm::allreduce(std::int64_t v, Op op) const {
  std::int64_t out = 0;
  check(MPI_Allreduce(&v, &out, 1, MPI_INT64_T, as_mpi(op), as_mpi(handle_)), "MPI_Allreduce");
  return out;
}

void Comm::allreduce_inplace(std::span<double> v, Op op) const {
  check(MPI_Allreduce(MPI_IN_PLACE, v.data(), to_int_count(v.size()), MPI_DOUBLE, as_mpi(op),
                      as_mpi(handle_)),
        "MPI_Allreduce");
}

void Comm::allreduce_inplace(std::span<std::int64_t> v, Op op) const {
  check(MPI_Allreduce(MPI_IN_PLACE, v.data(), to_int_count(v.size()), MPI_INT64_T, as_mpi(op),
                      as_mpi(handle_)),
        "MPI_Allreduce");
}

std::int64_t Comm::exscan(std::int64_t v) const {
  std::int64_t out = 0;
  check(MPI_Exscan(&v, &out, 1, MPI_INT64_T, MPI_SUM, as_mpi(handle_)), "MPI_Exscan");
  return rank_ == 0 ? 0 : out;  // MPI leaves rank 0's result undefined
}

void Comm::broadcast_raw(void* data, std::size_t n, int root) const {
  check(MPI_Bcast(data, to_int_count(n), MPI_BYTE, root, as_mpi(handle_)), "MPI_Bcast");
}

void Comm::broadcast_bytes(std::vector<std::uint8_t>& bytes, int root) const {
  std::uint64_t n = bytes.size();
  broadcast_raw(&n, sizeof n, root);
  if (rank_ != root) bytes.resize(n);
  if (n > 0) broadcast_raw(bytes.data(), n, root);
}

void Comm::broadcast(std::string& s, int root) const {
  std::vector<std::uint8_t> b(s.begin(), s.end());
  broadcast_bytes(b, root);
  if (rank_ != root) s.assign(b.begin(), b.end());
}

std::vector<std::vector<std::uint8_t>> Comm::gatherv_bytes(std::span<const std::uint8_t> mine,
                                                           int root) const {
  int n = to_int_count(mine.size());
  std::vector<int> counts(rank_ == root ? size_ : 0);
  check(MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, root, as_mpi(handle_)), "MPI_Gather");
  std::vector<int> displs(counts.size());
  std::size_t total = 0;
  for (std::size_t r = 0; r < counts.size(); ++r) {
    displs[r] = to_int_count(total);
    total += static_cast<std::size_t>(counts[r]);
  }
  std::vector<std::uint8_t> all(total);
  check(MPI_Gatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE,
                    root, as_mpi(handle_)),
        "MPI_Gatherv");
  std::vector<std::vector<std::uint8_t>> out(counts.size());
  for (std::size_t r = 0; r < counts.size(); ++r)
    out[r].assign(all.begin() + displs[r], all.begin() + displs[r] + counts[r]);
  return out;
}

std::vector<std::int64_t> Comm::allgather(std::int64_t v) const {
  std::vector<std::int64_t> out(static_cast<std::size_t>(size_));
  check(MPI_Allgather(&v, 1, MPI_INT64_T, out.data(), 1, MPI_INT64_T, as_mpi(handle_)),
        "MPI_Allgather");
  return out;
}

std::vector<std::vector<std::uint8_t>> Comm::alltoallv_bytes(
    const std::vector<std::vector<std::uint8_t>>& send) const {
  MOGRAS_CHECK(static_cast<int>(send.size()) == size_,
               "alltoallv_bytes needs one block per rank, got " << send.size());
  std::vector<int> scount(size_), sdispl(size_), rcount(size_), rdispl(size_);
  std::size_t stotal = 0;
  for (int r = 0; r < size_; ++r) {
    scount[r] = to_int_count(send[r].size());
    sdispl[r] = to_int_count(stotal);
    stotal += send[r].size();
  }
  check(MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, as_mpi(handle_)),
        "MPI_Alltoall");
  std::size_t rtotal = 0;
  for (int r = 0; r < size_; ++r) {
    rdispl[r] = to_int_count(rtotal);
    rtotal += static_cast<std::size_t>(rcount[r]);
  }
  std::vector<std::uint8_t> sbuf(stotal), rbuf(rtotal);
  for (int r = 0; r < size_; ++r)
    if (!send[r].empty()) std::memcpy(sbuf.data() + sdispl[r], send[r].data(), send[r].size());
  check(MPI_Alltoallv(sbuf.data(), scount.data(), sdispl.data(), MPI_BYTE, rbuf.data(),
                      rcount.data(), rdispl.data(), MPI_BYTE, as_mpi(handle_)),
        "MPI_Alltoallv");
  std::vector<std::vector<std::uint8_t>> out(size_);
  for (int r = 0; r < size_; ++r)
    out[r].assign(rbuf.begin() + rdispl[r], rbuf.begin() + rdispl[r] + rcount[r]);
  return out;
}

Environment::Environment(int& argc, char**& argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
}

Environment::~Environment() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}

}  // namespace mogras::parallel
