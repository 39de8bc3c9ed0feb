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

/// The observed cells only: tiles hold unobserved cells too.
void addObservedFree(const core::FreeSpaceGrid& free, WorldBounds& b) {
  using Grid = core::TiledGrid<std::uint8_t>;
  const double r = free.grid().resolution();
  free.grid().forEachTile([&](int tx, int ty, const std::uint8_t* tile) {
    for (int y = 0; y < Grid::kTileSize; ++y)
      for (int x = 0; x < Grid::kTileSize; ++x) {
        if (tile[static_cast<std::size_t>(y) * Grid::kTileSize + x] == 0) continue;
        const int gx = tx * Grid::kTileSize + x, gy = ty * Grid::kTileSize + y;
        b.add(gx * r, gy * r);
        b.add((gx + 1) * r, (gy + 1) * r);
      }
  });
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
