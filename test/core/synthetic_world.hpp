#pragma once
// Line-segment worlds and an exact ray cast, for simulated laser scans in the core tests.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace sparse_nav::core::testing {

struct Segment {
  Eigen::Vector2d a, b;
};

/// Appends the four walls of the axis-aligned box [lo, hi].
inline void addBox(std::vector<Segment>& s, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  s.push_back({{lo.x(), lo.y()}, {hi.x(), lo.y()}});
  s.push_back({{hi.x(), lo.y()}, {hi.x(), hi.y()}});
  s.push_back({{hi.x(), hi.y()}, {lo.x(), hi.y()}});
  s.push_back({{lo.x(), hi.y()}, {lo.x(), lo.y()}});
}

/// Range from o along the unit direction dir to the nearest segment; infinity when none.
inline double castRay(const std::vector<Segment>& segs, const Eigen::Vector2d& o,
                      const Eigen::Vector2d& dir) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& s : segs) {
    const Eigen::Vector2d e = s.b - s.a;
    const double den = dir.x() * e.y() - dir.y() * e.x();
    if (std::abs(den) < 1e-12) continue;
    const Eigen::Vector2d w = s.a - o;
    const double t = (w.x() * e.y() - w.y() * e.x()) / den;
    const double u = (w.x() * dir.y() - w.y() * dir.x()) / den;
    if (t > 1e-9 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
  }
  return best;
}

}  // namespace sparse_nav::core::testing
