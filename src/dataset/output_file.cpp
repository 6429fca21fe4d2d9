#include "mogras/dataset/output_file.hpp"

#include <optional>
#include <string>
#include <system_error>

#include "mogras/io/h5/attribute.hpp"
#include "mogras/io/h5/error.hpp"
#include "mogras/io/h5/group.hpp"

namespace mogras::dataset {

io::h5::File open_output_file(const std::filesystem::path& path,
                              std::initializer_list<const char*> attributes) {
  namespace fs = std::filesystem;
  const std::string name = path.string();
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (!fs::exists(st)) throw NotOutputError(name + ": no such file");
  if (fs::is_directory(st)) throw NotOutputError(name + ": is a directory, not an output file");
  if (!fs::is_regular_file(st))
    throw NotOutputError(name +
                         ": is not a regular file (a FIFO, a device or a socket), not an "
                         "output file");
  std::optional<io::h5::File> file;
  try {
    file.emplace(io::h5::File::open_read(path));
  } catch (const io::h5::Error&) {
    throw NotOutputError(name + ": not an HDF5 file (or unreadable)");
  }
  for (const char* a : attributes)
    if (!io::h5::has_attribute(file->root(), a))
      throw NotOutputError(name + ": an HDF5 file but not a mogras output (no root attribute " +
                           std::string(a) + ")");
  return std::move(*file);
}

}  // namespace mogras::dataset
