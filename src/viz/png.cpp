#include "mogras/viz/png.hpp"

#include <png.h>

#include <cstring>
#include <string>
#include <vector>

#include "mogras/core/error.hpp"
#include "mogras/core/file_read.hpp"
#include "mogras/io/mesh_io.hpp"

namespace mogras::viz {

std::vector<std::uint8_t> encode_png(const Image& image) {
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  img.width = static_cast<png_uint_32>(image.width());
  img.height = static_cast<png_uint_32>(image.height());
  img.format = PNG_FORMAT_RGB;
  const auto stride = static_cast<png_int_32>(3 * image.width());
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&img, nullptr, &size, 0, image.bytes().data(), stride, nullptr))
    throw Error(std::string("cannot encode the PNG: ") + img.message);
  std::vector<std::uint8_t> out(size);
  if (!png_image_write_to_memory(&img, out.data(), &size, 0, image.bytes().data(), stride, nullptr))
    throw Error(std::string("cannot encode the PNG: ") + img.message);
  out.resize(size);
  return out;
}

void write_png(const std::filesystem::path& path, const Image& image) {
  std::vector<std::uint8_t> out;
  try {
    out = encode_png(image);
  } catch (const Error& e) {
    throw Error(path.string() + ": " + e.what());
  }
  io::write_file_atomic(path,
                        std::string_view(reinterpret_cast<const char*>(out.data()), out.size()));
}

Image read_png(const std::filesystem::path& path) {
  const FileBytes bytes = read_file_bytes(path, std::uint64_t{1} << 30);
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&img, bytes.view().data(), bytes.size()))
    throw InputError(path.string(), "its header",
                     std::string("not a readable PNG: ") + img.message);
  struct Free {
    png_image* p;
    ~Free() { png_image_free(p); }
  } guard{&img};
  if (img.width < 1 || img.height < 1 || img.width > 32768 || img.height > 32768 ||
      static_cast<unsigned long long>(img.width) * img.height > (1ULL << 28))
    throw InputError(path.string(), "its header",
                     "a PNG of " + std::to_string(img.width) + " x " + std::to_string(img.height) +
                         " pixels: expected 1 .. 32768 per side and at most 2^28 pixels");
  img.format = PNG_FORMAT_RGB;
  Image out(static_cast<int>(img.width), static_cast<int>(img.height));
  const png_color white{255, 255, 255};
  if (!png_image_finish_read(&img, &white, out.bytes().data(),
                             static_cast<png_int_32>(3 * img.width), nullptr))
    throw InputError(path.string(), "its image data", std::string("cannot decode: ") + img.message);
  return out;
}

}  // namespace mogras::viz
