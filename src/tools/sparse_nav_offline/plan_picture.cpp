#include "plan_picture.hpp"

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

struct Bounds {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0;
  double x1 = -std::numeric_limits<double>::infinity(), y1 = x1;
  bool empty() const { return !(x0 <= x1); }
  void add(const Eigen::Vector2d& p) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) return;
    x0 = std::min(x0, p.x());
    y0 = std::min(y0, p.y());
    x1 = std::max(x1, p.x());
    y1 = std::max(y1, p.y());
  }
};

}  // namespace

io::RgbImage renderPlanPicture(const core::VoronoiPlanner& planner, const core::FreeMask& free,
                               const core::PlanResult& result, const Eigen::Vector2d& start,
                               const Eigen::Vector2d& goal, int long_side) {
  Bounds b;
  for (const auto& p : planner.sites()) b.add(p);
  const double c = std::cos(free.origin_yaw), s = std::sin(free.origin_yaw);
  for (int y = 0; y < free.height; ++y)
    for (int x = 0; x < free.width; ++x) {
      if (!free.free[static_cast<std::size_t>(y) * free.width + x]) continue;
      for (int corner = 0; corner < 4; ++corner) {
        const double lx = (x + (corner & 1)) * free.resolution;
        const double ly = (y + (corner >> 1)) * free.resolution;
        b.add({free.origin_x + c * lx - s * ly, free.origin_y + s * lx + c * ly});
      }
    }
  b.add(start);
  b.add(goal);
  if (b.empty()) b.add({0.0, 0.0});
  const int inner = std::max(long_side - 2 * kMargin, 1);
  const double extent = std::max({b.x1 - b.x0, b.y1 - b.y0, 1e-3});
  const double scale = inner / extent;
  const int width = static_cast<int>(std::ceil((b.x1 - b.x0) * scale)) + 2 * kMargin;
  const int height = static_cast<int>(std::ceil((b.y1 - b.y0) * scale)) + 2 * kMargin;
  io::RgbImage image(width, height);
  const auto px = [&](double x) {
    return static_cast<int>(std::floor((x - b.x0) * scale)) + kMargin;
  };
  const auto py = [&](double y) {
    return height - 1 - (static_cast<int>(std::floor((y - b.y0) * scale)) + kMargin);
  };
  const auto line = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& e, io::Rgb colour,
                        int thickness) {
    for (int dx = -thickness / 2; dx <= thickness / 2; ++dx)
      for (int dy = -thickness / 2; dy <= thickness / 2; ++dy)
        image.line(px(a.x()) + dx, py(a.y()) + dy, px(e.x()) + dx, py(e.y()) + dy, colour);
  };

  if (!free.empty())
    for (int y = 0; y < height; ++y) {
      const double wy = b.y0 + (height - 1 - y - kMargin + 0.5) / scale;
      for (int x = 0; x < width; ++x) {
        const double wx = b.x0 + (x - kMargin + 0.5) / scale;
        if (free.isFree({wx, wy})) image.set(x, y, kFree);
      }
    }
  for (const auto& e : planner.edges())
    if (e.state == core::EdgeState::kPrunedHull) line(e.a, e.b, kPrunedHull, 1);
  for (const auto& e : planner.edges())
    if (e.state == core::EdgeState::kPrunedClearance ||
        e.state == core::EdgeState::kPrunedFreeSpace)
      line(e.a, e.b, kPruned, 1);
  for (const auto& e : planner.edges())
    if (e.state == core::EdgeState::kKept) line(e.a, e.b, kKept, 1);
  const auto& hull = planner.hull();
  for (std::size_t i = 0; i < hull.size(); ++i)
    line(hull[i], hull[(i + 1) % hull.size()], kHull, 1);
  const int point_radius = std::clamp(static_cast<int>(std::lround(0.03 * scale)), 0, 2);
  for (const auto& p : planner.sites()) image.disc(px(p.x()), py(p.y()), point_radius, kPoint);
  for (std::size_t i = 1; i < result.path_unshortcut.size(); ++i)
    line(result.path_unshortcut[i - 1], result.path_unshortcut[i], kGraphPath, 1);
  const int thick = std::max(3, long_side / 400);
  for (std::size_t i = 1; i < result.path.size(); ++i)
    line(result.path[i - 1], result.path[i], kPath, thick);
  const int marker = std::max(4, long_side / 200);
  image.disc(px(start.x()), py(start.y()), marker, kStart);
  image.disc(px(goal.x()), py(goal.y()), marker, kGoal);
  return image;
}

}  // namespace sparse_nav::offline
