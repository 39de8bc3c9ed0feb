#include "sparse_nav/core/planner/convex_hull.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/ch_graham_andrew.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>

namespace sparse_nav::core {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

}  // namespace

std::vector<Eigen::Vector2d> convexHull(const std::vector<Eigen::Vector2d>& points) {
  // Akl-Toussaint heuristic (Akl & Toussaint 1978): the points extreme in x, y, x + y and x - y
  // span an octagon inside the hull; points strictly inside it are no hull vertices, so only
  // the rest go to Graham's scan. On a map that is mostly interior walls that is a few percent.
  std::vector<Eigen::Vector2d> finite;
  finite.reserve(points.size());
  for (const auto& p : points)
    if (std::isfinite(p.x()) && std::isfinite(p.y())) finite.push_back(p);
  std::vector<Eigen::Vector2d> octagon;
  if (!finite.empty()) {
    const std::array<Eigen::Vector2d, 8> directions = {
        Eigen::Vector2d(1, 0),  Eigen::Vector2d(1, 1),  Eigen::Vector2d(0, 1),
        Eigen::Vector2d(-1, 1), Eigen::Vector2d(-1, 0), Eigen::Vector2d(-1, -1),
        Eigen::Vector2d(0, -1), Eigen::Vector2d(1, -1)};  // counter-clockwise
    std::array<std::size_t, 8> best{};
    for (std::size_t i = 1; i < finite.size(); ++i)
      for (int k = 0; k < 8; ++k)
        if (directions[k].dot(finite[i]) > directions[k].dot(finite[best[k]])) best[k] = i;
    for (int k = 0; k < 8; ++k)
      if (octagon.empty() || finite[best[k]] != octagon.back()) octagon.push_back(finite[best[k]]);
    while (octagon.size() > 1 && octagon.front() == octagon.back()) octagon.pop_back();
  }
  // Strictly inside, with a margin far above rounding (the scale of the coordinates x 1e-9):
  // a point on or near the octagon's boundary is always kept.
  double scale = 1.0;
  for (const auto& v : octagon) scale = std::max(scale, v.cwiseAbs().maxCoeff());
  struct Side {
    Eigen::Vector2d a, d;
    double min_cross;  ///< margin * |d|
  };
  std::vector<Side> sides;
  for (std::size_t k = 0; octagon.size() >= 3 && k < octagon.size(); ++k) {
    const Eigen::Vector2d d = octagon[(k + 1) % octagon.size()] - octagon[k];
    sides.push_back({octagon[k], d, 1e-9 * scale * d.norm()});
  }
  const auto strictlyInside = [&](const Eigen::Vector2d& p) {
    if (sides.empty()) return false;
    for (const Side& side : sides)
      if (cross(side.d, p - side.a) <= side.min_cross) return false;
    return true;
  };
  std::vector<Kernel::Point_2> in;
  for (const auto& p : finite)
    if (!strictlyInside(p)) in.emplace_back(p.x(), p.y());
  std::vector<Kernel::Point_2> hull;
  CGAL::ch_graham_andrew(in.begin(), in.end(), std::back_inserter(hull));
  std::vector<Eigen::Vector2d> out;
  out.reserve(hull.size());
  for (const auto& p : hull) out.emplace_back(p.x(), p.y());
  return out;
}

ConvexPolygon::ConvexPolygon(std::vector<Eigen::Vector2d> ccw_vertices)
    : vertices_(std::move(ccw_vertices)) {}

bool ConvexPolygon::contains(const Eigen::Vector2d& p, double tolerance) const {
  const std::size_t n = vertices_.size();
  if (n < 3) return false;
  const Eigen::Vector2d& o = vertices_[0];
  // Signed distance of p to the line a->b (positive: left, inside for a ccw polygon).
  // p is more than `tolerance` right of (outside) the line a->b: cross / |d| < -tolerance,
  // compared squared to save the square root.
  const auto outside = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const Eigen::Vector2d d = b - a;
    const double c = cross(d, p - a);
    return c < 0.0 && c * c > tolerance * tolerance * d.squaredNorm();
  };
  if (outside(o, vertices_[1]) || outside(vertices_[n - 1], o)) return false;
  // Wedge o, v[k], v[k+1] containing p's direction, by binary search.
  std::size_t lo = 1, hi = n - 1;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    if (cross(vertices_[mid] - o, p - o) >= 0.0)
      lo = mid;
    else
      hi = mid;
  }
  return !outside(vertices_[lo], vertices_[lo + 1]);
}

}  // namespace sparse_nav::core
