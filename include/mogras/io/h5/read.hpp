#pragma once
// Reading datasets into memory. Reads are independent (each rank reads what it asks for); in
// a parallel file every rank still makes the same calls because metadata reads are collective.
// The stored type must convert losslessly to the requested T (int16 -> int64, float -> double,
// ...), otherwise h5::Error names both types.
// The HDF5 layer: docs/architecture.md (io/h5); the file mogras writes: docs/output-format.md.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "mogras/io/h5/dataset.hpp"

namespace mogras::io::h5 {

template <Numeric T>
struct Array {
  std::vector<T> values;           ///< row-major
  std::vector<std::int64_t> dims;  ///< the dataset's extent
  std::int64_t rows() const { return dims.empty() ? 1 : dims[0]; }
  std::int64_t cols() const { return rows() > 0 ? std::int64_t(values.size()) / rows() : 0; }
  const T& at(std::int64_t r, std::int64_t c = 0) const {
    return values[static_cast<std::size_t>(r * cols() + c)];
  }
};

namespace detail {
void read_rows_raw(const Dataset& ds, DType type, void* data, std::int64_t row_offset,
                   std::int64_t nrows);
}  // namespace detail

/// Rows [row_offset, row_offset + nrows), row-major.
template <Numeric T>
std::vector<T> read_rows(const Dataset& ds, std::int64_t row_offset, std::int64_t nrows) {
  std::vector<T> out(static_cast<std::size_t>(nrows > 0 ? nrows * ds.columns() : 0));
  detail::read_rows_raw(ds, dtype_of<T>(), out.data(), row_offset, nrows);
  return out;
}

template <Numeric T>
Array<T> read_all(const Dataset& ds) {
  return Array<T>{read_rows<T>(ds, 0, ds.rows()), ds.dims()};
}

/// Every value of the dataset `name` of `group`, row-major (read_all's values).
template <Numeric T>
std::vector<T> read_column(const Group& group, const std::string& name) {
  return read_all<T>(group.open_dataset(name)).values;
}

/// Every element of a 1-D string dataset (fixed- or variable-length), padding stripped.
std::vector<std::string> read_strings(const Dataset& ds);

}  // namespace mogras::io::h5
