#include "mogras/io/h5/group.hpp"

#include <algorithm>

#include "h5_detail.hpp"
#include "mogras/io/h5/dataset.hpp"

namespace mogras::io::h5 {

using detail::check;
using detail::check_id;

Group Group::create_group(const std::string& path) const {
  const std::string full = child_path(path);
  Handle lcpl(Kind::plist,
              check_id(H5Pcreate(H5P_LINK_CREATE), "create link property list", *this));
  check(H5Pset_create_intermediate_group(lcpl.id(), 1), "set intermediate group creation", *this);
  const hid_t g = H5Gcreate2(id(), path.c_str(), lcpl.id(), H5P_DEFAULT, H5P_DEFAULT);
  return Group(Handle(Kind::group, check_id(g, "create group", full, file().name)), file(), full);
}

Group Group::open_group(const std::string& path) const {
  const std::string full = child_path(path);
  if (!exists(path)) detail::fail_plain("open group (no such path)", full, file().name);
  const hid_t g = H5Gopen2(id(), path.c_str(), H5P_DEFAULT);
  return Group(Handle(Kind::group, check_id(g, "open group", full, file().name)), file(), full);
}

Group Group::require_group(const std::string& path) const {
  return exists(path) ? open_group(path) : create_group(path);
}

Dataset Group::open_dataset(const std::string& path) const {
  const std::string full = child_path(path);
  if (!exists(path)) detail::fail_plain("open dataset (no such path)", full, file().name);
  const hid_t d = H5Dopen2(id(), path.c_str(), H5P_DEFAULT);
  return Dataset(Handle(Kind::dataset, check_id(d, "open dataset", full, file().name)), file(),
                 full);
}

bool Group::exists(const std::string& path) const {
  if (path.empty() || path == "/" || path == ".") return true;
  // H5Lexists fails (rather than saying no) when an intermediate group is missing, so walk
  // the components.
  std::string prefix = path.front() == '/' ? "/" : "";
  std::size_t pos = prefix.size();
  while (pos < path.size()) {
    std::size_t next = path.find('/', pos);
    if (next == std::string::npos) next = path.size();
    if (next > pos) {
      if (!prefix.empty() && prefix.back() != '/') prefix += '/';
      prefix += path.substr(pos, next - pos);
      const htri_t e = H5Lexists(id(), prefix.c_str(), H5P_DEFAULT);
      check(e, "test link", child_path(prefix), file().name);
      if (e == 0) return false;
    }
    pos = next + 1;
  }
  const htri_t o = H5Oexists_by_name(id(), path.c_str(), H5P_DEFAULT);  // dangling soft links
  check(o, "test object", child_path(path), file().name);
  return o > 0;
}

NodeType Group::node_type(const std::string& path) const {
  if (!exists(path)) return NodeType::none;
  const hid_t o = H5Oopen(id(), path.c_str(), H5P_DEFAULT);
  check_id(o, "open object", child_path(path), file().name);
  const H5I_type_t t = H5Iget_type(o);
  H5Oclose(o);
  if (t == H5I_GROUP) return NodeType::group;
  if (t == H5I_DATASET) return NodeType::dataset;
  return NodeType::other;
}

namespace {
herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->emplace_back(name);
  return 0;
}
}  // namespace

std::vector<std::string> Group::children() const {
  std::vector<std::string> names;
  hsize_t idx = 0;
  check(H5Literate(id(), H5_INDEX_NAME, H5_ITER_INC, &idx, collect_name, &names),
        "list children of group", *this);
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace mogras::io::h5
