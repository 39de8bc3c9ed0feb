#pragma once
// Planning round live obstacles (live_obstacles.hpp) on an immutable map planner, without
// rebuilding the map's Voronoi graph.
//
// The map planner's route is kept where it stays clear of the obstacles. Where it does not, two
// ways round are tried, and the shorter wins:
//   1. Beside it, in a window: the Voronoi planner of the map points inside a box round the
//      obstacles and the robot, plus the obstacles themselves as sites, plus a frame of sites on
//      the box (so the window's hull is the box), plans from the start to where the map route
//      leaves the box (shrunk by exit_margin); the map route goes on from there. A box of a few
//      metres holds ~10^3 sites: ~1 ms to build where the whole maze's graph takes 25 ms.
//   2. Another way: the map planner again with the obstacles' edges blocked
//      (VoronoiPlanner::plan with `avoid`), when there is no way beside (a corridor closed by a
//      box: the other door). Only tried when the window fails or detours by more than
//      detour_factor.
//   3. Beside them and out of the window by another opening (when 1 and 2 fail): the window's
//      path to each place where a map graph edge leaves the box, then the map planner with the
//      obstacles blocked from there; the shortest. (A box in front of a door beside a corridor:
//      the route through the door is closed, the corridor beside the box is open, and its
//      medial axis is blocked in the map graph.)
// Thread-safe like VoronoiPlanner (const; the window planner is built per query).
//
//   core::LiveObstaclePlanner live(map_planner, config);
//   core::PlanResult r = live.plan(robot, goal, obstacles.points());

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/planner/free_mask.hpp"
#include "sparse_nav/core/planner/voronoi_planner.hpp"

namespace sparse_nav::core {

struct LiveObstaclePlannerConfig {
  /// The window is the bounding box of the obstacles and the start, grown by this (m).
  double window_margin = 2.0;
  /// The window's path ends where the map route leaves the window shrunk by this (m); more than
  /// robot_radius + safety_margin, so the frame's sites do not crowd the end.
  double exit_margin = 0.75;
  /// Spacing of the frame's sites along the window's border (m).
  double frame_step = 0.2;
  /// A window path longer than this times the map route's length also asks for another way.
  double detour_factor = 1.3;
  /// When no way round the live obstacles exists (or one stands on the goal), return the map
  /// route through them (Route::kThrough) instead of failing: live obstacles are often people
  /// who walk on, and the Controller stops in front of them, waits, replans and tries its
  /// recoveries, aborting `blocked` only after blocked_timeout. False: fail at once.
  bool through_when_blocked = true;

  /// "" or a message naming the bad field.
  std::string validate() const;
};

/// How a live plan was made, for logs and benchmarks.
struct LivePlanInfo {
  enum class Route { kMap, kWindow, kOtherWay, kThrough, kNone } route = Route::kNone;
  std::string blocked_reason;    ///< for kThrough: why there was no way round
  std::size_t obstacles = 0;     ///< live obstacle points considered
  std::size_t window_sites = 0;  ///< sites of the window planner (0: none built)
  double window_build_ms = 0.0;
  double total_ms = 0.0;
};
const char* toString(LivePlanInfo::Route route);

class LiveObstaclePlanner {
 public:
  /// Throws std::invalid_argument for a bad config or a null planner.
  LiveObstaclePlanner(std::shared_ptr<const VoronoiPlanner> map_planner,
                      const LiveObstaclePlannerConfig& config);

  /// Plans from start to goal round `obstacles` (map frame). Never throws on bad input.
  PlanResult plan(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                  const std::vector<Eigen::Vector2d>& obstacles,
                  LivePlanInfo* info = nullptr) const;

  const VoronoiPlanner& mapPlanner() const { return *map_; }

 private:
  /// The Voronoi planner of the map points in [lo, hi], the obstacles and the box's frame, on
  /// the map's free space cropped to the box; nullopt when the box misses the free space.
  std::optional<VoronoiPlanner> windowPlanner(const std::vector<Eigen::Vector2d>& points,
                                              const Eigen::Vector2d& lo,
                                              const Eigen::Vector2d& hi) const;

  std::shared_ptr<const VoronoiPlanner> map_;
  LiveObstaclePlannerConfig config_;
};

/// The cells of `mask` that cover the axis-aligned box [lo, hi] (map frame), as a mask of their
/// own (the same cells, values and frame; empty when the box misses the mask).
FreeMask cropFreeMask(const FreeMask& mask, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi);

}  // namespace sparse_nav::core
