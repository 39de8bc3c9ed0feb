#pragma once
// The unicycle (differential-drive) motion model: constant (v, w) over dt, integrated exactly
// along the arc. Shared by the controller's kinematic rollout and the simulator's base.

#include <cmath>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/control/velocity_limiter.hpp"

namespace sparse_nav::core::control {

inline Pose2 integrateUnicycle(const Pose2& p, const VelocityCommand& c, double dt) {
  const double dyaw = c.w * dt;
  if (std::abs(dyaw) < 1e-9) {
    const double mid = p.yaw + 0.5 * dyaw;
    return {p.x + c.v * dt * std::cos(mid), p.y + c.v * dt * std::sin(mid),
            normalizeAngle(p.yaw + dyaw)};
  }
  const double r = c.v / c.w;
  return {p.x + r * (std::sin(p.yaw + dyaw) - std::sin(p.yaw)),
          p.y - r * (std::cos(p.yaw + dyaw) - std::cos(p.yaw)), normalizeAngle(p.yaw + dyaw)};
}

}  // namespace sparse_nav::core::control
