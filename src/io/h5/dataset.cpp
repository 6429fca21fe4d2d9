#include "mogras/io/h5/dataset.hpp"

#include <algorithm>

#include "h5_detail.hpp"
#include "mogras/io/h5/attribute.hpp"

namespace mogras::io::h5 {

using detail::check;
using detail::check_id;
using detail::owned;

Dataset::Dataset(Handle handle, FileInfo file, std::string path)
    : Object(std::move(handle), std::move(file), std::move(path)) {
  Handle type = owned(Kind::datatype, H5Dget_type(id()), "get type of dataset", *this);
  dtype_ = detail::classify(type.id(), &string_size_, *this);
  Handle space = owned(Kind::dataspace, H5Dget_space(id()), "get dataspace of dataset", *this);
  const int rank = H5Sget_simple_extent_ndims(space.id());
  check(rank, "get rank of dataset", *this);
  std::vector<hsize_t> d(static_cast<std::size_t>(rank));
  check(H5Sget_simple_extent_dims(space.id(), d.data(), nullptr), "get extent of dataset", *this);
  dims_.assign(d.begin(), d.end());

  Handle dcpl =
      owned(Kind::plist, H5Dget_create_plist(id()), "get creation list of dataset", *this);
  if (H5Pget_layout(dcpl.id()) == H5D_CHUNKED && rank > 0) {
    std::vector<hsize_t> c(static_cast<std::size_t>(rank));
    check(H5Pget_chunk(dcpl.id(), rank, c.data()), "get chunk shape of dataset", *this);
    chunk_rows_ = static_cast<std::int64_t>(c[0]);
  }
  const int nfilters = H5Pget_nfilters(dcpl.id());
  check(nfilters, "count filters of dataset", *this);
  for (int i = 0; i < nfilters; ++i) {
    unsigned flags = 0, config = 0;
    std::size_t nvalues = 4;
    unsigned values[4] = {0, 0, 0, 0};
    char name[64];
    const H5Z_filter_t f = H5Pget_filter2(dcpl.id(), static_cast<unsigned>(i), &flags, &nvalues,
                                          values, sizeof name, name, &config);
    check(f < 0 ? -1 : 0, "get filter of dataset", *this);
    if (f == H5Z_FILTER_DEFLATE && nvalues >= 1) deflate_ = static_cast<int>(values[0]);
  }
}

std::int64_t Dataset::columns() const {
  std::int64_t c = 1;
  for (std::size_t i = 1; i < dims_.size(); ++i) c *= dims_[i];
  return c;
}

namespace {

Dataset create_impl(const Group& parent, const std::string& name, DType type, std::int64_t rows,
                    const std::vector<std::int64_t>& row_shape, const DatasetOptions& options,
                    std::size_t string_size) {
  const std::string full = parent.child_path(name);
  const std::string& file = parent.file().name;
  auto bad = [&](const std::string& why) {
    detail::fail_plain("create dataset (" + why + ")", full, file);
  };
  std::string shape_text = std::to_string(rows);
  bool negative = rows < 0;
  for (const std::int64_t d : row_shape) {
    shape_text += " x " + std::to_string(d);
    negative = negative || d < 0;
  }
  if (negative) bad("negative shape " + shape_text);
  if (options.deflate < 0 || options.deflate > 9)
    bad("deflate level " + std::to_string(options.deflate) + " is not in 0..9");
  if (options.chunk_rows < 0) bad("negative chunk_rows");
  if (type == DType::string && string_size == 0) bad("string size 0");
  if (type == DType::string && !row_shape.empty()) bad("string datasets are 1-D");
  if (type == DType::string && options.fill_value) bad("string datasets take no fill value");
  if (options.deflate > 0 && H5Zfilter_avail(H5Z_FILTER_DEFLATE) <= 0)
    bad("the deflate filter is not available in this HDF5");

  const int rank = 1 + static_cast<int>(row_shape.size());
  std::vector<hsize_t> dims{static_cast<hsize_t>(rows)}, maxdims{H5S_UNLIMITED};
  std::size_t per_row = 1;
  for (const std::int64_t d : row_shape) {
    dims.push_back(static_cast<hsize_t>(d));
    maxdims.push_back(static_cast<hsize_t>(d));
    per_row *= static_cast<std::size_t>(d);
  }
  const std::size_t elem = type == DType::string ? string_size : dtype_size(type);
  const std::size_t row_bytes = elem * per_row;
  std::int64_t chunk = options.chunk_rows;
  if (chunk == 0)
    chunk = static_cast<std::int64_t>(
        std::max<std::size_t>(1, options.chunk_bytes / std::max<std::size_t>(row_bytes, 1)));
  chunk = std::min(chunk, std::max<std::int64_t>(rows, 1));
  if (static_cast<double>(chunk) * static_cast<double>(row_bytes) >= 4294967296.0)
    bad("a chunk of " + std::to_string(chunk) + " rows of " + std::to_string(row_bytes) +
        " bytes exceeds HDF5's 4 GiB chunk limit");
  std::vector<hsize_t> chunk_dims = dims;
  chunk_dims[0] = static_cast<hsize_t>(chunk);

  Handle space(Kind::dataspace, check_id(H5Screate_simple(rank, dims.data(), maxdims.data()),
                                         "create dataspace", full, file));
  Handle dcpl(Kind::plist,
              check_id(H5Pcreate(H5P_DATASET_CREATE), "create creation list", full, file));
  check(H5Pset_chunk(dcpl.id(), rank, chunk_dims.data()), "set chunk shape", full, file);
  if (options.deflate > 0) {
    if (options.shuffle) check(H5Pset_shuffle(dcpl.id()), "set shuffle filter", full, file);
    check(H5Pset_deflate(dcpl.id(), static_cast<unsigned>(options.deflate)), "set deflate filter",
          full, file);
  }
  if (options.fill_value) {
    const double v = *options.fill_value;
    check(H5Pset_fill_value(dcpl.id(), H5T_NATIVE_DOUBLE, &v), "set fill value", full, file);
  }
  Handle lcpl(Kind::plist,
              check_id(H5Pcreate(H5P_LINK_CREATE), "create link property list", full, file));
  check(H5Pset_create_intermediate_group(lcpl.id(), 1), "set intermediate group creation", full,
        file);
  Handle strtype;
  const hid_t ftype = type == DType::string ? (strtype = detail::string_type(string_size)).id()
                                            : detail::file_type(type);
  const hid_t d =
      H5Dcreate2(parent.id(), name.c_str(), ftype, space.id(), lcpl.id(), dcpl.id(), H5P_DEFAULT);
  Dataset ds(Handle(Kind::dataset, check_id(d, "create dataset", full, file)), parent.file(), full);
  describe(ds, options.units, options.description);
  return ds;
}

}  // namespace

Dataset create_dataset(const Group& parent, const std::string& name, DType type, std::int64_t rows,
                       std::int64_t cols, const DatasetOptions& options, std::size_t string_size) {
  std::vector<std::int64_t> row_shape;
  if (cols != one_dim) row_shape.push_back(cols);
  return create_impl(parent, name, type, rows, row_shape, options, string_size);
}

Dataset create_dataset_shaped(const Group& parent, const std::string& name, DType type,
                              std::int64_t rows, const std::vector<std::int64_t>& row_shape,
                              const DatasetOptions& options) {
  return create_impl(parent, name, type, rows, row_shape, options, 0);
}

}  // namespace mogras::io::h5
