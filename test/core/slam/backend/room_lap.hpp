#pragma once
// The backend tests' room and lap (batch_pass_test, batch_pass_update_test): a 12 x 8 m room with
// three boxes, a lap round its middle and that lap's drifting odometry.

#include <cmath>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"
#include "synthetic_world.hpp"

namespace sparse_nav::core::testing {

inline std::vector<Segment> roomWorld() {
  std::vector<Segment> w;
  testing::addBox(w, {-6.0, -4.0}, {6.0, 4.0});
  testing::addBox(w, {-3.0, -1.0}, {-2.0, 0.5});
  testing::addBox(w, {2.0, 1.0}, {3.5, 1.6});
  testing::addBox(w, {0.5, -3.0}, {1.0, -2.2});
  return w;
}

/// A lap round the room's middle, 0.1 m apart.
inline std::vector<Pose2> lap() {
  std::vector<Pose2> out;
  for (int i = 0; i < 160; ++i) {
    const double t = 2.0 * M_PI * i / 160.0;
    out.push_back({4.0 * std::cos(t), 2.3 * std::sin(t), t + M_PI / 2.0});
  }
  return out;
}

/// The lap's odometry with a heading drift and a scale error.
inline std::vector<Pose2> odometryOf(const std::vector<Pose2>& truth) {
  std::vector<Pose2> out{truth.front()};
  for (std::size_t k = 1; k < truth.size(); ++k) {
    Pose2 inc = Pose2::between(truth[k - 1], truth[k]);
    inc.x *= 1.03;
    inc.yaw += 0.01;
    out.push_back(out.back() * inc);
  }
  return out;
}

}  // namespace sparse_nav::core::testing
