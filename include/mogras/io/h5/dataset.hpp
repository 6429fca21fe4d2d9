#pragma once
// Chunked datasets of rank 1 (rows), 2 (rows x columns) or more (rows of a fixed shape,
// create_dataset_shaped) of a numeric type or fixed-length
// UTF-8 strings, optionally deflate-compressed. Rows are extendible (maximum H5S_UNLIMITED) so
// that empty datasets and chunks larger than the data are allowed. In a parallel file the
// creation is collective: every rank passes the same arguments. Writes: write.hpp; reads:
// read.hpp.
// The HDF5 layer: docs/architecture.md (io/h5); the file mogras writes: docs/output-format.md.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mogras/io/h5/group.hpp"
#include "mogras/io/h5/types.hpp"

namespace mogras::io::h5 {

/// Column count that asks for a 1-D dataset (rows only).
inline constexpr std::int64_t one_dim = 0;

struct DatasetOptions {
  /// Rows per chunk; 0 picks about `chunk_bytes` per chunk (never more rows than the data).
  std::int64_t chunk_rows = 0;
  std::size_t chunk_bytes = std::size_t{1} << 20;
  /// Deflate level 0 (no compression) .. 9. In parallel files compressed datasets are only
  /// written collectively (which is what write.hpp always does).
  int deflate = 0;
  /// Byte-shuffle before deflate (ignored without deflate).
  bool shuffle = true;
  /// Value of never-written elements (converted to the element type); HDF5's 0 if unset.
  std::optional<double> fill_value;
  /// Written as the `units` / `description` attributes when not empty.
  std::string units;
  std::string description;
};

class Dataset : public Object {
 public:
  /// Wraps an open dataset handle (reads its type and shape).
  Dataset(Handle handle, FileInfo file, std::string path);

  DType dtype() const { return dtype_; }
  /// Bytes per element of a string dataset (0 for variable-length strings).
  std::size_t string_size() const { return string_size_; }
  int rank() const { return static_cast<int>(dims_.size()); }
  /// Current extent (as of opening or creation).
  const std::vector<std::int64_t>& dims() const { return dims_; }
  std::int64_t rows() const { return dims_.empty() ? 1 : dims_[0]; }
  /// Elements per row: the product of dims[1..] (dims[1] for rank 2, 1 for rank 0 or 1).
  std::int64_t columns() const;
  /// Rows per chunk (0 if not chunked) and deflate level (0 if none).
  std::int64_t chunk_rows() const { return chunk_rows_; }
  int deflate_level() const { return deflate_; }

 private:
  DType dtype_ = DType::u8;
  std::size_t string_size_ = 0;
  std::vector<std::int64_t> dims_;
  std::int64_t chunk_rows_ = 0;
  int deflate_ = 0;
};

/// Creates dataset `name` (a path relative to `parent`, intermediate groups are created) with
/// `rows` rows and `cols` columns (`one_dim` for rank 1). `string_size` is the bytes per
/// element for DType::string (at least 1). Throws h5::Error if it exists.
Dataset create_dataset(const Group& parent, const std::string& name, DType type, std::int64_t rows,
                       std::int64_t cols, const DatasetOptions& options = {},
                       std::size_t string_size = 0);

template <Numeric T>
Dataset create_dataset(const Group& parent, const std::string& name, std::int64_t rows,
                       std::int64_t cols, const DatasetOptions& options = {}) {
  return create_dataset(parent, name, dtype_of<T>(), rows, cols, options);
}

/// A numeric dataset of `rows` rows, each of shape `row_shape` (rank 1 + row_shape.size();
/// e.g. {H, W} for rows of H x W images, row-major). Chunks hold whole rows; rows are
/// extendible as above. Written with write_rows (columns = the product of row_shape) or
/// write_distributed_shaped (write.hpp).
Dataset create_dataset_shaped(const Group& parent, const std::string& name, DType type,
                              std::int64_t rows, const std::vector<std::int64_t>& row_shape,
                              const DatasetOptions& options = {});

/// A 1-D dataset of fixed-length UTF-8 strings of `string_size` bytes (null-padded).
inline Dataset create_string_dataset(const Group& parent, const std::string& name,
                                     std::int64_t rows, std::size_t string_size,
                                     const DatasetOptions& options = {}) {
  return create_dataset(parent, name, DType::string, rows, one_dim, options, string_size);
}

}  // namespace mogras::io::h5
