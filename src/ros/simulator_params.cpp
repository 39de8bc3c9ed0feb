#include "sparse_nav/ros/simulator_params.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <utility>

#include "sparse_nav/ros/params.hpp"

namespace sparse_nav::ros_params {

std::string loadSimulatorParams(const ros::NodeHandle& pnh, SimulatorParams& params) {
  std::string no_return = "range_max";
  double laser_x = params.laser.mounting.x, laser_y = params.laser.mounting.y,
         laser_yaw = params.laser.mounting.yaw;
  core::control::VelocityLimits& l = params.base.limits;
  int people_seed = 1;
  std::vector<double> doors;
  core::sim::WalkingPeopleConfig& pc = params.people;
  pc.count = 0;
  for (const std::string& error : {
           get(pnh, "world", params.world_path),
           get(pnh, "ground_truth_frame", params.ground_truth_frame),
           get(pnh, "odom_frame", params.odom_frame),
           get(pnh, "base_frame", params.base_frame),
           get(pnh, "laser_frame", params.laser_frame),
           get(pnh, "start_x", params.start.x),
           get(pnh, "start_y", params.start.y),
           get(pnh, "start_yaw", params.start.yaw),
           get(pnh, "speedup", params.speedup),
           get(pnh, "step", params.step),
           get(pnh, "start_time", params.start_time),
           get(pnh, "max_steps_per_tick", params.max_steps_per_tick),
           get(pnh, "cmd_timeout", params.cmd_timeout),
           get(pnh, "obstacle_radius", params.obstacle_radius),
           get(pnh, "scan_rate", params.scan_rate),
           get(pnh, "odom_rate", params.odom_rate),
           get(pnh, "unknown_is_occupied", params.unknown_is_occupied),
           get(pnh, "seed", params.seed),
           get(pnh, "fault_injection", params.fault_injection),
           get(pnh, "lockstep", params.lockstep),
           get(pnh, "lockstep_timeout", params.lockstep_timeout),
           get(pnh, "lockstep_lag", params.lockstep_lag),
           get(pnh, "robot_radius", params.base.robot_radius),
           get(pnh, "max_linear_velocity", l.max_linear_velocity),
           get(pnh, "max_reverse_velocity", l.max_reverse_velocity),
           get(pnh, "max_angular_velocity", l.max_angular_velocity),
           get(pnh, "max_linear_acceleration", l.max_linear_acceleration),
           get(pnh, "max_angular_acceleration", l.max_angular_acceleration),
           get(pnh, "laser/beams", params.laser.beams),
           get(pnh, "laser/field_of_view", params.laser.field_of_view),
           get(pnh, "laser/range_min", params.laser.range_min),
           get(pnh, "laser/range_max", params.laser.range_max),
           get(pnh, "laser/noise_sigma", params.laser.noise_sigma),
           get(pnh, "laser/no_return", no_return),
           get(pnh, "laser/x", laser_x),
           get(pnh, "laser/y", laser_y),
           get(pnh, "laser/yaw", laser_yaw),
           get(pnh, "odom/alpha1", params.odom_noise.alpha1),
           get(pnh, "odom/alpha2", params.odom_noise.alpha2),
           get(pnh, "odom/alpha3", params.odom_noise.alpha3),
           get(pnh, "odom/alpha4", params.odom_noise.alpha4),
           get(pnh, "doors", doors),
           get(pnh, "people", pc.count),
           get(pnh, "people_seed", people_seed),
           get(pnh, "person/radius", pc.radius),
           get(pnh, "person/min_speed", pc.min_speed),
           get(pnh, "person/max_speed", pc.max_speed),
           get(pnh, "person/max_pause", pc.max_pause),
           get(pnh, "person/personal_space", pc.personal_space),
           get(pnh, "person/give_up_after", pc.give_up_after),
       }) {
    if (!error.empty()) return error;
  }
  if (params.world_path.empty()) return "parameter world must name a map_server YAML file";
  for (const auto& [name, frame] :
       {std::pair<const char*, const std::string&>{"ground_truth_frame", params.ground_truth_frame},
        {"odom_frame", params.odom_frame},
        {"base_frame", params.base_frame},
        {"laser_frame", params.laser_frame}})
    if (frame.empty()) return std::string("parameter ") + name + " must not be empty";
  if (!params.start.isFinite()) return "parameter start_x/start_y/start_yaw must be finite";
  if (!(std::isfinite(params.obstacle_radius) && params.obstacle_radius > 0.0))
    return "parameter obstacle_radius must be > 0 m";
  if (!(std::isfinite(params.speedup) && params.speedup >= 0.0 && params.speedup <= 1000.0))
    return "parameter speedup must be in [0, 1000] (0: as fast as possible)";
  if (!(std::isfinite(params.step) && params.step >= 1e-4 && params.step <= 0.1))
    return "parameter step must be in [0.0001, 0.1] s";
  if (!(std::isfinite(params.start_time) && params.start_time > 0.0))
    return "parameter start_time must be > 0";
  if (params.max_steps_per_tick < 1) return "parameter max_steps_per_tick must be >= 1";
  if (!(std::isfinite(params.cmd_timeout) && params.cmd_timeout > 0.0))
    return "parameter cmd_timeout must be > 0";
  if (!(std::isfinite(params.scan_rate) && params.scan_rate > 0.0 &&
        params.scan_rate <= 1.0 / params.step))
    return "parameter scan_rate must be in (0, 1 / step]";
  if (!(std::isfinite(params.odom_rate) && params.odom_rate > 0.0 &&
        params.odom_rate <= 1.0 / params.step))
    return "parameter odom_rate must be in (0, 1 / step]";
  if (params.seed < 0) return "parameter seed must be >= 0";
  if (!(std::isfinite(params.lockstep_timeout) && params.lockstep_timeout > 0.0))
    return "parameter lockstep_timeout must be > 0 s (wall time)";
  if (params.lockstep_lag != 0 && params.lockstep_lag != 1)
    return "parameter lockstep_lag must be 0 or 1 (scans)";
  if (no_return == "range_max") {
    params.laser.no_return = core::sim::NoReturnReport::kRangeMax;
  } else if (no_return == "inf") {
    params.laser.no_return = core::sim::NoReturnReport::kInfinity;
  } else {
    return "parameter laser/no_return must be range_max or inf";
  }
  params.laser.mounting = core::Pose2(laser_x, laser_y, laser_yaw);
  if (std::string e = params.base.validate(); !e.empty()) {
    // DiffDriveConfig names "robot_radius" or "limits.<field>"; the parameters are flat.
    if (e.rfind("limits.", 0) == 0) e = e.substr(7);
    return "parameter " + e;
  }
  if (std::string e = params.laser.validate(); !e.empty()) return "parameter laser/" + e;
  if (std::string e = params.odom_noise.validate(); !e.empty()) return "parameter odom/" + e;
  std::string door_error;
  params.doors = core::sim::doorsFromList(doors, door_error);
  if (!door_error.empty()) return "parameter doors: " + door_error;
  if (people_seed < 0) return "parameter people_seed must be >= 0";
  pc.seed = static_cast<std::uint64_t>(people_seed);
  if (std::string e = pc.validate(); !e.empty())
    return "parameter " +
           std::string(e.rfind("count", 0) == 0 ? "people" + e.substr(5) : "person/" + e);
  return "";
}

std::string describeSimulator(const SimulatorParams& p, int world_width, int world_height,
                              double world_resolution, double scan_hz, double odom_hz) {
  char line[1024];
  std::snprintf(
      line, sizeof line,
      "world %s (%d x %d cells, %.3f m), start (%.2f, %.2f, %.2f), speedup %.1f%s%s, step %.4f s, "
      "scan %.2f Hz (%d beams, fov %.3f rad, %.2f..%.2f m, sigma %.3f m, no return %s), odom "
      "%.2f Hz (alphas %g %g %g %g), robot_radius %.2f m, v %.2f/-%.2f m/s, w %.2f rad/s, a %.2f "
      "m/s^2, alpha %.2f rad/s^2, cmd_timeout %.2f s, seed %d",
      p.world_path.c_str(), world_width, world_height, world_resolution, p.start.x, p.start.y,
      p.start.yaw, p.speedup, p.speedup == 0.0 ? " (as fast as possible)" : "",
      p.lockstep ? (p.lockstep_lag == 0 ? ", lockstep with the pose topic"
                                        : ", lockstep with the pose topic (lag 1 scan)")
                 : "",
      p.step, scan_hz, p.laser.beams, p.laser.field_of_view, p.laser.range_min, p.laser.range_max,
      p.laser.noise_sigma,
      p.laser.no_return == core::sim::NoReturnReport::kRangeMax ? "range_max" : "inf", odom_hz,
      p.odom_noise.alpha1, p.odom_noise.alpha2, p.odom_noise.alpha3, p.odom_noise.alpha4,
      p.base.robot_radius, p.base.limits.max_linear_velocity, p.base.limits.max_reverse_velocity,
      p.base.limits.max_angular_velocity, p.base.limits.max_linear_acceleration,
      p.base.limits.max_angular_acceleration, p.cmd_timeout, p.seed);
  return line;
}

}  // namespace sparse_nav::ros_params
