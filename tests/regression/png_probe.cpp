// Checks a PNG that mogras wrote, for the end-to-end picture tests (run_render.sh):
//   png_probe FILE.png [--size W H] [--colour R G B TOL MIN_PIXELS]...
// --size: the image's width and height; --colour: at least MIN_PIXELS pixels within TOL (per
// channel) of (R, G, B). Prints the size and the counts; exit status 1 when a check fails, 2
// when the file cannot be read.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>

#include "mogras/viz/png.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: png_probe FILE.png [--size W H] [--colour R G B TOL MIN]...\n");
    return 2;
  }
  mogras::viz::Image img;
  try {
    img = mogras::viz::read_png(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "png_probe: %s\n", e.what());
    return 2;
  }
  std::printf("%s: %d x %d\n", argv[1], img.width(), img.height());
  int failed = 0;
  for (int i = 2; i < argc;) {
    if (std::strcmp(argv[i], "--size") == 0 && i + 2 < argc) {
      const int w = std::atoi(argv[i + 1]), h = std::atoi(argv[i + 2]);
      if (img.width() != w || img.height() != h) {
        std::printf("  size %d x %d, expected %d x %d\n", img.width(), img.height(), w, h);
        ++failed;
      }
      i += 3;
    } else if (std::strcmp(argv[i], "--colour") == 0 && i + 5 < argc) {
      const int r = std::atoi(argv[i + 1]), g = std::atoi(argv[i + 2]), b = std::atoi(argv[i + 3]);
      const int tol = std::atoi(argv[i + 4]);
      const long need = std::atol(argv[i + 5]);
      long n = 0;
      for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) {
          const auto c = img.at(x, y);
          n += std::abs(c.r - r) <= tol && std::abs(c.g - g) <= tol && std::abs(c.b - b) <= tol;
        }
      std::printf("  %ld pixels near (%d, %d, %d) +-%d (need %ld)\n", n, r, g, b, tol, need);
      failed += n < need ? 1 : 0;
      i += 6;
    } else {
      std::fprintf(stderr, "png_probe: unknown argument %s\n", argv[i]);
      return 2;
    }
  }
  return failed ? 1 : 0;
}
