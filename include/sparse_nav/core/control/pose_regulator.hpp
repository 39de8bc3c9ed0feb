#pragma once
// Stage 2 of the two-stage controller: pose regulation by the polar-coordinate law of
//   M. Aicardi, G. Casalino, A. Bicchi, A. Balestrino, "Closed loop steering of unicycle-like
//   vehicles via Lyapunov techniques", IEEE Robotics & Automation Magazine 2(1), 1995, and
//   A. Astolfi, "Exponential stabilization of a wheeled mobile robot via discontinuous
//   control", J. Dyn. Sys., Meas., Control 121(1), 1999,
// as written in R. Siegwart, I. Nourbakhsh, "Introduction to Autonomous Mobile Robots", §3.6.
//
// Sign conventions (the classic bug is the sign of beta). With the robot at (x, y, theta) in
// the GOAL frame (goal at the origin, goal heading = +x):
//   rho   = sqrt(x^2 + y^2)                       distance to the goal
//   alpha = normalize(atan2(-y, -x) - theta)      bearing of the goal seen from the robot
//   beta  = normalize(-theta - alpha)             = -(direction of the robot->goal line), i.e.
//                                                   minus the heading the robot would have if
//                                                   it drove straight to the goal
//   v = k_rho * rho,   w = k_alpha * alpha + k_beta * beta
// At the goal alpha = beta = 0, so theta = -(alpha + beta) = 0: the goal heading is reached.
// The closed loop is locally exponentially stable for k_rho > 0, k_beta < 0,
// k_alpha - k_rho > 0; it is strongly stable (alpha keeps its half-plane, the robot never
// turns around) when additionally k_alpha + (5/3) k_beta - (2/pi) k_rho > 0 (Siegwart eq. 3.66).
//
// Reverse: when the goal is behind (alpha not in (-pi/2, pi/2]), the law is applied to a
// virtual robot whose forward axis is the real robot's backward axis, steering to a virtual goal
// turned by pi about the goal position (so the virtual robot's final heading pi is the real
// robot's heading 0). In that frame theta'' = theta and x'' = -x, y'' = -y, hence
//   alpha'' = normalize(alpha + pi),  beta'' = normalize(beta + pi),  v = -k_rho * rho,
//   w = k_alpha * alpha'' + k_beta * beta''.
// (Flipping alpha alone converges to the goal position facing the wrong way.) The direction is
// chosen when stage 2 starts and kept: re-deciding every cycle would chatter at alpha = +-pi/2.

#include <string>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/control/velocity_limiter.hpp"

namespace sparse_nav::core::control {

struct PolarRegulatorConfig {
  double k_rho = 1.0;                    ///< 1/s
  double k_alpha = 2.7;                  ///< 1/s
  double k_beta = -0.5;                  ///< 1/s
  bool require_strong_stability = true;  ///< validate() checks k_alpha + 5/3 k_beta - 2/pi k_rho
  bool allow_reverse = true;             ///< drive backwards to a goal that is behind
  /// Returns "" or the first violated condition by name: "k_rho > 0", "k_beta < 0",
  /// "k_alpha - k_rho > 0", "k_alpha + 5/3 k_beta - 2/pi k_rho > 0 (strong stability)".
  std::string validate() const;
};

struct PolarCoordinates {
  double rho = 0.0;
  double alpha = 0.0;
  double beta = 0.0;
};

/// rho, alpha, beta of `pose` with respect to `goal` (both in one frame), forward direction.
PolarCoordinates polarCoordinates(const Pose2& pose, const Pose2& goal);

/// True when the goal lies behind the robot: alpha outside (-pi/2, pi/2].
bool goalIsBehind(const PolarCoordinates& p);

/// The law's desired command (unlimited). `reverse` selects the backward formulation.
VelocityCommand regulatePose(const PolarCoordinates& p, bool reverse,
                             const PolarRegulatorConfig& config);

}  // namespace sparse_nav::core::control
