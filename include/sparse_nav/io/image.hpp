#pragma once
// A minimal RGB raster for debug and result images (map.png, plan.png) and its PNG encoding.

#include <cstdint>
#include <string>
#include <vector>

namespace sparse_nav::io {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

/// 8-bit RGB image, row-major, 3 bytes per pixel, row 0 at the top (as PNG stores it). Drawing
/// is clipped: anything outside the image is silently dropped, so callers can draw world
/// geometry without bounds checks.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< size 3 * width * height

  RgbImage() = default;
  /// Throws std::invalid_argument for negative sizes.
  RgbImage(int width, int height, Rgb background = {255, 255, 255});

  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  /// Pixel value; (0, 0, 0) outside the image.
  Rgb get(int x, int y) const;
  void set(int x, int y, Rgb c);
  /// 1-pixel line from (x0, y0) to (x1, y1), both ends included (Bresenham). Endpoints far
  /// outside the image are clipped first, so the cost is bounded by the image size.
  void line(int x0, int y0, int x1, int y1, Rgb c);
  /// Filled disc of all pixels within `radius` of the centre (radius 0: one pixel).
  void disc(int cx, int cy, int radius, Rgb c);
};

/// PNG (8-bit RGB, no interlace) of `image`, in memory. Throws std::invalid_argument for an
/// empty image or one whose rgb buffer does not match its size, core::InputError if libpng fails.
std::string encodePng(const RgbImage& image);

/// encodePng + atomic write (io/atomic_file.hpp).
void writePng(const std::string& path, const RgbImage& image);

}  // namespace sparse_nav::io
