#pragma once
// Velocity and acceleration limits for a differential-drive (unicycle) command. Every command a
// controller returns passes through limitVelocity(), so the limits hold on every cycle, also on a
// stage switch, on stop and after invalid input.

#include <string>

namespace sparse_nav::core::control {

/// A unicycle command in the base frame (REP-103): v forward (m/s), w counter-clockwise (rad/s).
struct VelocityCommand {
  double v = 0.0;
  double w = 0.0;
  bool isFinite() const;
};

struct VelocityLimits {
  double max_linear_velocity = 0.5;       ///< m/s, forward
  double max_reverse_velocity = 0.2;      ///< m/s, magnitude of the fastest backward speed
  double max_angular_velocity = 1.5;      ///< rad/s
  double max_linear_acceleration = 0.8;   ///< m/s^2, also the deceleration limit
  double max_angular_acceleration = 3.0;  ///< rad/s^2
  std::string validate() const;           ///< "" or a message naming the bad field
};

/// Scales (v, w) by one factor in [0, 1] so that the velocity bounds hold: the curvature w / v,
/// and so the geometric path both control laws plan, is kept. Only the time along it changes.
VelocityCommand scaleToVelocityLimits(const VelocityCommand& desired, const VelocityLimits& limits);

/// The command sent after `previous` (itself within the limits) over `dt` seconds: first
/// scaleToVelocityLimits(), then each component moved towards the target by at most
/// acceleration * dt. If `previous` is within the velocity bounds, so is the result, and
/// |v - previous.v| <= max_linear_acceleration * dt, |w - previous.w| <=
/// max_angular_acceleration * dt hold exactly (up to rounding). Non-finite targets count as
/// zero (a ramped stop); a non-finite or non-positive dt returns `previous` clamped to the bounds.
VelocityCommand limitVelocity(const VelocityCommand& desired, const VelocityCommand& previous,
                              double dt, const VelocityLimits& limits);

/// `c` clamped component-wise into the velocity bounds (for a measured velocity used as the
/// starting point of the ramp).
VelocityCommand clampToVelocityBounds(const VelocityCommand& c, const VelocityLimits& limits);

}  // namespace sparse_nav::core::control
