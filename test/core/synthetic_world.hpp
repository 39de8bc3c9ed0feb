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

/// An 8 x 6 m room with two boxes in it, (2, 1.5)-(2.6, 2.1) and (5.5, 3.5)-(6.3, 4.0): the
/// world of the map-keeps-up tests (forgetting, holding back).
inline std::vector<Segment> roomWithTwoBoxes() {
  std::vector<Segment> s;
  addBox(s, {0.0, 0.0}, {8.0, 6.0});
  addBox(s, {2.0, 1.5}, {2.6, 2.1});
  addBox(s, {5.5, 3.5}, {6.3, 4.0});
  return s;
}

/// The map-keeps-up tests' drive through roomWithTwoBoxes(): along y = 1 from x = 1 to 7 and back
/// along y = 4.7, a pose every 0.1 m.
inline std::vector<Pose2> thereAndBack() {
  std::vector<Pose2> path;
  for (double x = 1.0; x <= 7.0 + 1e-9; x += 0.1) path.emplace_back(x, 1.0, 0.0);
  for (double x = 7.0; x >= 1.0 - 1e-9; x -= 0.1) path.emplace_back(x, 4.7, M_PI);
  return path;
}

/// Distance from q to the nearest of `segs` (infinity when there are none).
inline double distanceToSegments(const std::vector<Segment>& segs, const Eigen::Vector2d& q) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& s : segs) {
    const Eigen::Vector2d e = s.b - s.a;
    const double t = std::clamp((q - s.a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (s.a + t * e - q).norm());
  }
  return best;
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

/// The fixtures' 360-beam scanner without its ranges: 1 degree apart from -pi, ranges
/// 0.02..range_max m.
inline LaserScan scanner360(double stamp, double range_max) {
  LaserScan s;
  s.stamp = stamp;
  s.angle_min = -M_PI;
  s.angle_increment = M_PI / 180.0;
  s.range_min = 0.02;
  s.range_max = range_max;
  return s;
}

/// A 360-beam scanner at `base` (1 degree apart from -pi, range 0.02..30 m, N(0, 1 cm) noise;
/// no return = range_max): every place of a room is seen at once.
inline LaserScan scanAt(const std::vector<Segment>& world, const Pose2& base, double stamp,
                        std::mt19937& rng) {
  LaserScan s = scanner360(stamp, 30.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (int i = 0; i < 360; ++i) {
    const double a = base.yaw + s.angle_min + i * s.angle_increment;
    const double r = castRay(world, base.translation(), Eigen::Vector2d(std::cos(a), std::sin(a)));
    s.ranges.push_back(std::isfinite(r) ? static_cast<float>(r + noise(rng))
                                        : static_cast<float>(s.range_max));
  }
  return s;
}

/// A scan that matches nothing in a room: returns at 25 m all around (a window onto the
/// outside, say), far beyond every wall, 360 beams as scanAt's. Enough points: rejected, not
/// "too few points".
inline LaserScan garbageScan(double stamp) {
  LaserScan s = scanner360(stamp, 30.0);
  s.ranges.assign(360, 25.0f);
  return s;
}

}  // namespace sparse_nav::core::testing
