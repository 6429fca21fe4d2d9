#include "mogras/io/h5/file.hpp"

#include <mpi.h>

#include <vector>

#include "h5_detail.hpp"
#include "mogras/parallel/comm.hpp"

namespace mogras::io::h5 {

using detail::check;
using detail::check_id;

namespace {

MPI_Comm as_mpi(const parallel::Comm& comm) {
  return reinterpret_cast<MPI_Comm>(comm.native());
}

Handle file_access(const std::string& name, const parallel::Comm* comm) {
  detail::init_library();
  Handle fapl(Kind::plist,
              check_id(H5Pcreate(H5P_FILE_ACCESS), "create file access list", "", name));
  // Ignore file locking only where the file system does not support it (some NFS/Lustre).
#if H5_VERSION_GE(1, 10, 7)
  check(H5Pset_file_locking(fapl.id(), 1, 1), "set file locking", "", name);
#endif
  if (comm) {
    check(H5Pset_fapl_mpio(fapl.id(), as_mpi(*comm), MPI_INFO_NULL), "set MPI-IO driver", "", name);
    check(H5Pset_all_coll_metadata_ops(fapl.id(), 1), "set collective metadata reads", "", name);
    check(H5Pset_coll_metadata_write(fapl.id(), 1), "set collective metadata writes", "", name);
  }
  return fapl;
}

}  // namespace

File File::open_impl(const std::filesystem::path& path, const parallel::Comm* comm, bool create) {
  const std::string name = path.string();
  Handle fapl = file_access(name, comm);
  const hid_t f = create ? H5Fcreate(name.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.id())
                         : H5Fopen(name.c_str(), H5F_ACC_RDONLY, fapl.id());
  return {
      Handle(Kind::file, check_id(f, create ? "create file" : "open file for reading", "", name)),
      FileInfo{name, comm != nullptr, comm ? comm->size() : 1, create}};
}

namespace {

/// True on every rank iff `ok` on every rank of the file's communicator (the MPI-IO driver's
/// duplicate of the communicator the file was opened with).
bool all_agree(hid_t file, const std::string& name, bool ok) {
  Handle fapl(Kind::plist, check_id(H5Fget_access_plist(file), "get file access list", "", name));
  MPI_Comm comm = MPI_COMM_NULL;
  MPI_Info info = MPI_INFO_NULL;
  check(H5Pget_fapl_mpio(fapl.id(), &comm, &info), "get MPI-IO communicator", "", name);
  int mine = ok ? 1 : 0, all = 0;
  const int rc = MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, comm);
  MPI_Comm_free(&comm);
  if (info != MPI_INFO_NULL) MPI_Info_free(&info);
  if (rc != MPI_SUCCESS) detail::fail_plain("agree on closing (MPI_Allreduce failed)", "", name);
  return all == 1;
}

}  // namespace

File File::create_serial(const std::filesystem::path& path) {
  return open_impl(path, nullptr, true);
}
File File::create_parallel(const std::filesystem::path& path, const parallel::Comm& comm) {
  return open_impl(path, &comm, true);
}
File File::open_read(const std::filesystem::path& path) {
  return open_impl(path, nullptr, false);
}
File File::open_read_parallel(const std::filesystem::path& path, const parallel::Comm& comm) {
  return open_impl(path, &comm, false);
}

File::File(Handle file, FileInfo info)
    : file_(std::move(file)),
      info_(std::move(info)),
      root_(Handle(Kind::group, check_id(H5Gopen2(file_.id(), "/", H5P_DEFAULT), "open root group",
                                         "/", info_.name)),
            info_, "/") {}

File& File::operator=(File&& o) noexcept {
  if (this != &o) {
    root_ = std::move(o.root_);
    info_ = std::move(o.info_);
    file_ = std::move(o.file_);
  }
  return *this;
}

File::~File() = default;  // members close in reverse order: root group, then the file

const Group& File::root() const {
  if (!file_.valid()) detail::fail_plain("use a closed file", "", info_.name);
  return root_;
}

void File::flush() const {
  if (!file_.valid()) detail::fail_plain("flush a closed file", "", info_.name);
  check(H5Fflush(file_.id(), H5F_SCOPE_GLOBAL), "flush file", "", info_.name);
}

void File::close() {
  if (!file_.valid()) return;
  root_.close();
  const unsigned types =
      H5F_OBJ_LOCAL | H5F_OBJ_DATASET | H5F_OBJ_GROUP | H5F_OBJ_DATATYPE | H5F_OBJ_ATTR;
  const ssize_t n = H5Fget_obj_count(file_.id(), types);
  check(static_cast<herr_t>(n < 0 ? -1 : 0), "count open objects", "", info_.name);
  std::string open_names;
  if (n > 0) {
    std::vector<hid_t> ids(static_cast<std::size_t>(n));
    const ssize_t got = H5Fget_obj_ids(file_.id(), types, ids.size(), ids.data());
    for (ssize_t i = 0; i < got; ++i) {
      char buf[512];
      const ssize_t len = H5Iget_name(ids[static_cast<std::size_t>(i)], buf, sizeof buf);
      open_names += (i ? ", " : "") + (len > 0 ? std::string(buf) : std::string("?"));
    }
    H5Eclear2(H5E_DEFAULT);
  }
  const bool ok = info_.parallel ? all_agree(file_.id(), info_.name, n == 0) : n == 0;
  if (!ok)
    detail::fail_plain(n > 0 ? "close file while objects are open: " + open_names +
                                   " (destroy them before File::close)"
                             : "close file (objects are still open on another rank)",
                       "", info_.name);
  check(H5Fflush(file_.id(), H5F_SCOPE_GLOBAL), "flush file", "", info_.name);
  try {
    file_.close();
  } catch (const Error& e) {
    throw Error("close file", "", info_.name, e.stack());
  }
}

}  // namespace mogras::io::h5
