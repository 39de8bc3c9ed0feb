// Where the laser sits on the robot, estimated from a run's registrations and its odometry.
//
// A log's odometry is the motion of the robot's reference point (often the middle of the wheel
// axle); the registrations measure the motion of the laser. With the laser mounted at L on the
// base, every step satisfies  laser_step = L^-1 * odometry_step * L : while the robot turns by
// theta, a laser ahead of the reference point swings sideways by about |L| * theta. A log that
// states the wrong mounting (or none, as laserazosSM3.log) therefore gives a prior that is wrong
// sideways in every turn, and the map smears. The relation is linear in (cos phi, sin phi, Lx,
// Ly) (phi = the mounting's yaw; the 2D hand-eye problem):
//     R(phi) * t_laser - (R(theta) - I) * L = t_odometry,
// one least-squares fit over all consecutive registered pairs, then once more without the pairs
// whose residual is far above the median (a wrong registration, a wheel slip).

#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"

namespace sparse_nav::core {

struct LaserMountStep {
  Pose2 laser;     ///< the laser's motion over the step, from the registrations (laser frame)
  Pose2 odometry;  ///< the odometry's motion over the same step (odometry reference frame)
};

struct LaserMountFit {
  bool ok = false;     ///< false: too few steps, or too little turning to see the lever arm
  std::string reason;  ///< why not ok
  Pose2 mount;         ///< the laser in the base (odometry reference) frame
  std::size_t steps = 0, used = 0;  ///< steps given; steps in the final fit
  /// Sum of theta^2 over the steps used (rad^2): the fit's information on the lever arm; its
  /// standard deviation is about the registrations' noise over sqrt(turn_squared).
  double turn_squared = 0.0;
  /// Mean translation residual per step (m) with the fitted mounting, and with `assumed`.
  double residual_m = 0.0, residual_assumed_m = 0.0;
};

struct LaserMountFitConfig {
  std::size_t min_steps = 20;
  /// The lever arm shows only in turns: below this sum of theta^2 the fit is refused (rad^2).
  double min_turn_squared = 0.5;
  /// A step whose odometry moved more than this is not used (a jump, a relocalization) (m).
  double max_step_m = 1.0;
  /// Steps whose residual exceeds this multiple of the first fit's median leave the second fit.
  double outlier_factor = 3.0;
  std::string validate() const;
};

/// Fits the mounting from `steps`; `assumed` is the mounting the steps' laser motions were
/// computed with (only for residual_assumed_m).
LaserMountFit fitLaserMount(const std::vector<LaserMountStep>& steps, const Pose2& assumed,
                            const LaserMountFitConfig& config = {});

/// The steps between consecutive entries of `base_poses` that are both `registered`: the laser
/// motion is (base_i * mount)^-1 * (base_j * mount), the odometry motion odometry_i^-1 *
/// odometry_j. All three vectors have one entry per scan.
std::vector<LaserMountStep> laserMountSteps(const std::vector<Pose2>& base_poses,
                                            const std::vector<Pose2>& odometry,
                                            const std::vector<bool>& registered,
                                            const Pose2& mount);

}  // namespace sparse_nav::core
