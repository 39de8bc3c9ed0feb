#pragma once
// Optional last step of the planner: greedy line-of-sight shortcutting. From each kept point the
// path jumps to a far following point it can see: galloping forward (2, 3, 5, 9, ... points on)
// until one is hidden, then bisecting between the last visible and that one — O(log n) tests
// per jump instead of one per point, which matters because the Voronoi path of a grid map has a
// vertex every few centimetres. Visibility is not monotone along the path, so this finds *a*
// far visible point, not always the farthest; every kept segment is tested, so the result is
// always valid. Visibility is the caller's test, which keeps the clearance bound (site distance
// >= bound) and observed free space. The corners of such a path are still Voronoi points, in
// the middle of the corridor; pullTaut then moves them towards the inside of each bend.

#include <Eigen/Core>
#include <functional>
#include <vector>

namespace sparse_nav::core {

using SegmentTest = std::function<bool(const Eigen::Vector2d&, const Eigen::Vector2d&)>;

/// The shortcut path (same first and last point; a subsequence of `path`).
std::vector<Eigen::Vector2d> shortcutPath(const std::vector<Eigen::Vector2d>& path,
                                          const SegmentTest& visible);

/// `path` with points inserted so that no segment is longer than max_step (m): the shortcut can
/// then leave a long Voronoi edge part-way along instead of only at its ends.
std::vector<Eigen::Vector2d> densifyPath(const std::vector<Eigen::Vector2d>& path, double max_step);

/// String pulling after shortcutting: each sweep puts a midpoint on every segment (so a bend
/// can gain a corner), then moves each interior point towards the chord of its two
/// neighbours (the point of that chord nearest to it): all the way if both its segments stay
/// `visible`, else by a fraction found by bisection (to 1/16), and the shortcut is run again after
/// each sweep (it drops the points that reached a chord). |a - q| + |q - c| is convex in q and
/// smallest on the chord, so no move lengthens the path; every segment of the result has
/// passed `visible`. At most `sweeps` sweeps (stops early when nothing moves).
std::vector<Eigen::Vector2d> pullTaut(std::vector<Eigen::Vector2d> path, const SegmentTest& visible,
                                      int sweeps);

/// Sum of segment lengths.
double pathLength(const std::vector<Eigen::Vector2d>& path);
/// Smallest distance from the polyline `path` to any of `points` (brute force: for the few live
/// obstacles of one query, not for map sites); +inf when either has nothing to measure.
double pathDistance(const std::vector<Eigen::Vector2d>& path,
                    const std::vector<Eigen::Vector2d>& points);

}  // namespace sparse_nav::core
