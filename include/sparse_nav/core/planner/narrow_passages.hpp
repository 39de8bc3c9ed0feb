#pragma once
// Passages narrower than the planner's safety margin allows. The graph keeps an edge when its
// clearance is >= robot_radius + safety_margin (0.40 m by default: a 0.80 m door or corridor).
// A 0.85 m corridor then has 2.5 cm to spare, and a sparse map's few centimetres of wall noise
// close it. When the full-margin graph has no route (its parts do not meet, or an end reaches no
// edge), the same map is planned again on a graph built with narrow_safety_margin: the wide ways
// win whenever they exist, and a narrow one is still driven when it is the only way. The
// narrow graph is built on the first call of narrowPlanner() (the first failure that needs it, or
// the caller's: the Planner nodelet builds it beside the map's graph, so no query pays for it and
// memory does not step up mid-run) and then kept with the map version.
// Thread-safe like VoronoiPlanner (the lazy build is guarded).
//
//   core::NarrowPassagePlanner planner(map_planner, 0.05);
//   const core::PassagePlan p = planner.plan(robot, goal, live_points, live_config);
//   if (p.narrow) ROS_INFO("through a narrow passage (%s)", p.full_margin_failure.c_str());

#include <Eigen/Core>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "sparse_nav/core/planner/live_obstacle_planner.hpp"
#include "sparse_nav/core/planner/voronoi_planner.hpp"

namespace sparse_nav::core {

/// One plan on the map, and how it was made.
struct PassagePlan {
  PlanResult result;
  LivePlanInfo live;    ///< route kNone without live obstacles
  bool narrow = false;  ///< planned on the narrow_safety_margin graph
  /// The graph `result` was planned on (the map planner, or the narrow one when `narrow`).
  std::shared_ptr<const VoronoiPlanner> planner;
  /// Why the full-margin graph failed ("" when it did not, or the fallback was not tried).
  std::string full_margin_failure;
};

class NarrowPassagePlanner {
 public:
  /// `narrow_safety_margin` in [0, map_planner's safety_margin]; equal to it turns the fallback
  /// off. Throws std::invalid_argument for a null planner or a margin out of range.
  NarrowPassagePlanner(std::shared_ptr<const VoronoiPlanner> map_planner,
                       double narrow_safety_margin);

  /// Plans start -> goal on the full-margin graph (round `obstacles` when there are any, with
  /// LiveObstaclePlanner and `live`), and, when that fails because no route keeps the margin,
  /// on the narrow graph. Never throws on bad input.
  PassagePlan plan(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                   const std::vector<Eigen::Vector2d>& obstacles,
                   const LiveObstaclePlannerConfig& live) const;

  /// Whether a failure of the full-margin graph may be a passage too narrow for its margin.
  static bool mayBeNarrow(PlanStatus status);
  bool enabled() const;
  /// The narrow graph (same sites and free space); built on the first call. Null when off.
  std::shared_ptr<const VoronoiPlanner> narrowPlanner() const;

 private:
  std::shared_ptr<const VoronoiPlanner> map_;
  double narrow_margin_;
  mutable std::mutex mutex_;
  mutable std::shared_ptr<const VoronoiPlanner> narrow_;
};

}  // namespace sparse_nav::core
