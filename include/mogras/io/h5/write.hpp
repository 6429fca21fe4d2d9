#pragma once
// Writing rows of a dataset. On a parallel file every write is collective (H5FD_MPIO_COLLECTIVE):
// each rank passes its own contiguous block of rows (possibly none) and all ranks must call.
// Argument checks are agreed on by all ranks first, so a bad call throws everywhere instead of
// hanging. The returned report says which I/O HDF5 really did (H5Pget_mpio_actual_io_mode).
// The HDF5 layer: docs/architecture.md (io/h5); the file mogras writes: docs/output-format.md.
#include <cstdint>
#include <ranges>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "mogras/io/h5/dataset.hpp"

namespace mogras::parallel {
class Comm;
}

namespace mogras::io::h5 {

/// Mirrors H5D_mpio_actual_io_mode_t, plus `serial` for files without the MPI-IO driver.
enum class IoMode {
  serial,
  no_collective,
  chunk_independent,
  chunk_collective,
  chunk_mixed,
  contiguous_collective
};
std::string_view io_mode_name(IoMode m);

struct WriteReport {
  IoMode mode = IoMode::serial;
  /// H5Pget_mpio_no_collective_cause bit masks (H5D_MPIO_* causes; 0 when collective).
  std::uint32_t local_no_collective_cause = 0;
  std::uint32_t global_no_collective_cause = 0;
  bool collective() const {
    return mode == IoMode::chunk_collective || mode == IoMode::contiguous_collective;
  }
  /// "chunk_collective", or the mode followed by the decoded causes.
  std::string describe() const;
};

/// The report of this process's most recent write (any dataset).
WriteReport last_write_report();

template <class R>
concept NumericRange = std::ranges::contiguous_range<R> && std::ranges::sized_range<R> &&
    Numeric<std::remove_cv_t<std::ranges::range_value_t<R>>>;

namespace detail {
WriteReport write_rows_raw(const parallel::Comm& comm, const Dataset& ds, DType type,
                           const void* data, std::size_t n, std::int64_t row_offset,
                           std::int64_t nrows_local, std::int64_t ncols);
}  // namespace detail

/// Writes `nrows_local` rows of `ncols` elements (the dataset's columns; 1 or 0 for a 1-D
/// dataset) from `local` at row `row_offset`. The element type must equal the dataset's.
template <NumericRange R>
WriteReport write_rows(const parallel::Comm& comm, const Dataset& ds, const R& local,
                       std::int64_t row_offset, std::int64_t nrows_local, std::int64_t ncols) {
  using T = std::remove_cv_t<std::ranges::range_value_t<R>>;
  return detail::write_rows_raw(comm, ds, dtype_of<T>(), std::ranges::data(local),
                                std::ranges::size(local), row_offset, nrows_local, ncols);
}

/// Writes strings into rows [row_offset, row_offset + local.size()) of a string dataset; each
/// must fit the dataset's string size and contain no NUL byte.
WriteReport write_string_rows(const parallel::Comm& comm, const Dataset& ds,
                              std::span<const std::string> local, std::int64_t row_offset);

struct DistributedWrite {
  Dataset dataset;
  WriteReport report;
  std::int64_t row_offset = 0;   ///< first global row of this rank
  std::int64_t global_rows = 0;  ///< rows over all ranks
};

namespace detail {
DistributedWrite write_distributed_raw(const parallel::Comm& comm, const Group& parent,
                                       const std::string& name, DType type, const void* data,
                                       std::size_t n, std::int64_t ncols,
                                       const DatasetOptions& options);
}  // namespace detail

/// Creates `name` under `parent` holding every rank's rows in rank order (global row count by
/// allreduce, this rank's offset by exscan) and writes them collectively. `ncols` is
/// `one_dim` for a 1-D dataset, otherwise the columns per row (local.size() must divide).
template <NumericRange R>
DistributedWrite write_distributed(const parallel::Comm& comm, const Group& parent,
                                   const std::string& name, const R& local, std::int64_t ncols,
                                   const DatasetOptions& options = {}) {
  using T = std::remove_cv_t<std::ranges::range_value_t<R>>;
  return detail::write_distributed_raw(comm, parent, name, dtype_of<T>(), std::ranges::data(local),
                                       std::ranges::size(local), ncols, options);
}

namespace detail {
DistributedWrite write_distributed_shaped_raw(const parallel::Comm& comm, const Group& parent,
                                              const std::string& name, DType type, const void* data,
                                              std::size_t n,
                                              const std::vector<std::int64_t>& row_shape,
                                              const DatasetOptions& options);
}  // namespace detail

/// The same for rows of shape `row_shape` (create_dataset_shaped): a dataset of rank
/// 1 + row_shape.size(); local.size() must be a multiple of the product of row_shape.
template <NumericRange R>
DistributedWrite write_distributed_shaped(const parallel::Comm& comm, const Group& parent,
                                          const std::string& name, const R& local,
                                          const std::vector<std::int64_t>& row_shape,
                                          const DatasetOptions& options = {}) {
  using T = std::remove_cv_t<std::ranges::range_value_t<R>>;
  return detail::write_distributed_shaped_raw(comm, parent, name, dtype_of<T>(),
                                              std::ranges::data(local), std::ranges::size(local),
                                              row_shape, options);
}

/// The same for per-row strings (e.g. ids): a 1-D fixed-length string dataset whose string
/// size is the longest string over all ranks (at least 1 byte).
DistributedWrite write_distributed_strings(const parallel::Comm& comm, const Group& parent,
                                           const std::string& name,
                                           std::span<const std::string> local,
                                           const DatasetOptions& options = {});

}  // namespace mogras::io::h5
