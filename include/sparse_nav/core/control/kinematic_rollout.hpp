#pragma once
// Closed-loop rollout of the TwoStageController on an ideal unicycle (the base executes the
// command exactly, integrated along the arc over each control period). Used by the kinematic
// benchmark (bench/controller_kinematic.cpp) and its gtest twin to check that every start pose
// reaches the goal pose and that the limits are never exceeded.

#include <vector>

#include "sparse_nav/core/control/two_stage_controller.hpp"
#include "sparse_nav/core/control/unicycle.hpp"

namespace sparse_nav::core::control {

struct RolloutResult {
  bool reached = false;                     ///< status kSucceeded and inside both tolerances
  double time = 0.0;                        ///< s until kSucceeded (or max_time)
  double final_xy_error = 0.0;              ///< m
  double final_yaw_error = 0.0;             ///< rad, signed
  double max_abs_v = 0.0, max_abs_w = 0.0;  ///< m/s, rad/s over all commands
  double max_forward_v = 0.0, max_reverse_v = 0.0;  ///< m/s, split by direction
  double max_abs_linear_acceleration = 0.0;         ///< m/s^2, |dv| / dt between commands
  double max_abs_angular_acceleration = 0.0;        ///< rad/s^2
  int stage2_w_sign_changes = 0;  ///< sign changes of w (|w| > 1e-3) after the switch to stage 2
  bool used_reverse = false;
  bool entered_stage2 = false;
  int steps = 0;
};

/// Runs the controller from `start` (at rest) along `path` to `goal` at `period` s per cycle.
RolloutResult rolloutKinematic(const TwoStageControllerConfig& config, const Pose2& start,
                               const Pose2& goal, const std::vector<PathPoint>& path, double period,
                               double max_time);

/// A straight path from `from` to `to` with a point every `spacing` m (what a planner gives on
/// open floor).
std::vector<PathPoint> straightPath(const Pose2& from, const Pose2& to, double spacing = 0.05);

}  // namespace sparse_nav::core::control
