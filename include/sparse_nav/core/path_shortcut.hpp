#pragma once
// Optional last step of the planner: greedy line-of-sight shortcutting. From each kept point the
// path jumps to the farthest following point that is still visible through a run of visible
// points (the first blocked one stops the run), so the cost is linear in the path length.
// Visibility is the caller's test, which keeps the clearance bound (site distance >= bound) and
// observed free space.

#include <Eigen/Core>
#include <functional>
#include <vector>

namespace sparse_nav::core {

using SegmentTest = std::function<bool(const Eigen::Vector2d&, const Eigen::Vector2d&)>;

/// The shortcut path (same first and last point; a subsequence of `path`).
std::vector<Eigen::Vector2d> shortcutPath(const std::vector<Eigen::Vector2d>& path,
                                          const SegmentTest& visible);

/// Sum of segment lengths.
double pathLength(const std::vector<Eigen::Vector2d>& path);

}  // namespace sparse_nav::core
