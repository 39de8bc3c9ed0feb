#include "sparse_nav/core/planner/live_obstacle_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "core/planner/path_shortcut.hpp"
#include "sparse_nav/core/planner/voronoi_diagram.hpp"

namespace sparse_nav::core {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

bool finite(const Eigen::Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

bool inside(const Eigen::Vector2d& p, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  return p.x() >= lo.x() && p.y() >= lo.y() && p.x() <= hi.x() && p.y() <= hi.y();
}

/// Where `path` first leaves the box [lo, hi] (it starts inside): the index of the segment and the
/// point on it; nullopt when it never does.
std::optional<std::pair<std::size_t, Eigen::Vector2d>> exitPoint(
    const std::vector<Eigen::Vector2d>& path, const Eigen::Vector2d& lo,
    const Eigen::Vector2d& hi) {
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector2d& a = path[i - 1];
    const Eigen::Vector2d& b = path[i];
    if (inside(b, lo, hi)) continue;
    // The largest t in [0, 1] with a + t (b - a) inside (a is inside).
    double t = 1.0;
    for (int k = 0; k < 2; ++k) {
      const double d = b[k] - a[k];
      if (d > 0.0 && b[k] > hi[k]) t = std::min(t, (hi[k] - a[k]) / d);
      if (d < 0.0 && b[k] < lo[k]) t = std::min(t, (lo[k] - a[k]) / d);
    }
    return std::make_pair(i, Eigen::Vector2d(a + std::max(0.0, t) * (b - a)));
  }
  return std::nullopt;
}

/// Appends `tail` (which starts where r's path ends) to r's path; lengths and clearance updated.
void append(PlanResult& r, const std::vector<Eigen::Vector2d>& tail, double tail_clearance) {
  r.path.insert(r.path.end(), tail.begin() + (tail.empty() ? 0 : 1), tail.end());
  r.path_unshortcut = r.path;
  r.length = r.length_unshortcut = pathLength(r.path);
  r.min_clearance = std::min(r.min_clearance, tail_clearance);
}

/// Where the graph's edges leave the box [lo, hi], one point per opening (points closer than
/// kExitSpacing merged), nearest to `goal` first, at most kMaxExits.
constexpr double kExitSpacing = 0.5;  // m
constexpr std::size_t kMaxExits = 8;
std::vector<Eigen::Vector2d> windowExits(const PlannerGraph& graph, const Eigen::Vector2d& lo,
                                         const Eigen::Vector2d& hi, const Eigen::Vector2d& goal) {
  std::vector<Eigen::Vector2d> exits;
  const auto& vs = graph.vertices();
  for (const auto& e : graph.edges()) {
    const bool in_u = inside(vs[e.u], lo, hi), in_v = inside(vs[e.v], lo, hi);
    if (in_u == in_v) continue;
    const auto exit = exitPoint(in_u ? std::vector<Eigen::Vector2d>{vs[e.u], vs[e.v]}
                                     : std::vector<Eigen::Vector2d>{vs[e.v], vs[e.u]},
                                lo, hi);
    if (!exit) continue;
    const bool near = std::any_of(exits.begin(), exits.end(), [&](const Eigen::Vector2d& x) {
      return (x - exit->second).norm() < kExitSpacing;
    });
    if (!near) exits.push_back(exit->second);
  }
  std::sort(exits.begin(), exits.end(), [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - goal).squaredNorm() < (b - goal).squaredNorm();
  });
  if (exits.size() > kMaxExits) exits.resize(kMaxExits);
  return exits;
}

}  // namespace

std::string LiveObstaclePlannerConfig::validate() const {
  if (!(window_margin > 0.0) || !std::isfinite(window_margin))
    return "window_margin must be > 0 m, got " + std::to_string(window_margin);
  if (!(exit_margin > 0.0) || !std::isfinite(exit_margin) || exit_margin >= window_margin)
    return "exit_margin must be > 0 m and < window_margin, got " + std::to_string(exit_margin);
  if (!(frame_step > 0.0) || !std::isfinite(frame_step))
    return "frame_step must be > 0 m, got " + std::to_string(frame_step);
  if (!(detour_factor >= 1.0) || !std::isfinite(detour_factor))
    return "detour_factor must be >= 1, got " + std::to_string(detour_factor);
  return {};
}

const char* toString(LivePlanInfo::Route route) {
  switch (route) {
    case LivePlanInfo::Route::kMap:
      return "map";
    case LivePlanInfo::Route::kWindow:
      return "window";
    case LivePlanInfo::Route::kOtherWay:
      return "other_way";
    case LivePlanInfo::Route::kThrough:
      return "through (no way round the live obstacles)";
    case LivePlanInfo::Route::kNone:
      return "none";
  }
  return "unknown";
}

FreeMask cropFreeMask(const FreeMask& mask, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  FreeMask out;
  out.resolution = mask.resolution;
  out.origin_yaw = mask.origin_yaw;
  out.origin_x = mask.origin_x;
  out.origin_y = mask.origin_y;
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const Eigen::Vector2d& corner :
       {lo, hi, Eigen::Vector2d(lo.x(), hi.y()), Eigen::Vector2d(hi.x(), lo.y())}) {
    const Eigen::Vector2d c = mask.cellCoordinates(corner);
    x0 = std::min(x0, c.x());
    y0 = std::min(y0, c.y());
    x1 = std::max(x1, c.x());
    y1 = std::max(y1, c.y());
  }
  const int i0 = static_cast<int>(std::clamp(std::floor(x0), 0.0, 1.0 * mask.width));
  const int j0 = static_cast<int>(std::clamp(std::floor(y0), 0.0, 1.0 * mask.height));
  const int i1 = static_cast<int>(std::clamp(std::ceil(x1), 0.0, 1.0 * mask.width));
  const int j1 = static_cast<int>(std::clamp(std::ceil(y1), 0.0, 1.0 * mask.height));
  if (i1 <= i0 || j1 <= j0) return out;
  const double c = std::cos(mask.origin_yaw), s = std::sin(mask.origin_yaw);
  const double dx = i0 * mask.resolution, dy = j0 * mask.resolution;
  out.origin_x = mask.origin_x + c * dx - s * dy;
  out.origin_y = mask.origin_y + s * dx + c * dy;
  out.width = i1 - i0;
  out.height = j1 - j0;
  out.free.resize(static_cast<std::size_t>(out.width) * out.height);
  for (int j = 0; j < out.height; ++j)
    std::copy_n(mask.free.begin() + static_cast<std::size_t>(j0 + j) * mask.width + i0, out.width,
                out.free.begin() + static_cast<std::size_t>(j) * out.width);
  return out;
}

LiveObstaclePlanner::LiveObstaclePlanner(std::shared_ptr<const VoronoiPlanner> map_planner,
                                         const LiveObstaclePlannerConfig& config)
    : map_(std::move(map_planner)), config_(config) {
  if (!map_) throw std::invalid_argument("LiveObstaclePlanner: no map planner");
  if (const std::string error = config.validate(); !error.empty())
    throw std::invalid_argument("LiveObstaclePlannerConfig: " + error);
}

PlanResult LiveObstaclePlanner::plan(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                                     const std::vector<Eigen::Vector2d>& obstacles,
                                     LivePlanInfo* info) const {
  const auto t_begin = Clock::now();
  LivePlanInfo local_info;
  LivePlanInfo& out = info ? *info : local_info;
  out = LivePlanInfo();
  const VoronoiPlannerConfig& config = map_->config();
  // The same rule as VoronoiPlanner's avoid: what stands on the robot is not planned round.
  std::vector<Eigen::Vector2d> points;
  for (const auto& q : obstacles)
    if (finite(q) && (!finite(start) || (q - start).norm() >= config.robot_radius))
      points.push_back(q);
  out.obstacles = points.size();
  const auto finish = [&](PlanResult r, LivePlanInfo::Route route) {
    out.route = r.ok() ? route : LivePlanInfo::Route::kNone;
    out.total_ms = msSince(t_begin);
    r.total_ms = out.total_ms;
    return r;
  };

  PlanResult direct = map_->plan(start, goal);
  if (points.empty() || !direct.ok() || pathDistance(direct.path, points) >= config.edgeClearance())
    return finish(std::move(direct), LivePlanInfo::Route::kMap);
  if (!(pathDistance({goal, goal}, points) >= config.robot_radius)) {
    if (config_.through_when_blocked) {
      out.blocked_reason = "goal is closer than robot_radius to a live obstacle";
      return finish(std::move(direct), LivePlanInfo::Route::kThrough);
    }
    PlanResult r;
    r.status = PlanStatus::kGoalInCollision;
    r.reason = "goal is closer than robot_radius to a live obstacle";
    return finish(std::move(r), LivePlanInfo::Route::kNone);
  }

  // 1. Beside the obstacles, in a window round them and the robot, to where the map route
  //    leaves it.
  Eigen::Vector2d lo = start, hi = start;
  for (const auto& q : points) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  lo.array() -= config_.window_margin;
  hi.array() += config_.window_margin;
  const Eigen::Vector2d inner_lo = lo.array() + config_.exit_margin;
  const Eigen::Vector2d inner_hi = hi.array() - config_.exit_margin;
  const auto t0 = Clock::now();
  const std::optional<VoronoiPlanner> window = windowPlanner(points, lo, hi);
  out.window_build_ms = msSince(t0);
  out.window_sites = window ? window->sites().size() : 0;
  std::optional<PlanResult> beside;
  std::string beside_reason = "the window lies outside the observed map";
  if (window) {
    const auto exit = exitPoint(direct.path, inner_lo, inner_hi);
    std::vector<Eigen::Vector2d> tail;
    if (exit) {
      tail.push_back(exit->second);
      tail.insert(tail.end(), direct.path.begin() + exit->first, direct.path.end());
    }
    PlanResult r = window->plan(start, exit ? exit->second : goal);
    const double tail_clearance = exit ? pathDistance(tail, points) : 0.0;
    if (r.ok() && exit && !(tail_clearance >= config.edgeClearance())) {
      r.status = PlanStatus::kNoPath;
      r.reason = "the map route comes back to the obstacles after leaving the window";
    }
    if (r.ok()) {
      if (exit) append(r, tail, std::min(tail_clearance, direct.min_clearance));
      beside = std::move(r);
    } else {
      beside_reason = r.reason;
    }
  }
  if (beside && beside->length <= config_.detour_factor * direct.length)
    return finish(*std::move(beside), LivePlanInfo::Route::kWindow);

  // 2. Another way, on the map planner with the obstacles' edges blocked.
  PlanResult other = map_->plan(start, goal, points);
  if (other.ok() && (!beside || other.length < beside->length))
    return finish(std::move(other), LivePlanInfo::Route::kOtherWay);
  if (beside) return finish(*std::move(beside), LivePlanInfo::Route::kWindow);

  // 3. Beside them and out of the window by another opening: the window's path to each place
  //    where a map graph edge leaves it, then the map planner (keeping clear of the obstacles)
  //    from there; the shortest. (A box beside a door: the route through the door is closed,
  //    the corridor beside the box is open, and its medial axis is blocked in the map graph.)
  std::optional<PlanResult> around;
  if (window) {
    for (const Eigen::Vector2d& exit : windowExits(map_->graph(), inner_lo, inner_hi, goal)) {
      PlanResult head = window->plan(start, exit);
      if (!head.ok()) continue;
      const PlanResult tail = map_->plan(exit, goal, points);
      if (!tail.ok()) continue;
      append(head, tail.path, tail.min_clearance);
      if (!around || head.length < around->length) around = std::move(head);
    }
  }
  if (around) return finish(*std::move(around), LivePlanInfo::Route::kWindow);
  const std::string reason = "live obstacles block the way: beside them, " + beside_reason +
                             "; another way, " + other.reason;
  if (config_.through_when_blocked) {
    out.blocked_reason = reason;
    return finish(std::move(direct), LivePlanInfo::Route::kThrough);
  }
  PlanResult failed;
  failed.status = PlanStatus::kNoPath;
  failed.reason = reason;
  return finish(std::move(failed), LivePlanInfo::Route::kNone);
}

std::optional<VoronoiPlanner> LiveObstaclePlanner::windowPlanner(
    const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& lo,
    const Eigen::Vector2d& hi) const {
  std::optional<FreeMask> mask;
  if (map_->freeMask()) {
    mask = cropFreeMask(*map_->freeMask(), lo, hi);
    if (mask->empty()) return std::nullopt;
  }
  std::vector<Eigen::Vector2d> sites = points;
  for (const auto& p : map_->sites())
    if (inside(p, lo, hi)) sites.push_back(p);
  // The frame: the window's hull is the box, and nothing is planned out of it.
  const Eigen::Vector2d corners[] = {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d& a = corners[k];
    const Eigen::Vector2d& b = corners[(k + 1) % 4];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / config_.frame_step)));
    for (int i = 0; i < n; ++i) sites.emplace_back(a + (b - a) * (static_cast<double>(i) / n));
  }
  return std::optional<VoronoiPlanner>(std::in_place, sites, map_->config(), std::move(mask));
}

}  // namespace sparse_nav::core
