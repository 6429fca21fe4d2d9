#include "mogras/io/h5/read.hpp"

#include "h5_detail.hpp"

namespace mogras::io::h5 {

using detail::check;
using detail::owned;

namespace detail {

void read_rows_raw(const Dataset& ds, DType type, void* data, std::int64_t row_offset,
                   std::int64_t nrows) {
  const std::string& file = ds.file().name;
  if (ds.dtype() == DType::string || !converts_losslessly(ds.dtype(), type))
    fail_plain("read dataset as " + std::string(dtype_name(type)) + " (it holds " +
                   std::string(dtype_name(ds.dtype())) + ")",
               ds.path(), file);
  if (row_offset < 0 || nrows < 0 || row_offset + nrows > ds.rows())
    fail_plain("read rows [" + std::to_string(row_offset) + ", " +
                   std::to_string(row_offset + nrows) + ") of dataset (it has " +
                   std::to_string(ds.rows()) + " rows)",
               ds.path(), file);
  if (nrows == 0) return;
  if (ds.rank() == 0) {
    check(H5Dread(ds.id(), memory_type(type), H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "read dataset",
          ds);
    return;
  }
  std::vector<hsize_t> start(static_cast<std::size_t>(ds.rank()), 0);
  std::vector<hsize_t> count(ds.dims().begin(), ds.dims().end());
  start[0] = static_cast<hsize_t>(row_offset);
  count[0] = static_cast<hsize_t>(nrows);
  Handle fspace = owned(Kind::dataspace, H5Dget_space(ds.id()), "get dataspace of dataset", ds);
  check(H5Sselect_hyperslab(fspace.id(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                            nullptr),
        "select rows of dataset", ds);
  Handle mspace = owned(Kind::dataspace, H5Screate_simple(ds.rank(), count.data(), nullptr),
                        "create dataspace", ds);
  check(H5Dread(ds.id(), memory_type(type), mspace.id(), fspace.id(), H5P_DEFAULT, data),
        "read rows [" + std::to_string(row_offset) + ", " + std::to_string(row_offset + nrows) +
            ") of dataset",
        ds);
}

}  // namespace detail

std::vector<std::string> read_strings(const Dataset& ds) {
  if (ds.dtype() != DType::string || ds.rank() > 1)
    detail::fail_plain("read dataset as 1-D strings (it holds " +
                           std::string(dtype_name(ds.dtype())) + " of rank " +
                           std::to_string(ds.rank()) + ")",
                       ds.path(), ds.file().name);
  const auto n = static_cast<std::size_t>(ds.rows());
  std::vector<std::string> out;
  out.reserve(n);
  if (n == 0) return out;
  Handle ftype = owned(Kind::datatype, H5Dget_type(ds.id()), "get type of dataset", ds);
  const std::size_t size = ds.string_size();
  if (size > 0) {
    std::vector<char> buf(n * size);
    check(H5Dread(ds.id(), ftype.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), "read dataset",
          ds);
    for (std::size_t i = 0; i < n; ++i)
      out.push_back(detail::unpad(buf.data() + i * size, size, ftype.id()));
    return out;
  }
  Handle mem = owned(Kind::datatype, H5Tcopy(H5T_C_S1), "copy string type", ds);
  check(H5Tset_size(mem.id(), H5T_VARIABLE), "set string size", ds);
  check(H5Tset_cset(mem.id(), H5Tget_cset(ftype.id())), "set string character set", ds);
  std::vector<char*> ptrs(n, nullptr);
  check(H5Dread(ds.id(), mem.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()), "read dataset", ds);
  for (char* p : ptrs) out.emplace_back(p ? p : "");
  Handle space = owned(Kind::dataspace, H5Dget_space(ds.id()), "get dataspace of dataset", ds);
  check(H5Dvlen_reclaim(mem.id(), space.id(), H5P_DEFAULT, ptrs.data()),
        "free variable-length strings of dataset", ds);
  return out;
}

}  // namespace mogras::io::h5
