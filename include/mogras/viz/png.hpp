#pragma once
// PNG files of images (viz/image.hpp), through libpng's simplified API: 8-bit RGB, written
// atomically (temporary file and rename), read back with every size checked first.
#include <cstdint>
#include <filesystem>
#include <vector>

#include "mogras/viz/image.hpp"

namespace mogras::viz {

/// The bytes of `image` as an 8-bit RGB PNG file (for embedding, e.g. in the run report).
std::vector<std::uint8_t> encode_png(const Image& image);

/// Writes `image` as an 8-bit RGB PNG; Error naming the file when it cannot be written.
void write_png(const std::filesystem::path& path, const Image& image);

/// Reads a PNG (any colour type; converted to 8-bit RGB, alpha composed over white). InputError
/// naming the file for anything that is not a readable PNG of at most 2^28 pixels.
Image read_png(const std::filesystem::path& path);

}  // namespace mogras::viz
