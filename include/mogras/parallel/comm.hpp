#pragma once
// The one wrapper around an MPI communicator. Nothing outside parallel/ and io/h5 includes
// mpi.h except grasp's PETSc backend (docs/architecture.md); kernels receive a Comm (or
// nothing) instead of using MPI_COMM_WORLD.
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace mogras::parallel {

enum class Op { sum, min, max };

class Comm {
 public:
  /// The world communicator (MPI must be initialised).
  static Comm world();
  /// A communicator over this process alone (for tests and serial tools).
  static Comm self();

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool is_root() const { return rank_ == 0; }
  /// The MPI_Comm handle, as an opaque integer-sized value for the HDF5 layer.
  void* native() const { return handle_; }

  void barrier() const;
  [[noreturn]] void abort(int code) const;

  double allreduce(double v, Op op) const;
  std::int64_t allreduce(std::int64_t v, Op op) const;
  void allreduce_inplace(std::span<double> v, Op op) const;
  void allreduce_inplace(std::span<std::int64_t> v, Op op) const;
  /// Exclusive prefix sum (rank 0 gets 0).
  std::int64_t exscan(std::int64_t v) const;

  /// Broadcast raw bytes from root; `bytes` is resized on non-root ranks.
  void broadcast_bytes(std::vector<std::uint8_t>& bytes, int root = 0) const;
  void broadcast(std::string& s, int root = 0) const;
  template <class T>
  void broadcast(T& pod, int root = 0) const {
    static_assert(std::is_trivially_copyable_v<T>);
    broadcast_raw(&pod, sizeof(T), root);
  }

  /// Gather variable-length byte blocks to root; on root, result[r] is rank r's block.
  std::vector<std::vector<std::uint8_t>> gatherv_bytes(std::span<const std::uint8_t> mine,
                                                       int root = 0) const;
  /// Gather one value per rank to every rank.
  std::vector<std::int64_t> allgather(std::int64_t v) const;
  /// Personalised all-to-all: send[r] goes to rank r; returns what each rank sent here.
  std::vector<std::vector<std::uint8_t>> alltoallv_bytes(
      const std::vector<std::vector<std::uint8_t>>& send) const;

 private:
  Comm(void* handle, int rank, int size) : handle_(handle), rank_(rank), size_(size) {}
  void broadcast_raw(void* data, std::size_t n, int root) const;
  void* handle_;
  int rank_;
  int size_;
};

/// Initialises MPI (with thread support for OpenMP regions that do not call MPI) and
/// finalises it on destruction. Exactly one lives in main() and in the MPI test main.
class Environment {
 public:
  Environment(int& argc, char**& argv);
  ~Environment();
  Environment(const Environment&) = delete;
  Environment& operator=(const Environment&) = delete;
};

}  // namespace mogras::parallel
