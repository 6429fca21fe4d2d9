#include "mogras/io/h5/error.hpp"

#include <mutex>

#include "h5_detail.hpp"

namespace mogras::io::h5 {

namespace {
std::string compose(const std::string& action, const std::string& object, const std::string& file,
                    const std::string& stack) {
  std::string s = "HDF5: cannot " + action;
  if (!object.empty()) s += " '" + object + "'";
  if (!file.empty()) s += " in file '" + file + "'";
  if (!stack.empty()) s += "\nHDF5 error stack:\n" + stack;
  return s;
}
}  // namespace

Error::Error(std::string action, std::string object, std::string file, std::string stack)
    : mogras::Error(compose(action, object, file, stack)),
      action_(std::move(action)),
      object_(std::move(object)),
      file_(std::move(file)),
      stack_(std::move(stack)) {}

namespace detail {

void init_library() {
  static std::once_flag once;
  std::call_once(once, [] {
    H5open();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  });
}

namespace {
std::string message_of(hid_t msg_id) {
  char buf[256];
  const ssize_t n = H5Eget_msg(msg_id, nullptr, buf, sizeof buf);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("?");
}

herr_t walk_entry(unsigned n, const H5E_error2_t* e, void* data) {
  auto& out = *static_cast<std::string*>(data);
  out += "  #" + std::to_string(n) + " " + (e->func_name ? e->func_name : "?") +
         "(): " + (e->desc ? e->desc : "") + " [" + message_of(e->maj_num) + " / " +
         message_of(e->min_num) + "]\n";
  return 0;
}
}  // namespace

std::string take_error_stack() {
  std::string s;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, walk_entry, &s);
  H5Eclear2(H5E_DEFAULT);
  if (!s.empty() && s.back() == '\n') s.pop_back();
  return s;
}

void fail(const std::string& action, const std::string& object, const std::string& file) {
  throw Error(action, object, file, take_error_stack());
}

void fail_plain(const std::string& action, const std::string& object, const std::string& file) {
  throw Error(action, object, file, "");
}

}  // namespace detail
}  // namespace mogras::io::h5
