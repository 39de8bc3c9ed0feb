#include "sparse_nav/io/image.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <stdexcept>

#include "sparse_nav/core/common/grid_line.hpp"
#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/atomic_file.hpp"

namespace sparse_nav::io {

RgbImage::RgbImage(int w, int h, Rgb background) : width(w), height(h) {
  if (w < 0 || h < 0) throw std::invalid_argument("RgbImage: negative size");
  rgb.resize(3 * static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (std::size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = background.r;
    rgb[i + 1] = background.g;
    rgb[i + 2] = background.b;
  }
}

Rgb RgbImage::get(int x, int y) const {
  if (!contains(x, y)) return {};
  const std::size_t i = 3 * (static_cast<std::size_t>(y) * width + x);
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

void RgbImage::set(int x, int y, Rgb c) {
  if (!contains(x, y)) return;
  const std::size_t i = 3 * (static_cast<std::size_t>(y) * width + x);
  rgb[i] = c.r;
  rgb[i + 1] = c.g;
  rgb[i + 2] = c.b;
}

namespace {

/// Liang-Barsky clip of the segment to [0, w-1] x [0, h-1]; false if nothing is inside.
bool clipSegment(double& x0, double& y0, double& x1, double& y1, int w, int h) {
  const double dx = x1 - x0, dy = y1 - y0;
  double t0 = 0.0, t1 = 1.0;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {x0, (w - 1) - x0, y0, (h - 1) - y0};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0.0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 > t1) return false;
  }
  const double ox = x0, oy = y0;
  x0 = ox + t0 * dx;
  y0 = oy + t0 * dy;
  x1 = ox + t1 * dx;
  y1 = oy + t1 * dy;
  return true;
}

}  // namespace

void RgbImage::line(int x0, int y0, int x1, int y1, Rgb c) {
  if (width == 0 || height == 0) return;
  if (!contains(x0, y0) || !contains(x1, y1)) {
    double fx0 = x0, fy0 = y0, fx1 = x1, fy1 = y1;
    if (!clipSegment(fx0, fy0, fx1, fy1, width, height)) return;
    x0 = static_cast<int>(std::lround(fx0));
    y0 = static_cast<int>(std::lround(fy0));
    x1 = static_cast<int>(std::lround(fx1));
    y1 = static_cast<int>(std::lround(fy1));
  }
  // Both ends are inside now, so no intermediate value overflows int.
  core::forEachLineCell(x0, y0, x1, y1, true, [&](int x, int y) { set(x, y, c); });
}

void RgbImage::disc(int cx, int cy, int radius, Rgb c) {
  if (radius < 0) return;
  const long long r = radius;
  const long long x_lo = std::max<long long>(0, cx - r);
  const long long x_hi = std::min<long long>(width - 1LL, cx + r);
  const long long y_lo = std::max<long long>(0, cy - r);
  const long long y_hi = std::min<long long>(height - 1LL, cy + r);
  for (long long y = y_lo; y <= y_hi; ++y) {
    for (long long x = x_lo; x <= x_hi; ++x) {
      const long long ddx = x - cx, ddy = y - cy;
      if (ddx * ddx + ddy * ddy <= r * r) set(static_cast<int>(x), static_cast<int>(y), c);
    }
  }
}

namespace {

// libpng reports errors by longjmp. Only plain data lives in encodeInto's frame across the
// setjmp, and the write callback never lets a C++ exception cross libpng's C frames.
struct PngSink {
  std::string* out;
};

void pngWrite(png_structp png, png_bytep data, png_size_t size) {
  auto* sink = static_cast<PngSink*>(png_get_io_ptr(png));
  try {
    sink->out->append(reinterpret_cast<const char*>(data), size);
  } catch (const std::bad_alloc&) {
    png_error(png, "out of memory");
  }
}

void pngFlush(png_structp) {}

/// Returns false on a libpng error; `message` then holds libpng's reason.
bool encodeInto(const RgbImage& image, std::string* out, char (*message)[128]) {
  png_structp png = png_create_write_struct(
      PNG_LIBPNG_VER_STRING, message,
      [](png_structp p, png_const_charp msg) {
        auto* m = static_cast<char(*)[128]>(png_get_error_ptr(p));
        std::snprintf(*m, sizeof(*m), "%s", msg);
        png_longjmp(p, 1);
      },
      [](png_structp, png_const_charp) {});
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  PngSink sink{out};
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &sink, pngWrite, pngFlush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  const std::size_t stride = 3 * static_cast<std::size_t>(image.width);
  for (int y = 0; y < image.height; ++y) {
    png_write_row(png, image.rgb.data() + stride * static_cast<std::size_t>(y));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

std::string encodePng(const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0) {
    throw std::invalid_argument("encodePng: empty image");
  }
  if (image.rgb.size() != 3 * static_cast<std::size_t>(image.width) * image.height) {
    throw std::invalid_argument("encodePng: rgb buffer size does not match width x height");
  }
  std::string out;
  char message[128] = "cannot create libpng structures";
  if (!encodeInto(image, &out, &message)) {
    throw core::InputError(std::string("PNG encoding failed: ") + message);
  }
  return out;
}

void writePng(const std::string& path, const RgbImage& image) {
  writeFileAtomically(path, encodePng(image));
}

}  // namespace sparse_nav::io
