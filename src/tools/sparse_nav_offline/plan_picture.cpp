#include "plan_picture.hpp"

#include "world_canvas.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sparse_nav::offline {
namespace {

constexpr io::Rgb kFree{225, 225, 225};
constexpr io::Rgb kPoint{0, 0, 0};
constexpr io::Rgb kPruned{245, 170, 170};      ///< clearance or free space
constexpr io::Rgb kPrunedHull{240, 228, 210};  ///< outside or crossing the hull: faint
constexpr io::Rgb kKept{0, 160, 60};
constexpr io::Rgb kHull{240, 140, 0};
constexpr io::Rgb kGraphPath{140, 180, 250};
constexpr io::Rgb kPath{30, 70, 230};
constexpr io::Rgb kStart{0, 170, 0};
constexpr io::Rgb kGoal{220, 0, 0};
constexpr int kMargin = 20;

}  // namespace

io::RgbImage renderPlanPicture(const core::VoronoiPlanner& planner, const core::FreeMask& free,
                               const core::PlanResult& result, const Eigen::Vector2d& start,
                               const Eigen::Vector2d& goal, int long_side) {
  WorldBounds b;
  for (const auto& p : planner.sites()) b.add(p);
  const double c = std::cos(free.origin_yaw), s = std::sin(free.origin_yaw);
  for (int y = 0; y < free.height; ++y)
    for (int x = 0; x < free.width; ++x) {
      if (!free.free[static_cast<std::size_t>(y) * free.width + x]) continue;
      for (int corner = 0; corner < 4; ++corner) {
        const double lx = (x + (corner & 1)) * free.resolution;
        const double ly = (y + (corner >> 1)) * free.resolution;
        b.add(free.origin_x + c * lx - s * ly, free.origin_y + s * lx + c * ly);
      }
    }
  b.add(start);
  b.add(goal);
  WorldCanvas canvas(b, long_side, kMargin);
  if (!free.empty()) canvas.fill([&](const Eigen::Vector2d& p) { return free.isFree(p); }, kFree);
  for (const auto& e : planner.edges())
    if (e.state == core::EdgeState::kPrunedHull) canvas.line(e.a, e.b, kPrunedHull);
  for (const auto& e : planner.edges())
    if (e.state == core::EdgeState::kPrunedClearance ||
        e.state == core::EdgeState::kPrunedFreeSpace)
      canvas.line(e.a, e.b, kPruned);
  for (const auto& e : planner.edges())
    if (e.state == core::EdgeState::kKept) canvas.line(e.a, e.b, kKept);
  const auto& hull = planner.hull();
  for (std::size_t i = 0; i < hull.size(); ++i)
    canvas.line(hull[i], hull[(i + 1) % hull.size()], kHull);
  const int point_radius = std::clamp(static_cast<int>(std::lround(0.03 * canvas.scale())), 0, 2);
  for (const auto& p : planner.sites()) canvas.disc(p, point_radius, kPoint);
  for (std::size_t i = 1; i < result.path_unshortcut.size(); ++i)
    canvas.line(result.path_unshortcut[i - 1], result.path_unshortcut[i], kGraphPath);
  const int thick = std::max(3, long_side / 400);
  for (std::size_t i = 1; i < result.path.size(); ++i)
    canvas.line(result.path[i - 1], result.path[i], kPath, thick);
  const int marker = std::max(4, long_side / 200);
  canvas.disc(start, marker, kStart);
  canvas.disc(goal, marker, kGoal);
  return std::move(canvas.image);
}

}  // namespace sparse_nav::offline
