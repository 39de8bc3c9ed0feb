#include "sparse_nav/core/convex_hull.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/ch_graham_andrew.h>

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
  std::vector<Kernel::Point_2> in;
  in.reserve(points.size());
  for (const auto& p : points)
    if (std::isfinite(p.x()) && std::isfinite(p.y())) in.emplace_back(p.x(), p.y());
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
  const auto side = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const Eigen::Vector2d d = b - a;
    const double len = d.norm();
    return len > 0.0 ? cross(d, p - a) / len : 0.0;
  };
  if (side(o, vertices_[1]) < -tolerance || side(vertices_[n - 1], o) < -tolerance) return false;
  // Wedge o, v[k], v[k+1] containing p's direction, by binary search.
  std::size_t lo = 1, hi = n - 1;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    if (cross(vertices_[mid] - o, p - o) >= 0.0)
      lo = mid;
    else
      hi = mid;
  }
  return side(vertices_[lo], vertices_[lo + 1]) >= -tolerance;
}

}  // namespace sparse_nav::core
