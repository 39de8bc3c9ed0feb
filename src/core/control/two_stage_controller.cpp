#include "sparse_nav/core/control/two_stage_controller.hpp"

#include <cmath>
#include <stdexcept>

namespace sparse_nav::core::control {

const char* toString(ControllerPhase phase) {
  switch (phase) {
    case ControllerPhase::kIdle:
      return "idle";
    case ControllerPhase::kFollowPath:
      return "follow_path";
    case ControllerPhase::kRegulatePose:
      return "regulate_pose";
    case ControllerPhase::kRotateToGoal:
      return "rotate_to_goal";
    case ControllerPhase::kStopping:
      return "stopping";
    case ControllerPhase::kSucceeded:
      return "succeeded";
  }
  return "?";
}

const char* toString(ControllerStatus status) {
  switch (status) {
    case ControllerStatus::kIdle:
      return "idle";
    case ControllerStatus::kActive:
      return "active";
    case ControllerStatus::kSucceeded:
      return "succeeded";
    case ControllerStatus::kInvalidInput:
      return "invalid_input";
  }
  return "?";
}

std::string TwoStageControllerConfig::validate() const {
  if (std::string e = follower.validate(); !e.empty()) return "follower." + e;
  if (std::string e = regulator.validate(); !e.empty()) return "regulator." + e;
  if (std::string e = limits.validate(); !e.empty()) return "limits." + e;
  auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (!positive(switch_in_distance)) return "switch_in_distance must be > 0";
  if (!(std::isfinite(switch_out_distance) && switch_out_distance > switch_in_distance))
    return "switch_out_distance must be > switch_in_distance (hysteresis)";
  if (!positive(xy_tolerance)) return "xy_tolerance must be > 0";
  if (!(switch_in_distance > xy_tolerance)) return "switch_in_distance must be > xy_tolerance";
  if (!(positive(yaw_tolerance) && yaw_tolerance < M_PI)) return "yaw_tolerance must be in (0, pi)";
  if (!(positive(position_reached_fraction) && position_reached_fraction <= 1.0))
    return "position_reached_fraction must be in (0, 1]";
  if (!(positive(yaw_reached_fraction) && yaw_reached_fraction <= 1.0))
    return "yaw_reached_fraction must be in (0, 1]";
  if (!positive(rotate_gain)) return "rotate_gain must be > 0";
  if (!positive(nominal_period)) return "nominal_period must be > 0";
  return "";
}

TwoStageController::TwoStageController(const TwoStageControllerConfig& config) : config_(config) {
  if (const std::string e = config_.validate(); !e.empty()) throw std::invalid_argument(e);
}

std::string TwoStageController::reset(const std::vector<PathPoint>& path, const Pose2& goal) {
  if (!goal.isFinite()) {
    cancel();
    return "goal is not finite";
  }
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (!std::isfinite(path[i].x) || !std::isfinite(path[i].y)) {
      cancel();
      return "path point " + std::to_string(i) + " is not finite";
    }
    if (std::isnan(path[i].clearance) || path[i].clearance < 0.0) {
      cancel();
      return "path point " + std::to_string(i) + " has a negative or NaN clearance";
    }
  }
  path_ = path;
  goal_ = goal;
  progress_ = PathProgress{};
  phase_ = ControllerPhase::kFollowPath;
  reverse_ = false;
  have_previous_ = false;  // ramp from the measured velocity
  return "";
}

void TwoStageController::cancel() {
  path_.clear();
  phase_ = ControllerPhase::kIdle;
}

VelocityCommand TwoStageController::stage2Command(const Pose2& pose, ControllerOutput& out) {
  const PolarCoordinates p = polarCoordinates(pose, goal_);
  out.polar = p;
  const double yaw_error = out.yaw_error;
  auto enterRegulation = [&] {
    phase_ = ControllerPhase::kRegulatePose;
    reverse_ = config_.regulator.allow_reverse && goalIsBehind(p);
  };
  if (phase_ == ControllerPhase::kRotateToGoal || phase_ == ControllerPhase::kStopping) {
    if (p.rho > config_.xy_tolerance ||
        (phase_ == ControllerPhase::kStopping && std::abs(yaw_error) > config_.yaw_tolerance))
      enterRegulation();
  }
  if (phase_ == ControllerPhase::kRegulatePose &&
      p.rho < config_.position_reached_fraction * config_.xy_tolerance)
    phase_ = ControllerPhase::kRotateToGoal;
  // Stop only when the yaw is close AND braking from the current turn rate (at the angular
  // deceleration limit) would still end close: the polar law may hand over while turning fast.
  const double w = last_command_.w;
  const double braking = w * std::abs(w) / (2.0 * config_.limits.max_angular_acceleration);
  const double yaw_target = config_.yaw_reached_fraction * config_.yaw_tolerance;
  if (phase_ == ControllerPhase::kRotateToGoal && std::abs(yaw_error) < yaw_target &&
      std::abs(yaw_error - braking) < yaw_target)
    phase_ = ControllerPhase::kStopping;

  out.reverse = reverse_;
  switch (phase_) {
    case ControllerPhase::kRegulatePose:
      return regulatePose(p, reverse_, config_.regulator);
    case ControllerPhase::kRotateToGoal:
      return {0.0, config_.rotate_gain * yaw_error};
    default:
      return {0.0, 0.0};
  }
}

ControllerOutput TwoStageController::compute(const Pose2& pose, const VelocityCommand& velocity,
                                             double dt) {
  ControllerOutput out;
  const double period = std::isfinite(dt) && dt > 0.0 ? dt : config_.nominal_period;
  if (!have_previous_) {
    last_command_ = clampToVelocityBounds(velocity, config_.limits);  // zero if not finite
    have_previous_ = true;
  }
  auto finish = [&](const VelocityCommand& target) {
    out.command = limitVelocity(target, last_command_, period, config_.limits);
    last_command_ = out.command;
    out.phase = phase_;
    return out;
  };

  if (!pose.isFinite() || !velocity.isFinite()) {
    out.status = ControllerStatus::kInvalidInput;
    out.reason = !pose.isFinite() ? "pose is not finite" : "measured velocity is not finite";
    return finish({0.0, 0.0});
  }
  if (phase_ == ControllerPhase::kIdle) {
    out.status = ControllerStatus::kIdle;
    return finish({0.0, 0.0});
  }
  out.distance_to_goal = std::hypot(goal_.x - pose.x, goal_.y - pose.y);
  out.yaw_error = normalizeAngle(goal_.yaw - pose.yaw);
  if (phase_ == ControllerPhase::kSucceeded) {
    out.status = ControllerStatus::kSucceeded;
    return finish({0.0, 0.0});
  }
  out.status = ControllerStatus::kActive;
  // A path of fewer than two points: the straight segment from where the robot is now.
  if (path_.size() < 2) path_ = {PathPoint{pose.x, pose.y}, PathPoint{goal_.x, goal_.y}};

  VelocityCommand target;
  const bool in_stage2 = phase_ != ControllerPhase::kFollowPath;
  if (in_stage2 && out.distance_to_goal > config_.switch_out_distance) {
    phase_ = ControllerPhase::kFollowPath;
  }
  if (phase_ == ControllerPhase::kFollowPath) {
    const PurePursuitResult r =
        followPath(pose, std::abs(last_command_.v), path_, progress_, config_.follower, clearance_);
    if (out.distance_to_goal < config_.switch_in_distance &&
        r.remaining_length < config_.switch_in_distance) {
      const PolarCoordinates p = polarCoordinates(pose, goal_);
      phase_ = ControllerPhase::kRegulatePose;
      reverse_ = config_.regulator.allow_reverse && goalIsBehind(p);
      target = stage2Command(pose, out);
    } else {
      target = r.command;
    }
  } else {
    target = stage2Command(pose, out);
  }

  finish(target);
  if (phase_ == ControllerPhase::kStopping && out.command.v == 0.0 && out.command.w == 0.0) {
    phase_ = ControllerPhase::kSucceeded;
    out.phase = phase_;
    out.status = ControllerStatus::kSucceeded;
  }
  return out;
}

}  // namespace sparse_nav::core::control
