#include "map_picture.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sparse_nav::offline {
namespace {

constexpr io::Rgb kFree{225, 225, 225};
constexpr io::Rgb kPoint{0, 0, 0};
constexpr io::Rgb kPath{30, 100, 230};
constexpr io::Rgb kStart{0, 170, 0};
constexpr io::Rgb kEnd{220, 0, 0};
constexpr int kMargin = 20;  ///< pixels around the content

struct Bounds {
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
};

/// The observed cells only: the free grid's window carries unobserved padding.
void addObservedFree(const core::FreeSpaceGrid& free, Bounds& b) {
  const auto& g = free.grid();
  const double r = g.resolution();
  for (int y = 0; y < g.height(); ++y) {
    const std::uint8_t* row = g.data() + g.index(0, y);
    for (int x = 0; x < g.width(); ++x) {
      if (row[x] == 0) continue;
      b.add((g.minX() + x) * r, (g.minY() + y) * r);
      b.add((g.minX() + x + 1) * r, (g.minY() + y + 1) * r);
    }
  }
}

}  // namespace

io::RgbImage renderMapPicture(const core::SparsePointMap2& map, const core::FreeSpaceGrid& free,
                              const std::vector<core::Pose2>& trajectory, int long_side) {
  Bounds b;
  addObservedFree(free, b);
  for (const auto& p : map.points()) b.add(p.position.x(), p.position.y());
  for (const auto& p : trajectory) b.add(p.x, p.y);
  if (b.empty()) b.add(0.0, 0.0);
  const int inner = std::max(long_side - 2 * kMargin, 1);
  const double extent = std::max({b.x1 - b.x0, b.y1 - b.y0, 1e-3});
  const double scale = inner / extent;  // pixels per metre
  const int width = static_cast<int>(std::ceil((b.x1 - b.x0) * scale)) + 2 * kMargin;
  const int height = static_cast<int>(std::ceil((b.y1 - b.y0) * scale)) + 2 * kMargin;
  io::RgbImage image(width, height);

  // World -> pixel; image row 0 is the top, so y is flipped (y up in the picture).
  const auto px = [&](double x) {
    return static_cast<int>(std::floor((x - b.x0) * scale)) + kMargin;
  };
  const auto py = [&](double y) {
    return height - 1 - (static_cast<int>(std::floor((y - b.y0) * scale)) + kMargin);
  };

  if (!free.grid().empty()) {
    for (int y = 0; y < height; ++y) {
      const double wy = b.y0 + (height - 1 - y - kMargin + 0.5) / scale;
      for (int x = 0; x < width; ++x) {
        const double wx = b.x0 + (x - kMargin + 0.5) / scale;
        if (free.isObservedFree(Eigen::Vector2d(wx, wy))) image.set(x, y, kFree);
      }
    }
  }
  // Points drawn ~8 cm across (a 3-pixel disc at Intel's 30 px/m) so walls of 0.2 m spaced
  // points read as lines; a single pixel once the scale gets coarse.
  const int point_radius = std::clamp(static_cast<int>(std::lround(0.04 * scale)), 0, 3);
  for (const auto& p : map.points())
    image.disc(px(p.position.x()), py(p.position.y()), point_radius, kPoint);

  const core::Pose2* previous = nullptr;
  for (const auto& p : trajectory) {
    if (!p.isFinite()) continue;
    if (previous != nullptr) image.line(px(previous->x), py(previous->y), px(p.x), py(p.y), kPath);
    previous = &p;
  }
  const int marker = std::max(4, long_side / 200);
  const auto finite = [](const core::Pose2& p) { return p.isFinite(); };
  const auto first = std::find_if(trajectory.begin(), trajectory.end(), finite);
  const auto last = std::find_if(trajectory.rbegin(), trajectory.rend(), finite);
  if (last != trajectory.rend()) image.disc(px(last->x), py(last->y), marker, kEnd);
  // The start drawn last; on a closed loop a red centre keeps the end visible inside it.
  if (first != trajectory.end()) {
    image.disc(px(first->x), py(first->y), marker, kStart);
    if (last != trajectory.rend() &&
        std::hypot(first->x - last->x, first->y - last->y) * scale < 2.0 * marker)
      image.disc(px(first->x), py(first->y), marker / 2, kEnd);
  }
  return image;
}

}  // namespace sparse_nav::offline
