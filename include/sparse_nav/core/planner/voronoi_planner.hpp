#pragma once
// The poster's global planner ("Efficient 2D-Navigation for Mobile Service Robots"):
//   1. Voronoi diagram of the map points (CGAL Delaunay_triangulation_2 and its dual);
//   2. convex hull of the points by Graham's scan (CGAL::ch_graham_andrew, Andrew's variant);
//   3. prune Voronoi edges whose clearance is below the robot's size, edges outside or crossing
//      the hull, and (here, optional) edges through never-observed space;
//   4. A* with f = g + h (g: travelled length, h: Euclidean distance to the goal).
// The graph is built once per map version (the constructor); plan() is const and can be called
// from several threads at once. Start and goal are joined to the nearest graph *edge* they reach
// by a collision-free straight segment (the edge is split there at the point closest to them).
// Candidates come from the end's free region in the Delaunay triangulation (the triangles it
// reaches through gaps the robot fits through), nearest first, at any distance: a goal in the
// middle of a hall joins the medial axis however far it is, and an edge behind a wall is never
// a candidate. A few more candidates after the first reachable one may add joins to *other*
// connected parts of the graph, so that an isolated fragment next to the start does not hide the
// corridor behind it; A* then chooses. Where an end reaches no graph edge at all, the path is
// the taut path through the triangles between start and goal (clearance checked), else the
// precise reason. docs/ARCHITECTURE.md, "Planner", explains the clearance test and how it
// relates to the poster's width test.
//
//   core::VoronoiPlannerConfig config;
//   config.robot_radius = 0.25;
//   core::VoronoiPlanner planner(sites, config, core::freeMaskFromGrid(mapper_free_grid));
//   const core::PlanResult r = planner.plan({0.0, 0.0}, {5.0, 2.0});
//   if (!r.ok()) ROS_WARN("%s", r.reason.c_str());

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/planner/free_mask.hpp"
#include "sparse_nav/core/planner/planner_graph.hpp"

namespace sparse_nav::core {

struct VoronoiPlannerConfig {
  /// Radius of the robot's footprint circle (m). An edge is kept when its clearance (distance to
  /// the nearest map point, minimised along the edge) is >= robot_radius + safety_margin.
  double robot_radius = 0.25;
  /// Extra clearance demanded of graph edges (m); start/goal collision and the connecting
  /// segments use robot_radius alone, so a robot standing a little close to a wall can still
  /// leave it.
  double safety_margin = 0.0;
  /// Spacing (m) of the free-mask samples along an edge or segment; <= the mask's resolution.
  double free_sample_step = 0.05;
  /// Optional cap (m) on the length of the segment joining start or goal to the graph; 0 (the
  /// default) = no cap: the search of the end's free region decides (free_region.hpp).
  double max_connection_distance = 0.0;
  /// At most this many candidate edges (nearest first) are tried for each of start and goal.
  int max_connection_candidates = 200;
  /// Greedy line-of-sight shortcutting of the graph path (keeps the clearance bound).
  bool shortcut = true;
  /// Before shortcutting, graph path segments longer than this (m) are split, so a shortcut
  /// may leave a long Voronoi edge part-way along.
  double shortcut_step = 0.2;
  /// Sweeps of string pulling after the shortcut (path_shortcut.hpp, pullTaut); 0 = none.
  int shortcut_pull_sweeps = 3;
  /// Extra clearance (m) demanded of shortcut segments beyond robot_radius + safety_margin. A
  /// taut path runs along its clearance bound round every corner, and a sparse map's corner can
  /// lie up to eps_D beyond its last point; where a segment cannot keep this bound (a door) the
  /// path keeps the graph's own segments, on the medial axis.
  double shortcut_margin = 0.0;
  /// With shortcut: this many alternative routes are searched (A* with the edges of the routes
  /// before made alternative_penalty times longer) and shortcut too; the shortest result wins.
  /// The graph's shortest route is not always the shortest once pulled taut.
  int shortcut_alternatives = 1;
  /// Length factor (>= 1) on the edges of earlier routes in the alternative searches.
  double alternative_penalty = 1.5;

  double edgeClearance() const { return robot_radius + safety_margin; }
  /// "" or a message naming the bad field.
  std::string validate() const;
};

/// Why a plan failed; kOk when it did not.
enum class PlanStatus {
  kOk,
  kEmptyMap,          ///< fewer than 3 distinct non-collinear sites, or no edge kept
  kNonFiniteInput,    ///< start or goal has a NaN / infinite coordinate
  kStartInCollision,  ///< a map point is closer than robot_radius to the start
  kGoalInCollision,
  kStartOutsideMap,  ///< start not in observed free space (free mask) / outside the hull
  kGoalOutsideMap,
  kStartNotConnectable,  ///< no graph edge reachable by a collision-free straight segment, and
                         ///< no channel of triangles to the goal keeps the clearance
  kGoalNotConnectable,
  kNoPath,  ///< start and goal are on graph parts that do not meet
};

/// Stable lower-case name ("ok", "empty_map", "start_in_collision", ...), used in plan.json.
const char* toString(PlanStatus status);

struct PlanResult {
  PlanStatus status = PlanStatus::kEmptyMap;
  std::string reason;  ///< human-readable: what failed and where; "" on success
  bool ok() const { return status == PlanStatus::kOk; }

  /// start, ..., goal (map frame, m). Shortcut when config.shortcut, else == path_unshortcut.
  std::vector<Eigen::Vector2d> path;
  std::vector<Eigen::Vector2d> path_unshortcut;  ///< start, edge split, Voronoi vertices, ..., goal
  double length = 0.0;                           ///< of `path` (m)
  double length_unshortcut = 0.0;                ///< of `path_unshortcut` (m)
  double min_clearance = 0.0;  ///< exact distance from `path` to the nearest site (m)

  double connect_ms = 0.0;  ///< joining start and goal to the graph
  double astar_ms = 0.0;
  double shortcut_ms = 0.0;  ///< shortcutting and the clearance of the final path
  double total_ms = 0.0;     ///< the whole plan() call
};

/// Why an edge of the Voronoi diagram is (not) in the planning graph, checked in this order.
enum class EdgeState { kKept, kPrunedHull, kPrunedClearance, kPrunedFreeSpace };

/// One finite Voronoi edge (the dual of one Delaunay edge) with the exact minimum clearance.
struct VoronoiEdge {
  Eigen::Vector2d a, b;    ///< end points (Voronoi vertices = Delaunay circumcentres)
  double clearance = 0.0;  ///< minimum distance to the two generating sites along a-b (m)
  EdgeState state = EdgeState::kKept;
};

/// Build time per stage of the constructor (ms).
struct PlannerBuildTimings {
  double voronoi_ms = 0.0;  ///< Delaunay triangulation + dual edges + clearances
  double hull_ms = 0.0;     ///< Graham/Andrew scan
  double prune_ms = 0.0;    ///< hull, clearance and free-space tests
  double graph_ms = 0.0;    ///< vertex merging, adjacency, components, spatial indices
  double region_ms = 0.0;   ///< free regions of the triangulation (labels, locate grid)
  double total_ms = 0.0;
};

class VoronoiPlanner {
 public:
  /// Builds the diagram, hull, pruned graph and indices from the map points `sites` (map frame;
  /// non-finite points are dropped, duplicates merged). `free_mask`, when given, restricts edges
  /// and start/goal to observed free space. Throws std::invalid_argument when config.validate()
  /// or free_mask->validate() fails. An empty or degenerate map is not an error: plan() then
  /// returns kEmptyMap.
  VoronoiPlanner(const std::vector<Eigen::Vector2d>& sites, const VoronoiPlannerConfig& config,
                 std::optional<FreeMask> free_mask = std::nullopt);
  ~VoronoiPlanner();
  VoronoiPlanner(VoronoiPlanner&&) noexcept;
  VoronoiPlanner& operator=(VoronoiPlanner&&) noexcept;
  VoronoiPlanner(const VoronoiPlanner&) = delete;
  VoronoiPlanner& operator=(const VoronoiPlanner&) = delete;

  /// Plans from `start` to `goal` (map frame, m). Never throws on bad input: failures are
  /// returned as a status with a reason. Thread-safe (const, no shared scratch).
  PlanResult plan(const Eigen::Vector2d& start, const Eigen::Vector2d& goal) const;
  /// The same, keeping clear of `avoid` as well (live obstacles, map frame): the path keeps the
  /// clearance bounds from them as from sites, and graph edges with one within
  /// robot_radius + safety_margin are not used (so the route may go another way; passing beside
  /// one where the graph has no edge is LiveObstaclePlanner's job). Points within robot_radius
  /// of the start are ignored (the robot is there already); a goal that close to one is
  /// kGoalInCollision. min_clearance counts them.
  PlanResult plan(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                  const std::vector<Eigen::Vector2d>& avoid) const;
  /// The observed free space the planner was built with (none: the hull alone).
  const std::optional<FreeMask>& freeMask() const;

  const VoronoiPlannerConfig& config() const;
  /// The distinct finite sites actually used (after dropping non-finite and duplicates).
  const std::vector<Eigen::Vector2d>& sites() const;
  /// Every finite Voronoi edge with its clearance and state (kept and pruned; for pictures and
  /// rviz markers). Infinite rays are left out: they all leave the hull.
  const std::vector<VoronoiEdge>& edges() const;
  /// Convex hull of the sites, counter-clockwise.
  const std::vector<Eigen::Vector2d>& hull() const;
  const PlannerBuildTimings& buildTimings() const;
  /// The planning graph (kept edges, merged vertices).
  const PlannerGraph& graph() const;
  /// Distance from p to the nearest site (m); +inf without sites.
  double clearanceAt(const Eigen::Vector2d& p) const;
  /// Exact minimum distance from the segment a-b to the sites (m); +inf without sites.
  double segmentClearance(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;

  /// The built state, opaque here (src/core/planner/planner_impl.hpp: the query's steps are
  /// spread over a few sources of the planner library, which all name it).
  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace sparse_nav::core
