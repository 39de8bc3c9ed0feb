// sparse_nav/Simulator: a 2D world for tests and demos, standing in for the laser driver, the
// odometry driver and the base (core::sim: OccupancyWorld, DiffDriveBase, LaserSimulator,
// OdometryNoise). It owns simulated time and drives /clock, so every node runs with
// use_sim_time.
//
//   subscribes  cmd_vel       (geometry_msgs/Twist; older than ~cmd_timeout sim-seconds: the
//                              base is commanded to stop; non-finite: ignored and counted)
//               pose          (geometry_msgs/PoseWithCovarianceStamped, only with ~lockstep:
//                              the estimate whose stamp releases the clock stopped at a scan)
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
//   publishes   /clock        (rosgraph_msgs/Clock, global by ROS convention; once per timer
//                              tick, at its last step, and at each scan's step)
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
// ~start_time (> 0: time 0 means "no clock yet" to roscpp). With ~lockstep the clock also stops
// at each scan (~lockstep_lag 0; with 1: where the next scan is due) until the estimate stamped
// with it arrives on `pose` (core::sim::LockstepGate): benchmarks then measure the stack, not the
// machine's load. The clock goes out once per tick, not at every step: a tick's steps happen at
// the same wall instant, and each /clock message wakes every node of the graph (at 20x, 2,000
// messages a second to each node before).
//
// Threads: the timer and cmd_vel callbacks share the nodelet's single-threaded queue, so the
// simulation state needs no mutex.

#include <pluginlib/class_list_macros.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>

#include "simulator_nodelet.hpp"

namespace sparse_nav {

namespace conv = ros_conversions;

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
  NODELET_INFO("Simulator: %s",
               ros_params::describeSimulator(params_, world->width, world->height,
                                             world->resolution, 1.0 / (scan_every_ * params_.step),
                                             1.0 / (odom_every_ * params_.step))
                   .c_str());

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
  if (params_.lockstep) {
    lockstep_ =
        std::make_unique<core::sim::LockstepGate>(params_.lockstep_timeout, params_.lockstep_lag);
    pose_sub_ =
        nh.subscribe("pose", 10, guard_.message("pose", &SimulatorNodelet::poseCallback, this));
  }
  wall_start_ = wall_epoch_ = std::chrono::steady_clock::now();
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

double SimulatorNodelet::wallSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_epoch_).count();
}

void SimulatorNodelet::poseCallback(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
  lockstep_->answered(msg->header.stamp.toSec(), wallSeconds());
}

void SimulatorNodelet::tick(const ros::WallTimerEvent&) {
  const auto now = std::chrono::steady_clock::now();
  if (lockstep_ && !lockstep_->mayStep(wallSeconds())) {
    // Stopped at a scan: the schedule restarts from here once it is answered (not a lag).
    wall_start_ = now;
    wall_start_step_ = step_index_;
    return;
  }
  if (lockstep_ && lockstep_->runningFree())
    NODELET_WARN_THROTTLE(10.0,
                          "Simulator: lockstep: no estimate on pose within %.2f s (wall) of a "
                          "scan; the clock runs free until one comes (%zu times so far)",
                          params_.lockstep_timeout, lockstep_->timeouts());
  if (lockstep_)
    NODELET_INFO_THROTTLE(60.0,
                          "Simulator: lockstep: sim %.1f s; the clock waited %.1f wall s on %zu "
                          "scans for their estimate (%zu timeouts)",
                          simTime().toSec(), lockstep_->waitedSeconds(), lockstep_->waits(),
                          lockstep_->timeouts());
  if (params_.speedup == 0.0) {
    const auto until = now + std::chrono::milliseconds(20);
    while (mayStepOnce()) {
      stepOnce();
      if (std::chrono::steady_clock::now() >= until) break;
    }
    publishClock();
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
  for (std::uint64_t i = 0; i < steps && mayStepOnce(); ++i) stepOnce();
  publishClock();
  if (lockstep_ && lockstep_->waiting()) return;  // re-anchored when released (above)
  if (due > step_index_) {  // lagged: re-anchor so the backlog is dropped, not raced
    wall_start_ = now;
    wall_start_step_ = step_index_;
  }
}

bool SimulatorNodelet::nextStepScans() const {
  const double t = params_.start_time + static_cast<double>(step_index_) * params_.step;
  const int scan_every = t < burst_until_ ? burst_every_ : scan_every_;
  return (step_index_ + 1) % static_cast<std::uint64_t>(scan_every) == 0;
}

bool SimulatorNodelet::mayStepOnce() {
  if (!lockstep_) return true;
  if (!lockstep_->waiting() && nextStepScans()) lockstep_->nextScanDue(wallSeconds());
  return !lockstep_->waiting();
}

void SimulatorNodelet::publishClock() {
  if (clock_step_ == step_index_) return;
  clock_step_ = step_index_;
  rosgraph_msgs::Clock::Ptr clock(new rosgraph_msgs::Clock);
  clock->clock = simTime();
  clock_pub_.publish(clock);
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
  const bool scan = nextStepScans();
  ++step_index_;
  const ros::Time stamp = simTime();
  if (scan) publishClock();  // the world's clock stands at the scan's stamp when it goes out
  if (step_index_ % static_cast<std::uint64_t>(odom_every_) == 0)
    publishOdometry(stamp, t < odom_gap_until_);
  if (scan) {
    publishScan(stamp);
    if (lockstep_) lockstep_->scanPublished(stamp.toSec(), wallSeconds());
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
