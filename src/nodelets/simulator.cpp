// sparse_nav/Simulator: a 2D world for tests and demos, standing in for the laser driver, the
// odometry driver and the base (core::sim: OccupancyWorld, DiffDriveBase, LaserSimulator,
// OdometryNoise). It owns simulated time and drives /clock, so every node runs with
// use_sim_time.
//
//   subscribes  cmd_vel       (geometry_msgs/Twist; older than ~cmd_timeout sim-seconds: the
//                              base is commanded to stop; non-finite: ignored and counted)
//               ~add_obstacle (geometry_msgs/PointStamped in ~ground_truth_frame: a disc of
//                              ~obstacle_radius becomes part of the world, for the laser and for
//                              collisions; refused with a warning on the robot or off the world)
//               ~teleport (geometry_msgs/PoseStamped in ~ground_truth_frame: the robot is put
//                          there at once, a kidnap the odometry does not see; refused where it
//                          would overlap an obstacle)
//               ~remove_obstacle (geometry_msgs/PointStamped: the obstacle nearest to the point,
//                              within 0.5 m, leaves the world; a warning when there is none)
//   doors       ~doors (x1, y1, x2, y2, open_s, closed_s, phase_s per door): segments that open
//                              and close on a schedule; a door waits while the robot or a person
//                              stands in it
//   publishes   /clock        (rosgraph_msgs/Clock, global by ROS convention; every step)
//               ~people       (visualization_msgs/MarkerArray, with the scan): the walking
//                              people (~people > 0), as cylinders in ~ground_truth_frame
//               ~people_contacts (std_msgs/UInt32MultiArray, latched: [robot drove into a
//                              person, of which into one standing still, a person walked into the
//                              robot]; contacts with people are not in `collisions`)
//               scan          (sensor_msgs/LaserScan, frame ~laser_frame, ~scan_rate)
//               odom          (nav_msgs/Odometry ~odom_frame -> ~base_frame, drifting, ~odom_rate)
//               tf            ~odom_frame -> ~base_frame (with odom), static
//                             ~base_frame -> ~laser_frame
//               ground_truth  (nav_msgs/Odometry ~ground_truth_frame -> ~base_frame, ~odom_rate)
//               collisions    (std_msgs/UInt32, latched: contacts counted so far)
//   parameters  config/simulator.yaml documents every one (ros/simulator_params.hpp); a bad
//               value refuses to start with a message naming the parameter.
//   faults      (only with ~fault_injection true, for test/ros/fault_injection.test; issue 17)
//               ~fault/odom_gap   (std_msgs/Float64: for that many sim s, no odom and no tf
//                                  odom -> base; the odometry keeps integrating meanwhile)
//               ~fault/odom_jump  (geometry_msgs/Point: the odometry pose jumps by (x, y) in
//                                  its own frame at once, the robot does not move)
//               ~fault/scan_burst (std_msgs/Float64MultiArray [factor, seconds]: scans at
//                                  factor x scan_rate, at most one per step, for that many sim s)
//
// Time: a WallTimer ticks every ~step / ~speedup wall-seconds (at least 1 ms); each tick runs the
// steps that are due for sim time = ~speedup x wall time since start (at most ~max_steps_per_tick:
// beyond that the simulator is slower than asked; it then counts the lag and carries on from
// where it is rather than racing to catch up). ~speedup 0 runs as fast as possible (steps for
// up to 20 ms of wall time per tick, then lets the callbacks run). Sim time starts at
// ~start_time (> 0: time 0 means "no clock yet" to roscpp).
//
// Threads: the timer and cmd_vel callbacks share the nodelet's single-threaded queue, so the
// simulation state needs no mutex.

#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/UInt32.h>
#include <std_msgs/UInt32MultiArray.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>
#include <visualization_msgs/MarkerArray.h>
#include <Eigen/Core>
#include <pluginlib/class_list_macros.hpp>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/core/sim/diff_drive_base.hpp"
#include "sparse_nav/core/sim/door.hpp"
#include "sparse_nav/core/sim/laser_simulator.hpp"
#include "sparse_nav/core/sim/odometry_noise.hpp"
#include "sparse_nav/core/sim/walking_people.hpp"
#include "sparse_nav/io/sim_world.hpp"
#include "sparse_nav/ros/callback_guard.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/params.hpp"
#include "sparse_nav/ros/sim_conversions.hpp"
#include "sparse_nav/ros/simulator_params.hpp"

namespace sparse_nav {

namespace conv = ros_conversions;

class SimulatorNodelet : public nodelet::Nodelet {
 public:
  SimulatorNodelet() = default;

 private:
  void onInit() override;
  void cmdCallback(const geometry_msgs::Twist::ConstPtr& msg);
  void obstacleCallback(const geometry_msgs::PointStamped::ConstPtr& msg);
  void teleportCallback(const geometry_msgs::PoseStamped::ConstPtr& msg);
  void removeObstacleCallback(const geometry_msgs::PointStamped::ConstPtr& msg);
  /// The ~fault/* topics (test-only, ~fault_injection).
  void odomGapCallback(const std_msgs::Float64::ConstPtr& msg);
  void odomJumpCallback(const geometry_msgs::Point::ConstPtr& msg);
  void scanBurstCallback(const std_msgs::Float64MultiArray::ConstPtr& msg);
  void tick(const ros::WallTimerEvent& event);
  /// The loaded world + the placed obstacles + the closed doors; swapped in for the base and the
  /// people. False (nothing changed) when the robot would overlap it.
  bool rebuildWorld(const std::vector<Eigen::Vector2d>& obstacles,
                    const std::vector<bool>& door_closed);
  /// Opens and closes the doors on their schedules at time t.
  void updateDoors(double t);
  void stepOnce();
  /// Integrates the odometry to the current step; publishes odom and tf unless in an injected
  /// gap (ground_truth always).
  void publishOdometry(const ros::Time& stamp, bool odom_gap);
  void publishScan(const ros::Time& stamp);
  void publishCollisions();
  void publishPeople(const ros::Time& stamp);
  void publishPeopleContacts();
  ros::Time simTime() const;

  ros_params::SimulatorParams params_;

  // Simulation state (touched only from the single-threaded queue: tick and cmdCallback).
  std::unique_ptr<core::sim::DiffDriveBase> base_;
  std::unique_ptr<core::sim::LaserSimulator> laser_;
  std::unique_ptr<core::sim::OdometryNoise> odom_noise_;
  std::unique_ptr<core::sim::WalkingPeople> people_;
  std::unique_ptr<core::sim::PeopleContacts> people_contacts_;
  core::sim::PeopleContactCounts last_published_contacts_;
  std::uint64_t step_index_ = 0;
  int scan_every_ = 10, odom_every_ = 2;  ///< in steps
  core::Pose2 odom_pose_;                 ///< base in the odom frame (starts at identity)
  core::Pose2 true_at_last_odom_;         ///< ground truth at the last odometry update
  core::control::VelocityCommand command_;
  double last_command_time_ = -1e9;  ///< sim seconds
  bool stale_ = true;
  std::uint64_t last_published_collisions_ = 0;
  std::chrono::steady_clock::time_point wall_start_;
  std::uint64_t wall_start_step_ = 0;
  std::size_t nan_commands_ = 0, stale_events_ = 0, lag_events_ = 0;
  // Injected faults (~fault/*), in sim seconds.
  double odom_gap_until_ = -1.0, burst_until_ = -1.0;
  int burst_every_ = 1;  ///< steps between scans during a burst
  /// Every callback runs through it (declared before the ROS handles, which it outlives).
  ros_guard::CallbackGuard guard_{"Simulator"};

  // ROS handles last: destroyed first, so no callback sees a half-destroyed nodelet.
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_broadcaster_;
  std::unique_ptr<tf2_ros::StaticTransformBroadcaster> static_broadcaster_;
  ros::Publisher clock_pub_, scan_pub_, odom_pub_, ground_truth_pub_, collisions_pub_;
  ros::Publisher people_pub_, people_contacts_pub_;
  ros::Subscriber cmd_sub_, obstacle_sub_, remove_obstacle_sub_, teleport_sub_;
  ros::Subscriber odom_gap_sub_, odom_jump_sub_, scan_burst_sub_;
  /// The world as loaded (without obstacles) and the obstacles placed since, so one can leave.
  std::shared_ptr<const core::sim::OccupancyWorld> static_world_;
  std::vector<Eigen::Vector2d> obstacles_;
  std::vector<bool> door_closed_;
  std::size_t door_waits_ = 0;  ///< steps a door stayed open because someone stood in it
  ros::WallTimer timer_;
};

void SimulatorNodelet::onInit() {
  ros::NodeHandle& nh = getNodeHandle();
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  if (const std::string error = ros_params::loadSimulatorParams(pnh, params_); !error.empty()) {
    NODELET_ERROR("Simulator not started: %s", error.c_str());
    return;
  }
  std::shared_ptr<core::sim::OccupancyWorld> world;
  try {
    world = std::make_shared<core::sim::OccupancyWorld>(
        io::toSimWorld(io::readMapServerMap(params_.world_path), params_.unknown_is_occupied));
  } catch (const core::InputError& e) {
    NODELET_ERROR("Simulator not started: parameter world: %s", e.what());
    return;
  }
  try {
    static_world_ = world;
    base_ = std::make_unique<core::sim::DiffDriveBase>(params_.base, world, params_.start);
    laser_ = std::make_unique<core::sim::LaserSimulator>(params_.laser,
                                                         static_cast<std::uint64_t>(params_.seed));
    odom_noise_ = std::make_unique<core::sim::OdometryNoise>(
        params_.odom_noise, static_cast<std::uint64_t>(params_.seed) + 1000003u);
  } catch (const std::invalid_argument& e) {
    NODELET_ERROR("Simulator not started: parameter start_x/start_y/robot_radius: %s", e.what());
    return;
  }
  if (params_.people.count > 0) {
    try {
      people_ = std::make_unique<core::sim::WalkingPeople>(
          params_.people, world, params_.start.translation(), params_.base.robot_radius);
      people_contacts_ = std::make_unique<core::sim::PeopleContacts>(params_.base.robot_radius);
    } catch (const std::exception& e) {
      NODELET_ERROR("Simulator not started: parameter people: %s", e.what());
      return;
    }
    NODELET_INFO("Simulator: %d people walking at %.1f..%.1f m/s (radius %.2f m, seed %llu)",
                 params_.people.count, params_.people.min_speed, params_.people.max_speed,
                 params_.people.radius, static_cast<unsigned long long>(params_.people.seed));
  }
  door_closed_.assign(params_.doors.size(), false);
  if (!params_.doors.empty())
    NODELET_INFO("Simulator: %zu doors on their schedules", params_.doors.size());
  scan_every_ =
      std::max(1, static_cast<int>(std::lround(1.0 / (params_.scan_rate * params_.step))));
  odom_every_ =
      std::max(1, static_cast<int>(std::lround(1.0 / (params_.odom_rate * params_.step))));
  true_at_last_odom_ = params_.start;
  NODELET_INFO(
      "Simulator: world %s (%d x %d cells, %.3f m), start (%.2f, %.2f, %.2f), speedup %.1f%s, "
      "step %.4f s, scan %.2f Hz (%d beams, fov %.3f rad, %.2f..%.2f m, sigma %.3f m, no return "
      "%s), odom %.2f Hz (alphas %g %g %g %g), robot_radius %.2f m, v %.2f/-%.2f m/s, w %.2f "
      "rad/s, a %.2f m/s^2, alpha %.2f rad/s^2, cmd_timeout %.2f s, seed %d",
      params_.world_path.c_str(), world->width, world->height, world->resolution, params_.start.x,
      params_.start.y, params_.start.yaw, params_.speedup,
      params_.speedup == 0.0 ? " (as fast as possible)" : "", params_.step,
      1.0 / (scan_every_ * params_.step), params_.laser.beams, params_.laser.field_of_view,
      params_.laser.range_min, params_.laser.range_max, params_.laser.noise_sigma,
      params_.laser.no_return == core::sim::NoReturnReport::kRangeMax ? "range_max" : "inf",
      1.0 / (odom_every_ * params_.step), params_.odom_noise.alpha1, params_.odom_noise.alpha2,
      params_.odom_noise.alpha3, params_.odom_noise.alpha4, params_.base.robot_radius,
      params_.base.limits.max_linear_velocity, params_.base.limits.max_reverse_velocity,
      params_.base.limits.max_angular_velocity, params_.base.limits.max_linear_acceleration,
      params_.base.limits.max_angular_acceleration, params_.cmd_timeout, params_.seed);

  tf_broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  static_broadcaster_ = std::make_unique<tf2_ros::StaticTransformBroadcaster>();
  clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  scan_pub_ = nh.advertise<sensor_msgs::LaserScan>("scan", 10);
  odom_pub_ = nh.advertise<nav_msgs::Odometry>("odom", 10);
  ground_truth_pub_ = nh.advertise<nav_msgs::Odometry>("ground_truth", 10);
  collisions_pub_ = nh.advertise<std_msgs::UInt32>("collisions", 1, /*latch=*/true);
  publishCollisions();
  if (people_) {
    people_pub_ = pnh.advertise<visualization_msgs::MarkerArray>("people", 1);
    people_contacts_pub_ =
        pnh.advertise<std_msgs::UInt32MultiArray>("people_contacts", 1, /*latch=*/true);
    publishPeopleContacts();
  }

  geometry_msgs::TransformStamped laser;
  laser.header.stamp = simTime();
  laser.header.frame_id = params_.base_frame;
  laser.child_frame_id = params_.laser_frame;
  laser.transform = conv::toTransformMsg(params_.laser.mounting);
  static_broadcaster_->sendTransform(laser);

  guard_.advertise(pnh);
  cmd_sub_ =
      nh.subscribe("cmd_vel", 10, guard_.message("cmd_vel", &SimulatorNodelet::cmdCallback, this));
  obstacle_sub_ =
      pnh.subscribe("add_obstacle", 10,
                    guard_.message("~add_obstacle", &SimulatorNodelet::obstacleCallback, this));
  teleport_sub_ = pnh.subscribe(
      "teleport", 2, guard_.message("~teleport", &SimulatorNodelet::teleportCallback, this));
  remove_obstacle_sub_ = pnh.subscribe(
      "remove_obstacle", 10,
      guard_.message("~remove_obstacle", &SimulatorNodelet::removeObstacleCallback, this));
  if (params_.fault_injection) {
    odom_gap_sub_ =
        pnh.subscribe("fault/odom_gap", 1,
                      guard_.message("~fault/odom_gap", &SimulatorNodelet::odomGapCallback, this));
    odom_jump_sub_ = pnh.subscribe(
        "fault/odom_jump", 1,
        guard_.message("~fault/odom_jump", &SimulatorNodelet::odomJumpCallback, this));
    scan_burst_sub_ = pnh.subscribe(
        "fault/scan_burst", 1,
        guard_.message("~fault/scan_burst", &SimulatorNodelet::scanBurstCallback, this));
    NODELET_WARN("Simulator: fault injection on (~fault/odom_gap, odom_jump, scan_burst)");
  }
  wall_start_ = std::chrono::steady_clock::now();
  const double period =
      params_.speedup > 0.0 ? std::clamp(params_.step / params_.speedup, 0.001, 0.02) : 0.001;
  timer_ = nh.createWallTimer(ros::WallDuration(period),
                              guard_.timer("step timer", &SimulatorNodelet::tick, this));
}

ros::Time SimulatorNodelet::simTime() const {
  return conv::toRosTime(params_.start_time + static_cast<double>(step_index_) * params_.step);
}

void SimulatorNodelet::cmdCallback(const geometry_msgs::Twist::ConstPtr& msg) {
  if (!std::isfinite(msg->linear.x) || !std::isfinite(msg->angular.z)) {
    ++nan_commands_;
    NODELET_WARN_THROTTLE(5.0, "Simulator: ignoring a non-finite cmd_vel (%zu so far)",
                          nan_commands_);
    return;
  }
  command_ = {msg->linear.x, msg->angular.z};
  last_command_time_ = params_.start_time + static_cast<double>(step_index_) * params_.step;
  stale_ = false;
}

void SimulatorNodelet::obstacleCallback(const geometry_msgs::PointStamped::ConstPtr& msg) {
  const double x = msg->point.x, y = msg->point.y;
  if (!msg->header.frame_id.empty() && msg->header.frame_id != params_.ground_truth_frame) {
    NODELET_WARN("Simulator: obstacle refused: frame '%s', expected '%s'",
                 msg->header.frame_id.c_str(), params_.ground_truth_frame.c_str());
    return;
  }
  const core::sim::OccupancyWorld& now = base_->world();
  if (!std::isfinite(x) || !std::isfinite(y) || now.occupiedAt(x, y)) {
    NODELET_WARN("Simulator: obstacle at (%.2f, %.2f) refused: not in the world's free space", x,
                 y);
    return;
  }
  std::vector<Eigen::Vector2d> obstacles = obstacles_;
  obstacles.emplace_back(x, y);
  if (!rebuildWorld(obstacles, door_closed_)) {
    NODELET_WARN("Simulator: obstacle at (%.2f, %.2f) refused: it would overlap the robot", x, y);
    return;
  }
  obstacles_ = std::move(obstacles);
  NODELET_INFO("Simulator: obstacle of radius %.2f m placed at (%.2f, %.2f)",
               params_.obstacle_radius, x, y);
}

void SimulatorNodelet::teleportCallback(const geometry_msgs::PoseStamped::ConstPtr& msg) {
  if (!msg->header.frame_id.empty() && msg->header.frame_id != params_.ground_truth_frame) {
    NODELET_WARN("Simulator: ~teleport refused: frame '%s', expected '%s'",
                 msg->header.frame_id.c_str(), params_.ground_truth_frame.c_str());
    return;
  }
  const core::Pose2 to = conv::fromPoseMsg(msg->pose);
  const core::Pose2 from = base_->pose();
  if (!base_->teleport(to)) {
    NODELET_WARN(
        "Simulator: ~teleport to (%.2f, %.2f, %.2f) refused: not finite, or the robot "
        "would overlap an obstacle",
        to.x, to.y, to.yaw);
    return;
  }
  // The odometry does not see the carry: it goes on from here as if nothing had happened.
  true_at_last_odom_ = to;
  NODELET_INFO("Simulator: robot teleported from (%.2f, %.2f, %.2f) to (%.2f, %.2f, %.2f)", from.x,
               from.y, from.yaw, to.x, to.y, to.yaw);
}

void SimulatorNodelet::removeObstacleCallback(const geometry_msgs::PointStamped::ConstPtr& msg) {
  const Eigen::Vector2d at(msg->point.x, msg->point.y);
  if (!msg->header.frame_id.empty() && msg->header.frame_id != params_.ground_truth_frame) {
    NODELET_WARN("Simulator: ~remove_obstacle ignored: frame '%s', expected '%s'",
                 msg->header.frame_id.c_str(), params_.ground_truth_frame.c_str());
    return;
  }
  auto nearest = obstacles_.end();
  double best = 0.5;  // m
  for (auto it = obstacles_.begin(); it != obstacles_.end(); ++it)
    if (const double d = (*it - at).norm(); d <= best) {
      best = d;
      nearest = it;
    }
  if (nearest == obstacles_.end()) {
    NODELET_WARN("Simulator: ~remove_obstacle: no obstacle within 0.5 m of (%.2f, %.2f)", at.x(),
                 at.y());
    return;
  }
  const Eigen::Vector2d removed = *nearest;
  std::vector<Eigen::Vector2d> obstacles = obstacles_;
  obstacles.erase(obstacles.begin() + (nearest - obstacles_.begin()));
  // The world again from the loaded one (the discs are rasterised, so one cannot be taken out
  // of the grid by itself where two overlap).
  if (!rebuildWorld(obstacles, door_closed_)) {  // the robot stands in another obstacle
    NODELET_WARN("Simulator: ~remove_obstacle: the robot overlaps another obstacle; not removed");
    return;
  }
  obstacles_ = std::move(obstacles);
  NODELET_INFO("Simulator: obstacle at (%.2f, %.2f) removed", removed.x(), removed.y());
}

void SimulatorNodelet::odomGapCallback(const std_msgs::Float64::ConstPtr& msg) {
  const double t = params_.start_time + static_cast<double>(step_index_) * params_.step;
  if (!(std::isfinite(msg->data) && msg->data >= 0.0)) return;
  odom_gap_until_ = t + msg->data;
  NODELET_WARN("Simulator: fault: no odometry (odom, tf %s -> %s) for %.2f s",
               params_.odom_frame.c_str(), params_.base_frame.c_str(), msg->data);
}

void SimulatorNodelet::odomJumpCallback(const geometry_msgs::Point::ConstPtr& msg) {
  if (!std::isfinite(msg->x) || !std::isfinite(msg->y)) return;
  odom_pose_ = core::Pose2(odom_pose_.x + msg->x, odom_pose_.y + msg->y, odom_pose_.yaw);
  NODELET_WARN("Simulator: fault: odometry jumped by (%.2f, %.2f) m", msg->x, msg->y);
}

void SimulatorNodelet::scanBurstCallback(const std_msgs::Float64MultiArray::ConstPtr& msg) {
  if (msg->data.size() != 2 || !(msg->data[0] >= 1.0) || !(msg->data[1] >= 0.0) ||
      !std::isfinite(msg->data[0]) || !std::isfinite(msg->data[1]))
    return;
  const double t = params_.start_time + static_cast<double>(step_index_) * params_.step;
  burst_every_ = std::max(1, static_cast<int>(std::lround(scan_every_ / msg->data[0])));
  burst_until_ = t + msg->data[1];
  NODELET_WARN("Simulator: fault: scans every %d steps (%.1f Hz) for %.2f s", burst_every_,
               1.0 / (burst_every_ * params_.step), msg->data[1]);
}

bool SimulatorNodelet::rebuildWorld(const std::vector<Eigen::Vector2d>& obstacles,
                                    const std::vector<bool>& door_closed) {
  auto rebuilt = std::make_shared<core::sim::OccupancyWorld>(*static_world_);
  for (const auto& o : obstacles) rebuilt->addDisc(o.x(), o.y(), params_.obstacle_radius);
  for (std::size_t i = 0; i < params_.doors.size(); ++i)
    if (door_closed[i])
      rebuilt->addSegment(params_.doors[i].a.x(), params_.doors[i].a.y(), params_.doors[i].b.x(),
                          params_.doors[i].b.y());
  if (!base_->replaceWorld(rebuilt)) return false;
  if (people_) people_->setWorld(rebuilt);
  return true;
}

void SimulatorNodelet::updateDoors(double t) {
  std::vector<bool> wanted(params_.doors.size());
  bool change = false;
  for (std::size_t i = 0; i < params_.doors.size(); ++i) {
    wanted[i] = !params_.doors[i].openAt(t);
    if (wanted[i] && !door_closed_[i] && people_) {
      // A door does not close on a person standing in it (they would be inside the wall).
      const core::sim::Door& d = params_.doors[i];
      for (const core::sim::Person& p : people_->people()) {
        const Eigen::Vector2d ab = d.b - d.a;
        const double u = std::clamp((p.position - d.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        if ((d.a + u * ab - p.position).norm() < params_.people.radius + 0.05) wanted[i] = false;
      }
    }
    change = change || wanted[i] != door_closed_[i];
  }
  if (!change) return;
  if (!rebuildWorld(obstacles_, wanted)) {
    ++door_waits_;  // the robot stands in a doorway: the door waits
    NODELET_INFO_THROTTLE(10.0, "Simulator: a door waits: the robot is in it (%zu steps)",
                          door_waits_);
    return;
  }
  for (std::size_t i = 0; i < params_.doors.size(); ++i)
    if (wanted[i] != door_closed_[i])
      NODELET_INFO("Simulator: door %zu (%.2f, %.2f)-(%.2f, %.2f) %s at t = %.1f s", i + 1,
                   params_.doors[i].a.x(), params_.doors[i].a.y(), params_.doors[i].b.x(),
                   params_.doors[i].b.y(), wanted[i] ? "closed" : "opened", t);
  door_closed_ = std::move(wanted);
}

void SimulatorNodelet::tick(const ros::WallTimerEvent&) {
  const auto now = std::chrono::steady_clock::now();
  if (params_.speedup == 0.0) {
    const auto until = now + std::chrono::milliseconds(20);
    do {
      stepOnce();
    } while (std::chrono::steady_clock::now() < until);
    return;
  }
  const double wall = std::chrono::duration<double>(now - wall_start_).count();
  const auto due =
      wall_start_step_ + static_cast<std::uint64_t>(wall * params_.speedup / params_.step);
  if (due <= step_index_) return;
  std::uint64_t steps = due - step_index_;
  if (steps > static_cast<std::uint64_t>(params_.max_steps_per_tick)) {
    ++lag_events_;
    NODELET_WARN_THROTTLE(10.0,
                          "Simulator: slower than speedup %.1f (%zu ticks lagged); carrying on "
                          "from the current sim time",
                          params_.speedup, lag_events_);
    steps = static_cast<std::uint64_t>(params_.max_steps_per_tick);
  }
  for (std::uint64_t i = 0; i < steps; ++i) stepOnce();
  if (due > step_index_) {  // lagged: re-anchor so the backlog is dropped, not raced
    wall_start_ = now;
    wall_start_step_ = step_index_;
  }
}

void SimulatorNodelet::stepOnce() {
  const double t = params_.start_time + static_cast<double>(step_index_) * params_.step;
  if (!stale_ && t - last_command_time_ > params_.cmd_timeout) {
    stale_ = true;
    ++stale_events_;
    NODELET_DEBUG("Simulator: cmd_vel older than %.2f s, stopping (%zu times)", params_.cmd_timeout,
                  stale_events_);
  }
  if (!params_.doors.empty()) updateDoors(t);
  base_->step(stale_ ? core::control::VelocityCommand{} : command_, params_.step);
  if (people_) {
    people_->step(t, params_.step, base_->pose().translation());
    people_contacts_->update(base_->pose(), base_->velocity().v, people_->people(),
                             params_.people.radius);
    if (people_contacts_->counts().total() != last_published_contacts_.total())
      publishPeopleContacts();
  }
  ++step_index_;
  const ros::Time stamp = simTime();
  rosgraph_msgs::Clock::Ptr clock(new rosgraph_msgs::Clock);
  clock->clock = stamp;
  clock_pub_.publish(clock);
  if (step_index_ % static_cast<std::uint64_t>(odom_every_) == 0)
    publishOdometry(stamp, t < odom_gap_until_);
  const int scan_every = t < burst_until_ ? burst_every_ : scan_every_;
  if (step_index_ % static_cast<std::uint64_t>(scan_every) == 0) {
    publishScan(stamp);
    if (people_) publishPeople(stamp);
  }
  if (base_->collisions() != last_published_collisions_) publishCollisions();
}

void SimulatorNodelet::publishOdometry(const ros::Time& stamp, bool odom_gap) {
  const core::Pose2& truth = base_->pose();
  odom_pose_ = odom_noise_->apply(odom_pose_, core::Pose2::between(true_at_last_odom_, truth));
  true_at_last_odom_ = truth;
  const core::control::VelocityCommand& v = base_->velocity();

  nav_msgs::Odometry::Ptr odom(new nav_msgs::Odometry);
  odom->header.stamp = stamp;
  odom->header.frame_id = params_.odom_frame;
  odom->child_frame_id = params_.base_frame;
  odom->pose.pose = conv::toPoseMsg(odom_pose_);
  odom->twist.twist.linear.x = v.v;
  odom->twist.twist.angular.z = v.w;
  geometry_msgs::TransformStamped tf;
  tf.header = odom->header;
  tf.child_frame_id = params_.base_frame;
  tf.transform = conv::toTransformMsg(odom_pose_);
  if (!odom_gap) {
    tf_broadcaster_->sendTransform(tf);
    odom_pub_.publish(odom);
  }

  nav_msgs::Odometry::Ptr gt(new nav_msgs::Odometry);
  gt->header.stamp = stamp;
  gt->header.frame_id = params_.ground_truth_frame;
  gt->child_frame_id = params_.base_frame;
  gt->pose.pose = conv::toPoseMsg(truth);
  gt->twist.twist.linear.x = v.v;
  gt->twist.twist.angular.z = v.w;
  ground_truth_pub_.publish(gt);
}

void SimulatorNodelet::publishScan(const ros::Time& stamp) {
  const core::LaserScan s =
      laser_->scan(base_->world(), base_->pose(), params_.start_time + step_index_ * params_.step,
                   people_ ? people_->discs() : std::vector<core::sim::Disc>{});
  sensor_msgs::LaserScan::Ptr msg(new sensor_msgs::LaserScan);
  msg->header.stamp = stamp;
  msg->header.frame_id = params_.laser_frame;
  msg->angle_min = static_cast<float>(s.angle_min);
  msg->angle_increment = static_cast<float>(s.angle_increment);
  msg->angle_max = static_cast<float>(s.angle_min + (static_cast<double>(s.ranges.size()) - 1) *
                                                        s.angle_increment);
  msg->time_increment = 0.0f;  // the whole scan is taken at once
  msg->scan_time = static_cast<float>(scan_every_ * params_.step);
  msg->range_min = static_cast<float>(s.range_min);
  msg->range_max = static_cast<float>(s.range_max);
  msg->ranges = s.ranges;
  scan_pub_.publish(msg);
}

void SimulatorNodelet::publishCollisions() {
  last_published_collisions_ = base_ ? base_->collisions() : 0;
  std_msgs::UInt32::Ptr msg(new std_msgs::UInt32);
  msg->data = static_cast<std::uint32_t>(last_published_collisions_);
  collisions_pub_.publish(msg);
  if (last_published_collisions_ > 0)
    NODELET_WARN_THROTTLE(2.0, "Simulator: collision (%llu so far)",
                          static_cast<unsigned long long>(last_published_collisions_));
}

void SimulatorNodelet::publishPeople(const ros::Time& stamp) {
  people_pub_.publish(conv::peopleMarkers(people_->people(), params_.people.radius,
                                          params_.ground_truth_frame, stamp));
}

void SimulatorNodelet::publishPeopleContacts() {
  const core::sim::PeopleContactCounts& c = people_contacts_->counts();
  if (c.total() != last_published_contacts_.total())
    NODELET_WARN(
        "Simulator: contact with a person (robot drove into one: %llu, of them standing: "
        "%llu; a person walked into the robot: %llu)",
        static_cast<unsigned long long>(c.robot_fault),
        static_cast<unsigned long long>(c.robot_fault_standing),
        static_cast<unsigned long long>(c.person_fault));
  last_published_contacts_ = c;
  std_msgs::UInt32MultiArray::Ptr msg(new std_msgs::UInt32MultiArray);
  msg->data = {static_cast<std::uint32_t>(c.robot_fault),
               static_cast<std::uint32_t>(c.robot_fault_standing),
               static_cast<std::uint32_t>(c.person_fault)};
  people_contacts_pub_.publish(msg);
}

}  // namespace sparse_nav

PLUGINLIB_EXPORT_CLASS(sparse_nav::SimulatorNodelet, nodelet::Nodelet)
