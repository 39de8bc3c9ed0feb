#pragma once
// The two-stage motion controller of the poster "Efficient 2D-Navigation for Mobile Service
// Robots": stage 1 follows the planned path (Regulated Pure Pursuit, path_follower.hpp), stage 2
// regulates the final pose (the polar law of Aicardi et al. / Astolfi, pose_regulator.hpp).
//
// Phases per goal:
//   kFollowPath   -> kRegulatePose  when the goal is nearer than switch_in_distance, both along
//                                   the remaining path and in a straight line (a path that
//                                   passes near its goal early does not switch early);
//   kRegulatePose -> kFollowPath    when it is further than switch_out_distance (> in: the
//                                   hysteresis keeps a robot at the boundary from chattering);
//   kRegulatePose -> kRotateToGoal  when rho < position_reached_fraction * xy_tolerance: the
//                                   polar law converges rho, alpha, beta together, but with
//                                   velocity saturation and a discrete control period it can
//                                   arrive with a yaw residual of a few degrees; the robot then
//                                   turns in place (w = rotate_gain * yaw error). Back to
//                                   kRegulatePose if rho exceeds xy_tolerance;
//   kRotateToGoal -> kStopping      when |yaw error| < yaw_reached_fraction * yaw_tolerance, and
//                                   so is the error left after braking from the current turn
//                                   rate at the angular deceleration limit (w|w| / 2 alpha_max;
//                                   the polar law can hand over while turning fast);
//   kStopping     -> kSucceeded     when the limited command has ramped to exactly zero and the
//                                   pose is inside xy_tolerance and yaw_tolerance (else back to
//                                   kRegulatePose).
// Every command passes through limitVelocity(), starting from the previous command (or the
// measured velocity after reset()), so velocity and acceleration limits hold on every cycle,
// including the switch and the stop. Invalid input (non-finite pose or velocity) gives a
// ramped stop (target zero, deceleration limited; exactly zero from rest) and status
// kInvalidInput with a reason; the goal is kept, so valid input resumes it.
//
// A nodelet needs: controller.reset(path, goal); every cycle
//   out = controller.compute(pose, measured_velocity, dt); publish out.command;
//   if (out.status == ControllerStatus::kSucceeded) report success.

#include <string>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/control/path_follower.hpp"
#include "sparse_nav/core/control/pose_regulator.hpp"
#include "sparse_nav/core/control/velocity_limiter.hpp"

namespace sparse_nav::core::control {

struct TwoStageControllerConfig {
  PurePursuitConfig follower;
  PolarRegulatorConfig regulator;
  VelocityLimits limits;
  double switch_in_distance = 0.5;          ///< m, d_in: enter stage 2
  double switch_out_distance = 0.8;         ///< m, d_out > d_in: back to stage 1
  double xy_tolerance = 0.10;               ///< m
  double yaw_tolerance = 0.0872664626;      ///< rad (5 deg)
  double position_reached_fraction = 0.25;  ///< of xy_tolerance: polar law -> rotate in place
  double yaw_reached_fraction = 0.5;        ///< of yaw_tolerance: rotate in place -> stop
  double rotate_gain = 1.5;                 ///< 1/s, final rotation in place
  double nominal_period = 0.05;  ///< s, used when compute() gets a non-finite or non-positive dt
  std::string validate() const;  ///< "" or a message naming the bad field (nested: follower.*)
};

enum class ControllerPhase {
  kIdle,
  kFollowPath,
  kRegulatePose,
  kRotateToGoal,
  kStopping,
  kSucceeded
};
enum class ControllerStatus { kIdle, kActive, kSucceeded, kInvalidInput };

const char* toString(ControllerPhase phase);
const char* toString(ControllerStatus status);

struct ControllerOutput {
  VelocityCommand command;  ///< limited: send this
  ControllerPhase phase = ControllerPhase::kIdle;
  ControllerStatus status = ControllerStatus::kIdle;
  std::string reason;             ///< why the status is kInvalidInput
  double distance_to_goal = 0.0;  ///< m, straight line
  double yaw_error = 0.0;         ///< rad, goal yaw - robot yaw, normalised
  PolarCoordinates polar;         ///< valid in stage 2 phases
  bool reverse = false;           ///< stage 2 drives backwards
};

class TwoStageController {
 public:
  /// Throws std::invalid_argument with validate()'s message.
  explicit TwoStageController(const TwoStageControllerConfig& config);
  TwoStageController(const TwoStageController&) = delete;
  TwoStageController& operator=(const TwoStageController&) = delete;

  /// Starts a new goal. `path` (map frame) should end at the goal; an empty or one-point path
  /// means "regulate straight to the goal" (stage 2 at once, or stage 1 along the segment to
  /// the goal when further than switch_in_distance). Returns "" or why the input is refused
  /// (non-finite goal or path point, negative clearance); on refusal the controller is idle.
  /// The first compute() after a reset ramps from the *measured* velocity (clamped to the
  /// bounds), so a new goal mid-motion, or after a pause in which something else moved or
  /// stopped the robot, starts from what the base is doing.
  std::string reset(const std::vector<PathPoint>& path, const Pose2& goal);
  /// Forgets the goal; compute() then ramps to zero and reports kIdle.
  void cancel();

  /// One control cycle. `pose` in the path's frame, `velocity` the measured base velocity,
  /// `dt` the time since the last call (s).
  ControllerOutput compute(const Pose2& pose, const VelocityCommand& velocity, double dt);

  void setClearanceFunction(ClearanceFunction f) { clearance_ = std::move(f); }
  const TwoStageControllerConfig& config() const { return config_; }
  ControllerPhase phase() const { return phase_; }
  const VelocityCommand& lastCommand() const { return last_command_; }

 private:
  VelocityCommand stage2Command(const Pose2& pose, ControllerOutput& out);

  TwoStageControllerConfig config_;
  std::vector<PathPoint> path_;
  Pose2 goal_;
  PathProgress progress_;
  ControllerPhase phase_ = ControllerPhase::kIdle;
  bool reverse_ = false;
  bool have_previous_ = false;  ///< last_command_ is meaningful (else start from measurement)
  VelocityCommand last_command_;
  ClearanceFunction clearance_;
};

}  // namespace sparse_nav::core::control
