#pragma once
// Nearest-site and segment-clearance queries over the map points for the planner's collision
// tests (start/goal, the segments joining them to the graph, shortcuts, the final path's
// clearance): a dense uniform grid of cells in compressed form (cell -> site indices), built once.
// Queries are exact (point-to-segment distances to every site in the cells that can matter).

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace sparse_nav::core {

class SiteIndex {
 public:
  SiteIndex() = default;
  /// `cell` is the grid's cell edge (m); it is enlarged if the grid would exceed ~4M cells.
  SiteIndex(const std::vector<Eigen::Vector2d>& sites, double cell);

  bool empty() const { return sites_.empty(); }
  /// Distance from p to the nearest site; +inf when there are none.
  double nearestDistance(const Eigen::Vector2d& p) const;
  /// min(upper, exact distance from segment a-b to the nearest site): exact whenever the true
  /// value is below `upper`, so pass an upper bound (e.g. the clearance at an end point).
  double segmentClearance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double upper) const;
  /// Like segmentClearance, and `*site` is set to the site at that distance (left alone when no
  /// site is closer than `upper`).
  double nearestSiteToSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double upper,
                              Eigen::Vector2d* site) const;
  /// True when no site is closer than r to the segment a-b.
  bool segmentIsClear(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double r) const;

 private:
  template <typename Reach, typename Visit>
  void forCellsNearSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, Reach&& reach,
                           Visit&& visit) const;
  template <typename Visit>
  void forCellsInBox(double x0, double y0, double x1, double y1, Visit&& visit) const;

  std::vector<Eigen::Vector2d> sites_;  ///< sorted by cell
  std::vector<std::uint32_t> offsets_;  ///< per cell, size cells + 1
  double origin_x_ = 0.0, origin_y_ = 0.0, cell_ = 1.0, inv_cell_ = 1.0;
  int width_ = 0, height_ = 0;
};

}  // namespace sparse_nav::core
