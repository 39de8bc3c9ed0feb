#pragma once
// Parameters of the sparse_nav/Simulator nodelet (config/simulator.yaml lists them all with their
// defaults). Errors are values naming the parameter.

#include <ros/node_handle.h>

#include <string>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/sim/diff_drive_base.hpp"
#include "sparse_nav/core/sim/door.hpp"
#include "sparse_nav/core/sim/laser_simulator.hpp"
#include "sparse_nav/core/sim/odometry_noise.hpp"
#include "sparse_nav/core/sim/walking_people.hpp"

namespace sparse_nav::ros_params {

struct SimulatorParams {
  std::string world_path;  ///< the map_server YAML of the world (required)
  std::string ground_truth_frame = "map";
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  std::string laser_frame = "laser";
  core::Pose2 start;        ///< the robot's start pose in the world (m, rad)
  double speedup = 10.0;    ///< sim time / wall time; 0: as fast as possible
  double step = 0.01;       ///< physics step (sim s)
  double start_time = 1.0;  ///< sim time of the first step (s; 0 means "no clock yet")
  int max_steps_per_tick = 1000;
  double cmd_timeout = 0.5;       ///< sim s after which an old cmd_vel commands a stop
  double obstacle_radius = 0.15;  ///< m, of the discs ~add_obstacle places
  double scan_rate = 10.0;        ///< Hz (sim)
  double odom_rate = 50.0;        ///< Hz (sim)
  bool unknown_is_occupied = true;
  bool fault_injection = false;  ///< the ~fault/* topics (tests only)
  /// The clock waits at each scan for the estimate stamped with it (topic `pose`), for at most
  /// lockstep_timeout wall s: benchmarks whose result must not depend on the machine's load.
  bool lockstep = false;
  double lockstep_timeout = 1.0;
  /// 0: the clock stops at each scan until it is answered; 1: it runs on and stops where the
  /// next scan is due until the last one is answered (core::sim::LockstepGate).
  int lockstep_lag = 0;
  int seed = 1;
  core::sim::DiffDriveConfig base;
  core::sim::LaserSimConfig laser;
  core::sim::OdometryNoiseConfig odom_noise;
  core::sim::WalkingPeopleConfig people;  ///< count 0: nobody walks
  std::vector<core::sim::Door> doors;     ///< on their open/closed schedules
};

/// Fills `params` from the private node handle: world, the frames, start_x/start_y/start_yaw,
/// speedup, step, start_time, max_steps_per_tick, cmd_timeout, obstacle_radius, scan_rate,
/// odom_rate, unknown_is_occupied, seed, fault_injection, lockstep, lockstep_timeout, lockstep_lag,
/// robot_radius
/// and the velocity limits (flat: max_linear_velocity, ...), laser/{beams, field_of_view,
/// range_min, range_max, noise_sigma, no_return, x, y, yaw}, odom/alpha1..4, doors, people,
/// people_seed and person/{radius, min_speed, max_speed, max_pause, personal_space, give_up_after}.
/// Then validates. Returns "" or a message starting with "parameter <name>".
std::string loadSimulatorParams(const ros::NodeHandle& pnh, SimulatorParams& params);

/// One line for the start-up log: the world (its grid size), the start, the clock, the laser, the
/// odometry and the base, with the rates as rounded to whole steps.
std::string describeSimulator(const SimulatorParams& params, int world_width, int world_height,
                              double world_resolution, double scan_hz, double odom_hz);

}  // namespace sparse_nav::ros_params
