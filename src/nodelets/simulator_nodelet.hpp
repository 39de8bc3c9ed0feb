#pragma once
// The sparse_nav/Simulator nodelet's state (simulator.cpp: start-up, the clock, publishing;
// simulator_world_edits.cpp: obstacles, teleports, doors and the injected faults).

#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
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

#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/core/sim/diff_drive_base.hpp"
#include "sparse_nav/core/sim/door.hpp"
#include "sparse_nav/core/sim/laser_simulator.hpp"
#include "sparse_nav/core/sim/lockstep_gate.hpp"
#include "sparse_nav/core/sim/odometry_noise.hpp"
#include "sparse_nav/core/sim/walking_people.hpp"
#include "sparse_nav/io/sim_world.hpp"
#include "sparse_nav/ros/callback_guard.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/params.hpp"
#include "sparse_nav/ros/sim_conversions.hpp"
#include "sparse_nav/ros/simulator_params.hpp"

namespace sparse_nav {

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
  void poseCallback(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg);
  /// Wall seconds since start (the lockstep gate's time).
  double wallSeconds() const;
  void tick(const ros::WallTimerEvent& event);
  /// The loaded world + the placed obstacles + the closed doors; swapped in for the base and the
  /// people. False (nothing changed) when the robot would overlap it.
  bool rebuildWorld(const std::vector<Eigen::Vector2d>& obstacles,
                    const std::vector<bool>& door_closed);
  /// Opens and closes the doors on their schedules at time t.
  void updateDoors(double t);
  void stepOnce();
  /// Whether the next step publishes a scan (~scan_rate, or a burst's rate).
  bool nextStepScans() const;
  /// Whether the lockstep lets the next step happen (always without lockstep); tells the gate
  /// when the next step is a scan's.
  bool mayStepOnce();
  /// /clock at the current step, unless it already went out.
  void publishClock();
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
  std::unique_ptr<core::sim::LockstepGate> lockstep_;  ///< with ~lockstep only
  core::sim::PeopleContactCounts last_published_contacts_;
  std::uint64_t step_index_ = 0;
  std::uint64_t clock_step_ = ~std::uint64_t{0};  ///< the step /clock last went out at
  int scan_every_ = 10, odom_every_ = 2;          ///< in steps
  core::Pose2 odom_pose_;                         ///< base in the odom frame (starts at identity)
  core::Pose2 true_at_last_odom_;                 ///< ground truth at the last odometry update
  core::control::VelocityCommand command_;
  double last_command_time_ = -1e9;  ///< sim seconds
  bool stale_ = true;
  std::uint64_t last_published_collisions_ = 0;
  std::chrono::steady_clock::time_point wall_start_, wall_epoch_;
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
  ros::Subscriber odom_gap_sub_, odom_jump_sub_, scan_burst_sub_, pose_sub_;
  /// The world as loaded (without obstacles) and the obstacles placed since, so one can leave.
  std::shared_ptr<const core::sim::OccupancyWorld> static_world_;
  std::vector<Eigen::Vector2d> obstacles_;
  std::vector<bool> door_closed_;
  std::size_t door_waits_ = 0;  ///< steps a door stayed open because someone stood in it
  ros::WallTimer timer_;
};

}  // namespace sparse_nav
