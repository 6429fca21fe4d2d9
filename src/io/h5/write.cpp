#include "mogras/io/h5/write.hpp"

#include <algorithm>
#include <cstring>

#include "h5_detail.hpp"
#include "mogras/parallel/comm.hpp"

namespace mogras::io::h5 {

using detail::check;
using detail::owned;

namespace {

thread_local WriteReport g_last_report;

IoMode from_hdf5(H5D_mpio_actual_io_mode_t m) {
  switch (m) {
    case H5D_MPIO_NO_COLLECTIVE:
      return IoMode::no_collective;
    case H5D_MPIO_CHUNK_INDEPENDENT:
      return IoMode::chunk_independent;
    case H5D_MPIO_CHUNK_COLLECTIVE:
      return IoMode::chunk_collective;
    case H5D_MPIO_CHUNK_MIXED:
      return IoMode::chunk_mixed;
    case H5D_MPIO_CONTIGUOUS_COLLECTIVE:
      return IoMode::contiguous_collective;
  }
  return IoMode::no_collective;
}

/// The communicator must be the file's (serial files: one rank). Checked locally: with a
/// mismatched communicator no collective agreement is possible.
void check_comm(const parallel::Comm& comm, const FileInfo& f, const std::string& action,
                const std::string& object) {
  if (!f.parallel && comm.size() != 1)
    detail::fail_plain(action + " (a serially opened file takes a one-rank communicator, got " +
                           std::to_string(comm.size()) + " ranks)",
                       object, f.name);
  if (f.parallel && comm.size() != f.comm_size)
    detail::fail_plain(action + " (communicator of " + std::to_string(comm.size()) +
                           " ranks, the file was opened on " + std::to_string(f.comm_size) + ")",
                       object, f.name);
}

/// Throws on every rank when any rank has a non-empty `reason`, so that no rank enters a
/// collective call the others skip.
void agree(const parallel::Comm& comm, const std::string& reason, const std::string& action,
           const std::string& object, const std::string& file) {
  const std::int64_t mine = reason.empty() ? 0 : 1;
  const std::int64_t any = comm.size() > 1 ? comm.allreduce(mine, parallel::Op::max) : mine;
  if (any != 0)
    detail::fail_plain(
        action + " (" + (mine ? reason : std::string("invalid arguments on another rank")) + ")",
        object, file);
}

std::string check_rows(const Dataset& ds, std::int64_t row_offset, std::int64_t nrows) {
  if (!ds.file().writable) return "the file is open read-only";
  if (ds.rank() < 1)
    return "dataset of rank " + std::to_string(ds.rank()) + ", rows are written to rank >= 1";
  if (row_offset < 0 || nrows < 0)
    return "negative row offset " + std::to_string(row_offset) + " or count " +
           std::to_string(nrows);
  if (row_offset + nrows > ds.rows())
    return "rows [" + std::to_string(row_offset) + ", " + std::to_string(row_offset + nrows) +
           ") exceed the dataset's " + std::to_string(ds.rows()) + " rows";
  return "";
}

/// Selects this rank's rows (or nothing) and writes them, collectively on a parallel file.
WriteReport write_block(const Dataset& ds, hid_t memtype, const void* data, std::int64_t row_offset,
                        std::int64_t nrows) {
  const int rank = ds.rank();
  std::vector<hsize_t> start(static_cast<std::size_t>(rank), 0);
  std::vector<hsize_t> count(ds.dims().begin(), ds.dims().end());
  start[0] = static_cast<hsize_t>(row_offset);
  count[0] = static_cast<hsize_t>(nrows);
  Handle fspace = owned(Kind::dataspace, H5Dget_space(ds.id()), "get dataspace of dataset", ds);
  Handle mspace =
      owned(Kind::dataspace, H5Screate_simple(rank, count.data(), nullptr), "create dataspace", ds);
  if (nrows > 0) {
    check(H5Sselect_hyperslab(fspace.id(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                              nullptr),
          "select rows of dataset", ds);
  } else {
    check(H5Sselect_none(fspace.id()), "select no rows of dataset", ds);
    check(H5Sselect_none(mspace.id()), "select no rows of dataset", ds);
  }
  Handle dxpl = owned(Kind::plist, H5Pcreate(H5P_DATASET_XFER), "create transfer list", ds);
  const bool parallel = ds.file().parallel;
  if (parallel)
    check(H5Pset_dxpl_mpio(dxpl.id(), H5FD_MPIO_COLLECTIVE), "set collective transfer", ds);
  static const std::uint64_t dummy = 0;  // HDF5 wants a buffer even for an empty selection
  check(H5Dwrite(ds.id(), memtype, mspace.id(), fspace.id(), dxpl.id(), data ? data : &dummy),
        "write rows [" + std::to_string(row_offset) + ", " + std::to_string(row_offset + nrows) +
            ") of dataset",
        ds);
  WriteReport r;
  if (parallel) {
    H5D_mpio_actual_io_mode_t mode = H5D_MPIO_NO_COLLECTIVE;
    check(H5Pget_mpio_actual_io_mode(dxpl.id(), &mode), "get actual I/O mode", ds);
    check(H5Pget_mpio_no_collective_cause(dxpl.id(), &r.local_no_collective_cause,
                                          &r.global_no_collective_cause),
          "get no-collective cause", ds);
    r.mode = from_hdf5(mode);
  }
  g_last_report = r;
  return r;
}

}  // namespace

std::string_view io_mode_name(IoMode m) {
  switch (m) {
    case IoMode::serial:
      return "serial";
    case IoMode::no_collective:
      return "no_collective";
    case IoMode::chunk_independent:
      return "chunk_independent";
    case IoMode::chunk_collective:
      return "chunk_collective";
    case IoMode::chunk_mixed:
      return "chunk_mixed";
    case IoMode::contiguous_collective:
      return "contiguous_collective";
  }
  return "?";
}

std::string WriteReport::describe() const {
  std::string s(io_mode_name(mode));
  const std::uint32_t causes = local_no_collective_cause | global_no_collective_cause;
  if (causes == 0) return s;
  static const std::pair<std::uint32_t, const char*> names[] = {
      {H5D_MPIO_SET_INDEPENDENT, "independent I/O requested"},
      {H5D_MPIO_DATATYPE_CONVERSION, "datatype conversion"},
      {H5D_MPIO_DATA_TRANSFORMS, "data transforms"},
      {H5D_MPIO_MPI_OPT_TYPES_ENV_VAR_DISABLED, "MPI derived types disabled"},
      {H5D_MPIO_NOT_SIMPLE_OR_SCALAR_DATASPACES, "dataspace not simple or scalar"},
      {H5D_MPIO_NOT_CONTIGUOUS_OR_CHUNKED_DATASET, "layout not contiguous or chunked"},
      {H5D_MPIO_PARALLEL_FILTERED_WRITES_DISABLED, "parallel filtered writes disabled"},
      {H5D_MPIO_ERROR_WHILE_CHECKING_COLLECTIVE_POSSIBLE, "error checking collective"},
  };
  s += " (no collective I/O because:";
  for (const auto& [bit, name] : names)
    if (causes & bit) s += std::string(" ") + name + ";";
  s.back() = ')';
  return s;
}

WriteReport last_write_report() {
  return g_last_report;
}

namespace detail {

WriteReport write_rows_raw(const parallel::Comm& comm, const Dataset& ds, DType type,
                           const void* data, std::size_t n, std::int64_t row_offset,
                           std::int64_t nrows_local, std::int64_t ncols) {
  const std::string action = "write rows to dataset";
  check_comm(comm, ds.file(), action, ds.path());
  std::string reason = check_rows(ds, row_offset, nrows_local);
  if (reason.empty() && ds.dtype() != type)
    reason = "writing " + std::string(dtype_name(type)) + " values to a " +
             std::string(dtype_name(ds.dtype())) + " dataset";
  if (reason.empty() && !(ncols == ds.columns() || (ds.rank() == 1 && ncols == 0)))
    reason =
        std::to_string(ncols) + " columns given, the dataset has " + std::to_string(ds.columns());
  if (reason.empty() && n != static_cast<std::size_t>(nrows_local * ds.columns()))
    reason = std::to_string(n) + " values given for " + std::to_string(nrows_local) + " rows of " +
             std::to_string(ds.columns());
  agree(comm, reason, action, ds.path(), ds.file().name);
  return write_block(ds, memory_type(type), data, row_offset, nrows_local);
}

namespace {

/// The collective part of a distributed write, its values already agreed on: each rank's
/// rows (n values, per_row a row) counted over the ranks, the dataset made by
/// `create(total rows)`, and the rank's rows written at its offset (the ranks' order).
template <typename Create>
DistributedWrite write_rows_collectively(const parallel::Comm& comm, DType type, const void* data,
                                         std::size_t n, std::int64_t per_row,
                                         const Create& create) {
  const auto nrows = static_cast<std::int64_t>(n) / per_row;
  const std::int64_t total = comm.allreduce(nrows, parallel::Op::sum);
  const std::int64_t offset = comm.exscan(nrows);
  Dataset ds = create(total);
  WriteReport r = write_rows_raw(comm, ds, type, data, n, offset, nrows, per_row);
  return {std::move(ds), r, offset, total};
}

}  // namespace

DistributedWrite write_distributed_raw(const parallel::Comm& comm, const Group& parent,
                                       const std::string& name, DType type, const void* data,
                                       std::size_t n, std::int64_t ncols,
                                       const DatasetOptions& options) {
  const std::string full = parent.child_path(name);
  check_comm(comm, parent.file(), "write dataset", full);
  const std::int64_t per_row = ncols == one_dim ? 1 : ncols;
  std::string reason;
  if (ncols < 0)
    reason = "negative column count " + std::to_string(ncols);
  else if (n % static_cast<std::size_t>(per_row) != 0)
    reason = std::to_string(n) + " values are not whole rows of " + std::to_string(per_row);
  agree(comm, reason, "write dataset", full, parent.file().name);
  return write_rows_collectively(comm, type, data, n, per_row, [&](std::int64_t total) {
    return create_dataset(parent, name, type, total, ncols, options);
  });
}

DistributedWrite write_distributed_shaped_raw(const parallel::Comm& comm, const Group& parent,
                                              const std::string& name, DType type, const void* data,
                                              std::size_t n,
                                              const std::vector<std::int64_t>& row_shape,
                                              const DatasetOptions& options) {
  const std::string full = parent.child_path(name);
  check_comm(comm, parent.file(), "write dataset", full);
  std::int64_t per_row = 1;
  std::string reason;
  for (const std::int64_t d : row_shape) {
    if (d <= 0) reason = "row shape extent " + std::to_string(d) + " is not positive";
    per_row *= std::max<std::int64_t>(d, 1);
  }
  if (reason.empty() && n % static_cast<std::size_t>(per_row) != 0)
    reason = std::to_string(n) + " values are not whole rows of " + std::to_string(per_row);
  agree(comm, reason, "write dataset", full, parent.file().name);
  return write_rows_collectively(comm, type, data, n, per_row, [&](std::int64_t total) {
    return create_dataset_shaped(parent, name, type, total, row_shape, options);
  });
}

}  // namespace detail

WriteReport write_string_rows(const parallel::Comm& comm, const Dataset& ds,
                              std::span<const std::string> local, std::int64_t row_offset) {
  const std::string action = "write strings to dataset";
  check_comm(comm, ds.file(), action, ds.path());
  const auto nrows = static_cast<std::int64_t>(local.size());
  std::string reason = check_rows(ds, row_offset, nrows);
  const std::size_t size = ds.string_size();
  if (reason.empty() && (ds.dtype() != DType::string || ds.rank() != 1 || size == 0))
    reason = "not a 1-D fixed-length string dataset";
  for (std::size_t i = 0; reason.empty() && i < local.size(); ++i) {
    if (local[i].size() > size)
      reason = "string " + std::to_string(row_offset + static_cast<std::int64_t>(i)) + " has " +
               std::to_string(local[i].size()) + " bytes, the dataset holds " +
               std::to_string(size);
    else if (local[i].find('\0') != std::string::npos)
      reason = "string " + std::to_string(row_offset + static_cast<std::int64_t>(i)) +
               " contains a NUL byte";
  }
  agree(comm, reason, action, ds.path(), ds.file().name);
  std::vector<char> buf(local.size() * size, '\0');
  for (std::size_t i = 0; i < local.size(); ++i)
    std::memcpy(buf.data() + i * size, local[i].data(), local[i].size());
  Handle type = owned(Kind::datatype, H5Dget_type(ds.id()), "get type of dataset", ds);
  return write_block(ds, type.id(), buf.data(), row_offset, nrows);
}

DistributedWrite write_distributed_strings(const parallel::Comm& comm, const Group& parent,
                                           const std::string& name,
                                           std::span<const std::string> local,
                                           const DatasetOptions& options) {
  const std::string full = parent.child_path(name);
  check_comm(comm, parent.file(), "write string dataset", full);
  std::int64_t longest = 1;
  std::string reason;
  for (std::size_t i = 0; i < local.size(); ++i) {
    longest = std::max<std::int64_t>(longest, static_cast<std::int64_t>(local[i].size()));
    if (reason.empty() && local[i].find('\0') != std::string::npos)
      reason = "local string " + std::to_string(i) + " contains a NUL byte";
  }
  agree(comm, reason, "write string dataset", full, parent.file().name);
  longest = comm.allreduce(longest, parallel::Op::max);
  const auto nrows = static_cast<std::int64_t>(local.size());
  const std::int64_t total = comm.allreduce(nrows, parallel::Op::sum);
  const std::int64_t offset = comm.exscan(nrows);
  Dataset ds =
      create_string_dataset(parent, name, total, static_cast<std::size_t>(longest), options);
  WriteReport r = write_string_rows(comm, ds, local, offset);
  return {std::move(ds), r, offset, total};
}

}  // namespace mogras::io::h5
