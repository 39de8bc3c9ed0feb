#pragma once
// The one canvas of the tool's pictures (map.png, plan.png, map3d's top view): a world rectangle
// (m, map frame, y up) drawn on an io::RgbImage with a margin, long_side pixels along its longer
// side.

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "sparse_nav/io/image.hpp"

namespace sparse_nav::offline {

/// The bounding box of the points added (m); non-finite points are skipped.
struct WorldBounds {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0;
  double x1 = -std::numeric_limits<double>::infinity(), y1 = x1;
  bool empty() const { return !(x0 <= x1); }
  void add(double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    x0 = std::min(x0, x);
    y0 = std::min(y0, y);
    x1 = std::max(x1, x);
    y1 = std::max(y1, y);
  }
  void add(const Eigen::Vector2d& p) { add(p.x(), p.y()); }
};

class WorldCanvas {
 public:
  /// An empty `bounds` is the point (0, 0).
  WorldCanvas(WorldBounds bounds, int long_side, int margin) : b_(bounds), margin_(margin) {
    if (b_.empty()) b_.add(0.0, 0.0);
    const int inner = std::max(long_side - 2 * margin, 1);
    const double extent = std::max({b_.x1 - b_.x0, b_.y1 - b_.y0, 1e-3});
    scale_ = inner / extent;
    const int width = static_cast<int>(std::ceil((b_.x1 - b_.x0) * scale_)) + 2 * margin;
    const int height = static_cast<int>(std::ceil((b_.y1 - b_.y0) * scale_)) + 2 * margin;
    image = io::RgbImage(width, height);
  }

  double scale() const { return scale_; }  ///< pixels per metre
  /// World -> pixel; image row 0 is the top, so y is flipped (y up in the picture).
  int px(double x) const { return static_cast<int>(std::floor((x - b_.x0) * scale_)) + margin_; }
  int py(double y) const {
    return image.height - 1 - (static_cast<int>(std::floor((y - b_.y0) * scale_)) + margin_);
  }
  /// The world point at the centre of pixel (x, y).
  Eigen::Vector2d centre(int x, int y) const {
    return {b_.x0 + (x - margin_ + 0.5) / scale_,
            b_.y0 + (image.height - 1 - y - margin_ + 0.5) / scale_};
  }
  /// Every pixel whose centre passes `inside` gets `colour` (free space, observed cells).
  template <typename Inside>
  void fill(const Inside& inside, io::Rgb colour) {
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x)
        if (inside(centre(x, y))) image.set(x, y, colour);
  }
  /// A segment between world points, `thickness` pixels wide (a square brush).
  void line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, io::Rgb colour, int thickness = 1) {
    for (int dx = -thickness / 2; dx <= thickness / 2; ++dx)
      for (int dy = -thickness / 2; dy <= thickness / 2; ++dy)
        image.line(px(a.x()) + dx, py(a.y()) + dy, px(b.x()) + dx, py(b.y()) + dy, colour);
  }
  void disc(const Eigen::Vector2d& c, int radius_px, io::Rgb colour) {
    image.disc(px(c.x()), py(c.y()), radius_px, colour);
  }

  io::RgbImage image;

 private:
  WorldBounds b_;
  int margin_;
  double scale_ = 1.0;
};

}  // namespace sparse_nav::offline
