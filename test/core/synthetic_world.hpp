#pragma once
// Line-segment worlds and an exact ray cast, for simulated laser scans in the core tests.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "sparse_nav/core/common/laser_scan.hpp"
#include "sparse_nav/core/common/pose2.hpp"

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

/// A 360-beam scanner at `base` (1 degree apart from -pi, range 0.02..30 m, N(0, 1 cm) noise;
/// no return = range_max): every place of a room is seen at once.
inline LaserScan scanAt(const std::vector<Segment>& world, const Pose2& base, double stamp,
                        std::mt19937& rng) {
  LaserScan s;
  s.stamp = stamp;
  s.angle_min = -M_PI;
  s.angle_increment = M_PI / 180.0;
  s.range_min = 0.02;
  s.range_max = 30.0;
  std::normal_distribution<double> noise(0.0, 0.01);
  for (int i = 0; i < 360; ++i) {
    const double a = base.yaw + s.angle_min + i * s.angle_increment;
    const double r = castRay(world, base.translation(), Eigen::Vector2d(std::cos(a), std::sin(a)));
    s.ranges.push_back(std::isfinite(r) ? static_cast<float>(r + noise(rng))
                                        : static_cast<float>(s.range_max));
  }
  return s;
}

}  // namespace sparse_nav::core::testing
