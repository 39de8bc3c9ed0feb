#pragma once
// Nearest-edge queries over the planning graph, for joining start and goal to the graph: a
// uniform grid of cells, each listing the edges whose bounding box overlaps it. visitByDistance
// hands edges over nearest first, so the planner can stop at the first reachable one.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "sparse_nav/core/planner/planner_graph.hpp"

namespace sparse_nav::core {

class EdgeIndex {
 public:
  EdgeIndex() = default;
  explicit EdgeIndex(const PlannerGraph& graph);

  /// Calls visit(edge, distance, closest point on the edge) for every edge within max_distance
  /// of p (+inf: every edge), in order of increasing distance, until visit returns false.
  void visitByDistance(const PlannerGraph& graph, const Eigen::Vector2d& p, double max_distance,
                       const std::function<bool(int, double, const Eigen::Vector2d&)>& visit) const;

 private:
  std::vector<std::uint32_t> offsets_;  ///< per cell, size cells + 1
  std::vector<int> edges_;
  double origin_x_ = 0.0, origin_y_ = 0.0, cell_ = 1.0, inv_cell_ = 1.0;
  int width_ = 0, height_ = 0;
};

}  // namespace sparse_nav::core
