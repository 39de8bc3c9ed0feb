// sparse_nav/Controller: the poster's two successive non-linear controllers
// (core::control::TwoStageController: Regulated Pure Pursuit, then the polar pose law) driving a
// differential-drive base along the planner's path onto the goal pose, with a laser safety stop,
// goal supervision and the move_base action interface.
//
//   subscribes  plan      (nav_msgs/Path): follow it now (from the Planner's rviz goal or
//                         ~go_to_place); preempts an action goal
//               scan      (sensor_msgs/LaserScan): the safety stop (use_scan)
//               odom      (nav_msgs/Odometry, optional): the measured velocity
//               moving_obstacles (sensor_msgs/PointCloud2, optional; the Planner's
//                         ~moving_obstacles): slower near them (caution/*)
//   publishes   cmd_vel   (geometry_msgs/Twist) at control_rate while a goal is active and until
//                         the ramp to zero is done; nothing while idle (teleop may drive)
//               ~status   (actionlib_msgs/GoalStatus, latched): ACTIVE / SUCCEEDED / ABORTED
//                         with the reason, for plan-topic goals and action goals alike
//   action      move_base (move_base_msgs/MoveBaseAction): goal -> make_plan -> follow ->
//                         feedback -> succeeded, or aborted with the reason (no plan, no
//                         progress, blocked, stale pose); preempt and cancel stop the robot
//   calls       make_plan (nav_msgs/GetPlan) for action goals and to replan while blocked
//               clear_obstacles (std_srvs/Empty, optional): the planner's live obstacles, as
//                         a recovery behaviour
//   parameters  config/controller.yaml (ros_params::loadControllerParams)
//
// What the robot does is decided by core::control::NavigationExecutor (stale pose, safety stop,
// replanning, the recovery ladder, supervision); this nodelet converts, calls and reports. The
// control loop is a ros::Timer (ROS time: it follows /clock in simulation). The pose is the
// latest tf map -> base_link. Each change of behaviour is logged and published on ~status
// (ACTIVE with the behaviour as its text, e.g. "recovery: backing up 0.30 m"), since
// MoveBaseFeedback carries only the pose.
//
// Threads and locks: the action server calls goalCallback / preemptCallback with its own lock
// held and then takes mutex_; the timer therefore never calls the action server, nor a service,
// while holding mutex_ (it records what to do, releases mutex_, then does it). mutex_ guards
// everything marked below.

#include <actionlib/server/simple_action_server.h>
#include <actionlib_msgs/GoalStatus.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <nav_msgs/GetPlan.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Empty.h>
#include <tf2/exceptions.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <pluginlib/class_list_macros.hpp>

#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/common/scan_points.hpp"
#include "sparse_nav/core/control/navigation_executor.hpp"
#include "sparse_nav/ros/callback_guard.hpp"
#include "sparse_nav/ros/controller_params.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/tf_wait.hpp"
#include "sparse_nav/ros/time_math.hpp"

namespace sparse_nav {

namespace conv = ros_conversions;
namespace ctl = core::control;
using MoveBaseServer = actionlib::SimpleActionServer<move_base_msgs::MoveBaseAction>;

class ControllerNodelet : public nodelet::Nodelet {
 public:
  ControllerNodelet() = default;

 private:
  enum class Source { kNone, kAction, kTopic };

  void onInit() override;
  void planCallback(const nav_msgs::Path::ConstPtr& msg);
  void scanCallback(const sensor_msgs::LaserScan::ConstPtr& msg);
  void odomCallback(const nav_msgs::Odometry::ConstPtr& msg);
  void movingCallback(const sensor_msgs::PointCloud2::ConstPtr& msg);
  void goalCallback();
  void preemptCallback();
  void controlTimerCallback(const ros::TimerEvent& event);

  /// Asks make_plan for a path from the robot to `goal`; empty on failure (`error` says why).
  std::vector<ctl::PathPoint> requestPlan(const core::Pose2& goal, std::string& error);
  /// Path message (in map_frame, or transformed into it) -> path points; false with `error`.
  bool toPathPoints(const nav_msgs::Path& path, std::vector<ctl::PathPoint>& points,
                    std::string& error);
  std::optional<core::Pose2> robotPose(ros::Time& stamp, std::string& error) const;
  void publishCommand(const ctl::VelocityCommand& c);
  void publishStatus(std::uint8_t status, const std::string& text);
  /// Logs a step's events and reports its outcome (outside mutex_).
  void report(const ctl::NavigationStep& step, Source source);
  void clearObstacles();
  /// action_active_ (under mutex_); take: and clear it (the caller ends the goal).
  bool actionActive(bool take = false);

  ros_params::ControllerNodeParams params_;  // written in onInit only
  /// Every callback runs through it (declared before the ROS handles, which it outlives).
  ros_guard::CallbackGuard guard_{"Controller"};

  std::mutex mutex_;
  // --- guarded by mutex_ ---
  std::unique_ptr<ctl::NavigationExecutor> executor_;
  Source source_ = Source::kNone;
  std::uint64_t goal_id_ = 0;  ///< changes with every new goal, preempt and end
  /// Whether the action server has an active goal, kept here because
  /// SimpleActionServer::isActive() reads the server's current goal without the server's lock:
  /// called from planCallback or the timer it raced with acceptNewGoal in the server's goal
  /// callback (ThreadSanitizer, fault_injection). isActive() is called only inside the server's
  /// own callbacks now; set where this nodelet accepts, aborts, preempts or ends the goal.
  bool action_active_ = false;
  std::size_t bad_scans_ = 0, bad_plans_ = 0, non_finite_odom_ = 0, bad_moving_ = 0;
  // --------------------------

  // ROS handles last: destroyed first, so no callback runs against destroyed members.
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<MoveBaseServer> action_server_;
  ros::ServiceClient make_plan_client_, clear_obstacles_client_;
  ros::Subscriber plan_sub_, scan_sub_, odom_sub_, moving_sub_;
  ros::Publisher cmd_pub_, status_pub_;
  ros::Timer control_timer_;
};

void ControllerNodelet::onInit() {
  const std::string error = ros_params::loadControllerParams(getPrivateNodeHandle(), params_);
  if (!error.empty()) {
    NODELET_ERROR("Controller not started: %s", error.c_str());
    return;
  }
  try {
    executor_ = std::make_unique<ctl::NavigationExecutor>(params_.navigation);
  } catch (const std::invalid_argument& e) {  // validated above; a second line of defence
    NODELET_ERROR("Controller not started: parameter %s", e.what());
    return;
  }
  NODELET_INFO("Controller:\n%s", ros_params::describe(params_).c_str());

  ros::NodeHandle& nh = getMTNodeHandle();
  ros::NodeHandle& pnh = getMTPrivateNodeHandle();
  tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
  guard_.advertise(pnh);
  cmd_pub_ = nh.advertise<geometry_msgs::Twist>("cmd_vel", 1);
  status_pub_ = pnh.advertise<actionlib_msgs::GoalStatus>("status", 1, true);
  make_plan_client_ = nh.serviceClient<nav_msgs::GetPlan>("make_plan");
  clear_obstacles_client_ = nh.serviceClient<std_srvs::Empty>("clear_obstacles");
  action_server_ = std::make_unique<MoveBaseServer>(nh, "move_base", false);
  // A goal whose callback threw is aborted (never left active with nobody driving it).
  action_server_->registerGoalCallback([this] {
    if (!guard_.run("move_base goal", [this] { goalCallback(); }))
      guard_.run("move_base goal (abort)", [this] {
        actionActive(true);
        if (action_server_->isActive())  // in the server's callback: its lock is held
          action_server_->setAborted(move_base_msgs::MoveBaseResult(),
                                     "internal error in the goal callback (see the log)");
      });
  });
  action_server_->registerPreemptCallback(
      [this] { guard_.run("move_base preempt", [this] { preemptCallback(); }); });
  action_server_->start();
  plan_sub_ =
      nh.subscribe("plan", 1, guard_.message("plan", &ControllerNodelet::planCallback, this));
  if (params_.navigation.use_scan)
    scan_sub_ =
        nh.subscribe("scan", 1, guard_.message("scan", &ControllerNodelet::scanCallback, this));
  odom_sub_ =
      nh.subscribe("odom", 1, guard_.message("odom", &ControllerNodelet::odomCallback, this));
  moving_sub_ =
      nh.subscribe("moving_obstacles", 1,
                   guard_.message("moving_obstacles", &ControllerNodelet::movingCallback, this));
  // A control cycle that threw sends a zero command: the safe state until a cycle succeeds.
  control_timer_ = nh.createTimer(
      ros::Duration(1.0 / params_.navigation.control_rate), [this](const ros::TimerEvent& e) {
        if (!guard_.run("control timer", [&] { controlTimerCallback(e); }))
          guard_.run("control timer (stop)", [this] { publishCommand({0.0, 0.0}); });
      });
}

bool ControllerNodelet::toPathPoints(const nav_msgs::Path& path,
                                     std::vector<ctl::PathPoint>& points, std::string& error) {
  points.clear();
  if (path.poses.empty()) {
    error = "the path is empty";
    return false;
  }
  core::Pose2 to_map;  // identity
  const std::string& frame = path.header.frame_id;
  if (!frame.empty() && frame != params_.map_frame) {
    try {
      to_map =
          conv::fromTransformMsg(ros_tf::lookupTransformWall(*tf_buffer_, params_.map_frame, frame,
                                                             ros::Time(0), params_.plan_timeout)
                                     .transform);
    } catch (const tf2::TransformException& e) {
      error = "no tf " + params_.map_frame + " <- " + frame + " for the path: " + e.what();
      return false;
    }
  }
  for (const auto& p : path.poses) {
    const core::Pose2 q = to_map * conv::fromPoseMsg(p.pose);
    if (!std::isfinite(q.x) || !std::isfinite(q.y)) {
      error = "the path has a non-finite point";
      points.clear();
      return false;
    }
    points.push_back(ctl::PathPoint{q.x, q.y});
  }
  return true;
}

void ControllerNodelet::planCallback(const nav_msgs::Path::ConstPtr& msg) {
  std::string error;
  std::vector<ctl::PathPoint> points;
  const bool too_old =
      params_.max_plan_age > 0.0 && !msg->header.stamp.isZero() &&
      ros_time::secondsBetween(msg->header.stamp, ros::Time::now()) > params_.max_plan_age;
  if (too_old) error = "the plan is older than max_plan_age";
  core::Pose2 goal;
  if (error.empty() && toPathPoints(*msg, points, error)) {
    const std::string& frame = msg->header.frame_id;
    core::Pose2 to_map;
    if (!frame.empty() && frame != params_.map_frame) {
      try {
        to_map = conv::fromTransformMsg(
            tf_buffer_->lookupTransform(params_.map_frame, frame, ros::Time(0)).transform);
      } catch (const tf2::TransformException&) {
      }
    }
    goal = to_map * conv::fromPoseMsg(msg->poses.back().pose);
    if (!goal.isFinite()) error = "the path's last pose is not finite";
  }
  bool preempt_action = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (error.empty()) error = executor_->followPath(points, goal, ros::Time::now().toSec());
    if (!error.empty()) {
      ++bad_plans_;
      NODELET_WARN("Controller: plan refused (%zu refused): %s", bad_plans_, error.c_str());
      return;
    }
    preempt_action = source_ == Source::kAction && action_active_;
    if (preempt_action) action_active_ = false;
    source_ = Source::kTopic;
    ++goal_id_;
  }
  if (preempt_action) {
    move_base_msgs::MoveBaseResult result;
    action_server_->setAborted(result, "preempted by a new plan on the plan topic");
  }
  NODELET_INFO("Controller: following a plan of %zu poses to (%.2f, %.2f, %.2f)", msg->poses.size(),
               goal.x, goal.y, goal.yaw);
  publishStatus(actionlib_msgs::GoalStatus::ACTIVE, "following the plan topic's path");
}

void ControllerNodelet::scanCallback(const sensor_msgs::LaserScan::ConstPtr& msg) {
  const std::string problem = conv::checkLaserScan(*msg);
  core::Pose2 laser_in_base;
  std::string error = problem;
  if (error.empty()) {
    try {
      laser_in_base = conv::fromTransformMsg(
          ros_tf::lookupTransformWall(*tf_buffer_, params_.base_frame, msg->header.frame_id,
                                      ros::Time(0), 0.1)
              .transform);
    } catch (const tf2::TransformException& e) {
      error = std::string("no tf to the laser frame: ") + e.what();
    }
  }
  std::vector<Eigen::Vector2d> points;
  if (error.empty()) {
    // The core's beam classifier, as the Mapper and simmap use it (no-return and invalid
    // readings dropped).
    core::LaserScan scan = conv::fromMsg(*msg);
    scan.laser_in_base = laser_in_base;
    points = core::scanToPoints(scan, core::ScanPointsConfig{}).points;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (!error.empty()) {
    ++bad_scans_;
    NODELET_WARN_THROTTLE(5.0, "Controller: scan ignored (%zu ignored): %s", bad_scans_,
                          error.c_str());
    return;
  }
  executor_->updateScan(std::move(points), msg->header.stamp.toSec());
}

void ControllerNodelet::odomCallback(const nav_msgs::Odometry::ConstPtr& msg) {
  const ctl::VelocityCommand v{msg->twist.twist.linear.x, msg->twist.twist.angular.z};
  std::lock_guard<std::mutex> lock(mutex_);
  if (!std::isfinite(v.v) || !std::isfinite(v.w)) {
    ++non_finite_odom_;
    NODELET_WARN_THROTTLE(5.0, "Controller: non-finite odometry twist ignored (%zu)",
                          non_finite_odom_);
    return;
  }
  executor_->updateVelocity(v, msg->header.stamp.toSec());
}

void ControllerNodelet::movingCallback(const sensor_msgs::PointCloud2::ConstPtr& msg) {
  std::vector<Eigen::Vector2d> points;
  std::string error;
  if (conv::fromPointCloud2(*msg, points, &error) && msg->header.frame_id != params_.map_frame) {
    try {
      const core::Pose2 to_map = conv::fromTransformMsg(
          tf_buffer_->lookupTransform(params_.map_frame, msg->header.frame_id, ros::Time(0))
              .transform);
      for (auto& p : points) p = to_map.transform(p);
    } catch (const tf2::TransformException& e) {
      error = std::string("no tf to the map frame: ") + e.what();
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (!error.empty()) {
    ++bad_moving_;
    NODELET_WARN_THROTTLE(10.0, "Controller: moving obstacles ignored (%zu ignored): %s",
                          bad_moving_, error.c_str());
    return;
  }
  executor_->updateMovingObstacles(std::move(points), msg->header.stamp.toSec());
}

void ControllerNodelet::goalCallback() {
  // Called by the action server with its lock held.
  const move_base_msgs::MoveBaseGoalConstPtr goal = action_server_->acceptNewGoal();
  std::string error;
  core::Pose2 target = conv::fromPoseMsg(goal->target_pose.pose);
  const std::string& frame = goal->target_pose.header.frame_id;
  if (!target.isFinite()) {
    error = "the goal pose is not finite";
  } else if (!frame.empty() && frame != params_.map_frame) {
    try {
      target =
          conv::fromTransformMsg(ros_tf::lookupTransformWall(*tf_buffer_, params_.map_frame, frame,
                                                             ros::Time(0), params_.plan_timeout)
                                     .transform) *
          target;
    } catch (const tf2::TransformException& e) {
      error = "no tf " + params_.map_frame + " <- " + frame + " for the goal: " + e.what();
    }
  }
  if (!error.empty()) {
    NODELET_WARN("Controller: move_base goal aborted: %s", error.c_str());
    actionActive(true);
    action_server_->setAborted(move_base_msgs::MoveBaseResult(), error);
    publishStatus(actionlib_msgs::GoalStatus::ABORTED, error);
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  executor_->startGoal(target, ros::Time::now().toSec());  // the timer asks for its plan
  source_ = Source::kAction;
  action_active_ = true;
  ++goal_id_;
  NODELET_INFO("Controller: move_base goal (%.2f, %.2f, %.2f)", target.x, target.y, target.yaw);
}

void ControllerNodelet::preemptCallback() {
  // Called by the action server with its lock held (cancel, or a new goal replacing this one).
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (source_ == Source::kAction) {
      executor_->cancel();
      source_ = Source::kNone;
      ++goal_id_;
    }
    action_active_ = false;
  }
  action_server_->setPreempted(move_base_msgs::MoveBaseResult(), "preempted: stopping");
  publishStatus(actionlib_msgs::GoalStatus::PREEMPTED, "preempted: stopping");
  NODELET_INFO("Controller: move_base goal preempted, stopping");
}

std::vector<ctl::PathPoint> ControllerNodelet::requestPlan(const core::Pose2& goal,
                                                           std::string& error) {
  nav_msgs::GetPlan srv;
  srv.request.start.header.frame_id = "";  // from the robot's pose
  srv.request.goal.header.frame_id = params_.map_frame;
  srv.request.goal.header.stamp = ros::Time::now();
  srv.request.goal.pose = conv::toPoseMsg(goal);
  std::vector<ctl::PathPoint> points;
  if (!make_plan_client_.waitForExistence(ros::Duration(params_.plan_timeout))) {
    error = "no plan: the make_plan service is not available";
    return points;
  }
  if (!make_plan_client_.call(srv)) {
    error = "no plan: the make_plan call failed";
    return points;
  }
  if (srv.response.plan.poses.empty()) {
    error = "no plan: the planner returned an empty path (its log says why)";
    return points;
  }
  if (!toPathPoints(srv.response.plan, points, error)) error = "no plan: " + error;
  return points;
}

std::optional<core::Pose2> ControllerNodelet::robotPose(ros::Time& stamp,
                                                        std::string& error) const {
  try {
    const geometry_msgs::TransformStamped t =
        tf_buffer_->lookupTransform(params_.map_frame, params_.base_frame, ros::Time(0));
    stamp = t.header.stamp;
    return conv::fromTransformMsg(t.transform);
  } catch (const tf2::TransformException& e) {
    error = e.what();
    return std::nullopt;
  }
}

void ControllerNodelet::publishCommand(const ctl::VelocityCommand& c) {
  geometry_msgs::Twist::Ptr msg(new geometry_msgs::Twist);
  msg->linear.x = c.v;
  msg->angular.z = c.w;
  cmd_pub_.publish(msg);
}

void ControllerNodelet::publishStatus(std::uint8_t status, const std::string& text) {
  actionlib_msgs::GoalStatus::Ptr msg(new actionlib_msgs::GoalStatus);
  msg->status = status;
  msg->text = text;
  msg->goal_id.stamp = ros::Time::now();
  status_pub_.publish(msg);
}

void ControllerNodelet::controlTimerCallback(const ros::TimerEvent&) {
  const ros::Time now = ros::Time::now();
  std::string pose_error;
  ros::Time pose_stamp;
  const std::optional<core::Pose2> pose = robotPose(pose_stamp, pose_error);
  ctl::NavigationStep step;
  Source source = Source::kNone;
  std::uint64_t goal_id = 0;
  core::Pose2 goal;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    step = executor_->step(now.toSec(), pose,
                           pose ? pose_stamp.toSec() : std::numeric_limits<double>::quiet_NaN());
    source = source_;
    goal_id = goal_id_;
    goal = executor_->goal();
    if (step.outcome != ctl::NavigationOutcome::kNone) {
      source_ = Source::kNone;
      ++goal_id_;
    }
  }
  if (step.publish) publishCommand(step.command);
  if (!pose && step.publish)
    NODELET_WARN_THROTTLE(5.0, "Controller: no pose (map -> %s): %s", params_.base_frame.c_str(),
                          pose_error.c_str());
  report(step, source);

  // Services outside the lock; a goal that changed meanwhile ignores the answer.
  if (step.clear_obstacles) clearObstacles();
  if (step.request_plan && step.outcome == ctl::NavigationOutcome::kNone) {
    std::string error;
    const std::vector<ctl::PathPoint> path = requestPlan(goal, error);
    ctl::NavigationStep answer;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (goal_id != goal_id_) return;
      answer = executor_->planResult(path, error, ros::Time::now().toSec());
      if (answer.outcome != ctl::NavigationOutcome::kNone) {
        source_ = Source::kNone;
        ++goal_id_;
      }
    }
    report(answer, source);
    if (answer.outcome != ctl::NavigationOutcome::kNone) return;
  }
  if (source == Source::kAction && step.outcome == ctl::NavigationOutcome::kNone && pose &&
      actionActive()) {
    move_base_msgs::MoveBaseFeedback feedback;
    feedback.base_position.header.frame_id = params_.map_frame;
    feedback.base_position.header.stamp = pose_stamp;
    feedback.base_position.pose = conv::toPoseMsg(*pose);
    action_server_->publishFeedback(feedback);
  }
}

void ControllerNodelet::report(const ctl::NavigationStep& step, Source source) {
  for (const ctl::NavigationEvent& e : step.events) {
    if (e.warning)
      NODELET_WARN("Controller: %s", e.text.c_str());
    else
      NODELET_INFO("Controller: %s", e.text.c_str());
  }
  if (step.status_changed && step.outcome == ctl::NavigationOutcome::kNone) {
    std::string status;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (executor_->active()) status = executor_->status();
    }
    if (!status.empty()) publishStatus(actionlib_msgs::GoalStatus::ACTIVE, status);
  }
  if (step.outcome == ctl::NavigationOutcome::kNone) return;
  const bool ok = step.outcome == ctl::NavigationOutcome::kSucceeded;
  if (ok)
    NODELET_INFO("Controller: %s", step.outcome_text.c_str());
  else
    NODELET_WARN("Controller: goal aborted: %s", step.outcome_text.c_str());
  publishStatus(ok ? actionlib_msgs::GoalStatus::SUCCEEDED : actionlib_msgs::GoalStatus::ABORTED,
                step.outcome_text);
  if (source == Source::kAction && actionActive(true)) {
    if (ok)
      action_server_->setSucceeded(move_base_msgs::MoveBaseResult(), step.outcome_text);
    else
      action_server_->setAborted(move_base_msgs::MoveBaseResult(), step.outcome_text);
  }
}

bool ControllerNodelet::actionActive(bool take) {
  std::lock_guard<std::mutex> lock(mutex_);
  const bool active = action_active_;
  if (take) action_active_ = false;
  return active;
}

void ControllerNodelet::clearObstacles() {
  std_srvs::Empty srv;
  if (!clear_obstacles_client_.exists() || !clear_obstacles_client_.call(srv))
    NODELET_WARN_THROTTLE(30.0,
                          "Controller: recovery: the clear_obstacles service (%s) is not "
                          "available; skipped",
                          clear_obstacles_client_.getService().c_str());
}

}  // namespace sparse_nav

PLUGINLIB_EXPORT_CLASS(sparse_nav::ControllerNodelet, nodelet::Nodelet)
