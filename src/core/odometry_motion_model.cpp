#include "sparse_nav/core/odometry_motion_model.hpp"

#include <cmath>

namespace sparse_nav::core {

OdometryMotionNoise odometryMotionNoise(const Pose2& inc, double alpha1, double alpha2,
                                        double alpha3, double alpha4) {
  OdometryMotionNoise m;
  m.trans = std::hypot(inc.x, inc.y);
  if (m.trans > 0.01) {
    m.rot1 = std::atan2(inc.y, inc.x);
    if (std::abs(m.rot1) > M_PI / 2) m.rot1 = normalizeAngle(m.rot1 - M_PI);  // backwards
  }
  m.rot2 = normalizeAngle(inc.yaw - m.rot1);
  m.s_rot1 = alpha1 * std::abs(m.rot1) + alpha2 * m.trans;
  m.s_rot2 = alpha1 * std::abs(m.rot2) + alpha2 * m.trans;
  m.s_trans = alpha3 * m.trans + alpha4 * (std::abs(m.rot1) + std::abs(m.rot2));
  return m;
}

}  // namespace sparse_nav::core
