#pragma once
// Optional last step of the planner: greedy line-of-sight shortcutting. From each kept point the
// path jumps to a far following point it can see: galloping forward (2, 3, 5, 9, ... points on)
// until one is hidden, then bisecting between the last visible and that one — O(log n) tests
// per jump instead of one per point, which matters because the Voronoi path of a grid map has a
// vertex every few centimetres. Visibility is not monotone along the path, so this finds *a*
// far visible point, not always the farthest; every kept segment is tested, so the result is
// always valid. Visibility is the caller's test, which keeps the clearance bound (site distance
// >= bound) and observed free space.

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
