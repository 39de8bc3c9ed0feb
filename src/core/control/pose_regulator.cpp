#include "sparse_nav/core/control/pose_regulator.hpp"

#include <cmath>

namespace sparse_nav::core::control {

std::string PolarRegulatorConfig::validate() const {
  if (!std::isfinite(k_rho) || !std::isfinite(k_alpha) || !std::isfinite(k_beta))
    return "k_rho, k_alpha, k_beta must be finite";
  if (!(k_rho > 0.0)) return "k_rho > 0 violated (k_rho = " + std::to_string(k_rho) + ")";
  if (!(k_beta < 0.0)) return "k_beta < 0 violated (k_beta = " + std::to_string(k_beta) + ")";
  if (!(k_alpha - k_rho > 0.0))
    return "k_alpha - k_rho > 0 violated (k_alpha = " + std::to_string(k_alpha) +
           ", k_rho = " + std::to_string(k_rho) + ")";
  if (require_strong_stability && !(k_alpha + 5.0 / 3.0 * k_beta - 2.0 / M_PI * k_rho > 0.0))
    return "k_alpha + 5/3 k_beta - 2/pi k_rho > 0 (strong stability) violated";
  return "";
}

PolarCoordinates polarCoordinates(const Pose2& pose, const Pose2& goal) {
  const Pose2 r = Pose2::between(goal, pose);  // the robot in the goal frame
  PolarCoordinates p;
  p.rho = std::hypot(r.x, r.y);
  // At the goal itself the bearing is undefined; take the robot's heading as the line's
  // direction (alpha = 0), so beta = -theta still steers the yaw.
  const double line = p.rho > 1e-12 ? std::atan2(-r.y, -r.x) : r.yaw;
  p.alpha = normalizeAngle(line - r.yaw);
  p.beta = normalizeAngle(-r.yaw - p.alpha);
  return p;
}

bool goalIsBehind(const PolarCoordinates& p) {
  return !(p.alpha > -M_PI / 2.0 && p.alpha <= M_PI / 2.0);
}

VelocityCommand regulatePose(const PolarCoordinates& p, bool reverse,
                             const PolarRegulatorConfig& c) {
  if (!reverse) return {c.k_rho * p.rho, c.k_alpha * p.alpha + c.k_beta * p.beta};
  // On the goal itself polarCoordinates() gives alpha = 0, beta = -theta: the virtual robot's
  // alpha'' = 0 and beta'' = -theta'' = -theta are the same numbers.
  const bool at_goal = p.rho <= 1e-12;
  const double alpha = at_goal ? 0.0 : normalizeAngle(p.alpha + M_PI);
  const double beta = at_goal ? p.beta : normalizeAngle(p.beta + M_PI);
  return {-c.k_rho * p.rho, c.k_alpha * alpha + c.k_beta * beta};
}

}  // namespace sparse_nav::core::control
