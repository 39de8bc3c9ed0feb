#pragma once
// The loop closure tests' world and runs (batch_loop_closure_test, online_back_end_test): a ring
// corridor walked twice, scans of it, and a drifted front end's poses.

#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "sparse_nav/core/common/scan_points.hpp"
#include "sparse_nav/core/slam/backend/batch_loop_closure.hpp"
#include "synthetic_world.hpp"

namespace sparse_nav::core::testing {

using Vec = Eigen::Vector2d;

/// A ring corridor 3 m wide round a 18 x 8 m block, with niches and pillars so that a position
/// along each corridor is observable.
inline std::vector<Segment> ringWorld() {
  std::vector<Segment> s;
  addBox(s, {0.0, 0.0}, {24.0, 14.0});
  addBox(s, {3.0, 3.0}, {21.0, 11.0});
  for (const auto& [lo, hi] : std::vector<std::pair<Vec, Vec>>{{{5.0, 0.0}, {5.6, 0.5}},
                                                               {{11.0, 0.0}, {11.4, 0.8}},
                                                               {{17.0, 0.0}, {18.0, 0.4}},
                                                               {{23.4, 5.0}, {24.0, 5.5}},
                                                               {{23.5, 9.0}, {24.0, 10.0}},
                                                               {{8.0, 13.4}, {8.8, 14.0}},
                                                               {{15.0, 13.6}, {15.3, 14.0}},
                                                               {{0.0, 6.0}, {0.6, 6.4}},
                                                               {{0.0, 10.0}, {0.4, 11.0}},
                                                               {{9.0, 2.6}, {9.5, 3.0}},
                                                               {{14.0, 11.0}, {14.6, 11.5}}})
    addBox(s, lo, hi);
  return s;
}

/// Two laps of the corridor's midline, a scan every 0.4 m and every 0.4 rad at the corners.
inline std::vector<Pose2> twoLaps() {
  const std::vector<Vec> corners{{1.5, 1.5}, {22.5, 1.5}, {22.5, 12.5}, {1.5, 12.5}};
  std::vector<Pose2> out;
  double yaw = 0.0;
  for (int lap = 0; lap < 2; ++lap)
    for (std::size_t c = 0; c < corners.size(); ++c) {
      const Vec a = corners[c], b = corners[(c + 1) % corners.size()];
      const double heading = std::atan2(b.y() - a.y(), b.x() - a.x());
      for (; std::abs(normalizeAngle(heading - yaw)) > 0.4; yaw = normalizeAngle(yaw + 0.4))
        out.push_back({a.x(), a.y(), yaw});
      yaw = heading;
      const int steps = static_cast<int>(std::round((b - a).norm() / 0.4));
      for (int k = 0; k < steps; ++k) {
        const Vec p = a + (b - a) * (static_cast<double>(k) / steps);
        out.push_back({p.x(), p.y(), yaw});
      }
    }
  return out;
}

/// A scan at `truth` as points in the base frame (1 cm range noise): by default 180 beams over
/// 180 deg (both ends in) reaching 15 m; a full circle (fov 2 pi) has no duplicate beam.
inline BatchScan batchScanAt(const std::vector<Segment>& world, const Pose2& truth,
                             std::mt19937& rng, int beams = 180, double fov = M_PI,
                             double max_range = 15.0) {
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<Vec> points;
  const double gaps = fov >= 2.0 * M_PI ? beams : beams - 1;
  for (int i = 0; i < beams; ++i) {
    const double a = -fov / 2 + i * fov / gaps;
    const Vec dir(std::cos(truth.yaw + a), std::sin(truth.yaw + a));
    const double r = castRay(world, Vec(truth.x, truth.y), dir);
    if (!(r < max_range)) continue;
    points.push_back((r + noise(rng)) * Vec(std::cos(a), std::sin(a)));
  }
  std::vector<Vec> normals;
  estimateScanNormals(points, Vec::Zero(), 0.3, 6, normals);
  BatchScan s;
  for (const int i : voxelSubsample(points, 0.08)) {
    s.points.push_back(points[static_cast<std::size_t>(i)]);
    s.normals.push_back(normals[static_cast<std::size_t>(i)]);
  }
  return s;
}

/// The true trajectory walked with a heading drift of `drift` rad per metre and a 1 % scale
/// error: what a front end without loop closure and its odometry report.
inline std::vector<Pose2> drifted(const std::vector<Pose2>& truth, double drift) {
  const double scale = 1.01;
  std::vector<Pose2> out{truth.front()};
  for (std::size_t k = 1; k < truth.size(); ++k) {
    Pose2 inc = Pose2::between(truth[k - 1], truth[k]);
    const double step = std::hypot(inc.x, inc.y);
    inc.x *= scale;
    inc.y *= scale;
    inc.yaw += drift * step;
    out.push_back(out.back() * inc);
  }
  return out;
}

inline std::vector<BatchScan> runOf(const std::vector<Pose2>& truth,
                                    const std::vector<Pose2>& front) {
  const std::vector<Segment> world = ringWorld();
  std::mt19937 rng(7);
  std::vector<BatchScan> scans;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    BatchScan s = batchScanAt(world, truth[k], rng);
    s.pose = front[k];
    s.odometry = front[k];
    scans.push_back(std::move(s));
  }
  return scans;
}

}  // namespace sparse_nav::core::testing
