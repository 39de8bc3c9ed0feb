#include "sparse_nav/core/control/kinematic_rollout.hpp"

#include <algorithm>
#include <cmath>

namespace sparse_nav::core::control {

std::vector<PathPoint> straightPath(const Pose2& from, const Pose2& to, double spacing) {
  const double length = std::hypot(to.x - from.x, to.y - from.y);
  const int n = std::max(1, static_cast<int>(std::ceil(length / spacing)));
  std::vector<PathPoint> path;
  for (int i = 0; i <= n; ++i) {
    const double s = static_cast<double>(i) / n;
    path.push_back({from.x + s * (to.x - from.x), from.y + s * (to.y - from.y)});
  }
  return path;
}

RolloutResult rolloutKinematic(const TwoStageControllerConfig& config, const Pose2& start,
                               const Pose2& goal, const std::vector<PathPoint>& path, double period,
                               double max_time) {
  TwoStageController controller(config);
  controller.reset(path, goal);
  RolloutResult r;
  Pose2 pose = start;
  VelocityCommand previous;
  double last_sign = 0.0;
  for (double t = 0.0; t < max_time; t += period) {
    const ControllerOutput out = controller.compute(pose, previous, period);
    const VelocityCommand& c = out.command;
    ++r.steps;
    r.max_abs_v = std::max(r.max_abs_v, std::abs(c.v));
    r.max_forward_v = std::max(r.max_forward_v, c.v);
    r.max_reverse_v = std::max(r.max_reverse_v, -c.v);
    r.max_abs_w = std::max(r.max_abs_w, std::abs(c.w));
    r.max_abs_linear_acceleration =
        std::max(r.max_abs_linear_acceleration, std::abs(c.v - previous.v) / period);
    r.max_abs_angular_acceleration =
        std::max(r.max_abs_angular_acceleration, std::abs(c.w - previous.w) / period);
    const bool stage2 = out.phase != ControllerPhase::kFollowPath;
    if (stage2) {
      r.entered_stage2 = true;
      if (out.reverse) r.used_reverse = true;
      if (std::abs(c.w) > 1e-3) {
        const double sign = c.w > 0.0 ? 1.0 : -1.0;
        if (last_sign != 0.0 && sign != last_sign) ++r.stage2_w_sign_changes;
        last_sign = sign;
      }
    } else {
      last_sign = 0.0;
    }
    if (out.status == ControllerStatus::kSucceeded) {
      r.time = t;
      break;
    }
    pose = integrateUnicycle(pose, c, period);
    previous = c;
    r.time = t + period;
  }
  r.final_xy_error = std::hypot(goal.x - pose.x, goal.y - pose.y);
  r.final_yaw_error = normalizeAngle(goal.yaw - pose.yaw);
  r.reached = controller.phase() == ControllerPhase::kSucceeded &&
              r.final_xy_error <= config.xy_tolerance &&
              std::abs(r.final_yaw_error) <= config.yaw_tolerance;
  return r;
}

}  // namespace sparse_nav::core::control
