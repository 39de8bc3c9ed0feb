#include "map_picture.hpp"

#include "world_canvas.hpp"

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

/// The observed cells only: the free grid's window carries unobserved padding.
void addObservedFree(const core::FreeSpaceGrid& free, WorldBounds& b) {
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
  WorldBounds b;
  addObservedFree(free, b);
  for (const auto& p : map.points()) b.add(p.position);
  for (const auto& p : trajectory) b.add(p.x, p.y);
  WorldCanvas canvas(b, long_side, kMargin);
  if (!free.grid().empty())
    canvas.fill([&](const Eigen::Vector2d& p) { return free.isObservedFree(p); }, kFree);
  // Points drawn ~8 cm across (a 3-pixel disc at Intel's 30 px/m) so walls of 0.2 m spaced
  // points read as lines; a single pixel once the scale gets coarse.
  const int point_radius = std::clamp(static_cast<int>(std::lround(0.04 * canvas.scale())), 0, 3);
  for (const auto& p : map.points()) canvas.disc(p.position, point_radius, kPoint);

  const core::Pose2* previous = nullptr;
  for (const auto& p : trajectory) {
    if (!p.isFinite()) continue;
    if (previous != nullptr) canvas.line(previous->translation(), p.translation(), kPath);
    previous = &p;
  }
  const int marker = std::max(4, long_side / 200);
  const auto finite = [](const core::Pose2& p) { return p.isFinite(); };
  const auto first = std::find_if(trajectory.begin(), trajectory.end(), finite);
  const auto last = std::find_if(trajectory.rbegin(), trajectory.rend(), finite);
  if (last != trajectory.rend()) canvas.disc(last->translation(), marker, kEnd);
  // The start drawn last; on a closed loop a red centre keeps the end visible inside it.
  if (first != trajectory.end()) {
    canvas.disc(first->translation(), marker, kStart);
    if (last != trajectory.rend() &&
        std::hypot(first->x - last->x, first->y - last->y) * canvas.scale() < 2.0 * marker)
      canvas.disc(first->translation(), marker / 2, kEnd);
  }
  return std::move(canvas.image);
}

}  // namespace sparse_nav::offline
