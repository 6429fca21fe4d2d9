#pragma once
// An 8-bit RGB raster image and the few drawing operations the pictures need (docs/pictures.md):
// filled and outlined rectangles, lines, and text in a built-in 5 x 7 pixel font (upper-case
// letters, digits and a little punctuation; lower case is drawn as upper case), scaled by an
// integer factor. Pixel (0, 0) is the top-left corner; drawing outside the image is clipped.
#include <cstdint>
#include <string_view>
#include <vector>

namespace mogras::viz {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

class Image {
 public:
  Image() = default;
  /// Throws mogras::Error for sizes outside [1, 32768] or above 2^28 pixels.
  Image(int width, int height, Rgb fill = {255, 255, 255});

  int width() const { return width_; }
  int height() const { return height_; }
  /// Row-major RGB bytes, rows top to bottom.
  const std::vector<std::uint8_t>& bytes() const { return data_; }
  std::vector<std::uint8_t>& bytes() { return data_; }

  Rgb at(int x, int y) const;  ///< MOGRAS_CHECK inside
  void set(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
    auto* p = &data_[3 * (static_cast<std::size_t>(y) * width_ + x)];
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
  }
  /// Pixels [x0, x1) x [y0, y1).
  void fill_rect(int x0, int y0, int x1, int y1, Rgb c);
  /// The border of [x0, x1) x [y0, y1), `thickness` pixels inwards.
  void outline_rect(int x0, int y0, int x1, int y1, Rgb c, int thickness = 1);
  /// A line from (x0, y0) to (x1, y1), both ends included (Bresenham).
  void line(int x0, int y0, int x1, int y1, Rgb c);
  /// Text with its top-left corner at (x, y); glyphs 5 x 7 pixels times `scale`, one column
  /// (times scale) apart. Returns the x just after the text.
  int text(int x, int y, std::string_view s, Rgb c, int scale = 1);
  static int text_width(std::string_view s, int scale = 1) {
    return s.empty() ? 0 : static_cast<int>(s.size()) * 6 * scale - scale;
  }
  static int text_height(int scale = 1) { return 7 * scale; }

 private:
  int width_ = 0, height_ = 0;
  std::vector<std::uint8_t> data_;
};

}  // namespace mogras::viz
