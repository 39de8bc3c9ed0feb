// sparse_nav/Controller: the poster's two successive non-linear controllers
// (core::control::TwoStageController: Regulated Pure Pursuit, then the polar pose law) driving a
// differential-drive base along the planner's path onto the goal pose, with a laser safety stop,
// goal supervision and the move_base action interface.
//
//   subscribes  plan      (nav_msgs/Path): follow it now (from the Planner's rviz goal or
//                         ~go_to_place); preempts an action goal
//               scan      (sensor_msgs/LaserScan): the safety stop (use_scan)
//               odom      (nav_msgs/Odometry, optional): the measured velocity
//   publishes   cmd_vel   (geometry_msgs/Twist) at control_rate while a goal is active and until
//                         the ramp to zero is done; nothing while idle (teleop may drive)
//               ~status   (actionlib_msgs/GoalStatus, latched): ACTIVE / SUCCEEDED / ABORTED
//                         with the reason, for plan-topic goals and action goals alike
//   action      move_base (move_base_msgs/MoveBaseAction): goal -> make_plan -> follow ->
//                         feedback -> succeeded, or aborted with the reason (no plan, no
//                         progress, blocked, stale pose); preempt and cancel stop the robot
//   calls       make_plan (nav_msgs/GetPlan) for action goals and to replan while blocked
//   parameters  config/controller.yaml (ros_params::loadControllerParams)
//
// The control loop is a ros::Timer (ROS time: it follows /clock in simulation). The pose is the
// latest tf map -> base_link; older than pose_timeout it is stale and the robot stops. Blocked
// (an obstacle in the braking corridor, or no recent scan): the control law is cancelled so the
// core ramps the command to zero within the limits, a new plan is asked for at once and every
// replan_period, and the goal is aborted after blocked_timeout; when the corridor for the cruise
// speed clears (hysteresis: a stopped robot would otherwise see only its footprint), the (new)
// path is followed again from the current command.
//
// Threads and locks: the action server calls goalCallback / preemptCallback with its own lock
// held and then takes mutex_; the timer therefore never calls the action server while holding
// mutex_ (it records what to report, releases mutex_, then reports). mutex_ guards everything
// marked below.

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

#include "sparse_nav/core/control/goal_supervisor.hpp"
#include "sparse_nav/core/control/two_stage_controller.hpp"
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
  /// What the timer reports after releasing mutex_.
  struct Report {
    enum class Kind { kNone, kFeedback, kSucceeded, kAborted } kind = Kind::kNone;
    Source source = Source::kNone;
    std::string text;
    geometry_msgs::PoseStamped pose;
  };

  void onInit() override;
  void planCallback(const nav_msgs::Path::ConstPtr& msg);
  void scanCallback(const sensor_msgs::LaserScan::ConstPtr& msg);
  void odomCallback(const nav_msgs::Odometry::ConstPtr& msg);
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
  /// Under mutex_: forget the goal; the core ramps the command to zero.
  void stopGoalLocked();

  ros_params::ControllerNodeParams params_;  // written in onInit only
  /// Every callback runs through it (declared before the ROS handles, which it outlives).
  ros_guard::CallbackGuard guard_{"Controller"};

  std::mutex mutex_;
  // --- guarded by mutex_ ---
  std::unique_ptr<ctl::TwoStageController> controller_;
  std::unique_ptr<ctl::GoalSupervisor> supervisor_;
  Source source_ = Source::kNone;
  bool need_plan_ = false;  ///< action goal accepted, make_plan not called yet
  bool blocked_ = false;
  core::Pose2 goal_;
  std::vector<ctl::PathPoint> path_;
  bool ramping_down_ = false;                 ///< idle, but the last command was not zero yet
  std::vector<Eigen::Vector2d> scan_points_;  ///< base frame, from the last scan
  ros::Time scan_stamp_;
  ctl::VelocityCommand measured_;
  ctl::VelocityCommand last_published_;  ///< the last cmd_vel sent
  double last_direction_ = 1.0;          ///< sign of the last non-zero linear command
  ros::Time measured_stamp_;
  ros::Time last_cycle_;
  std::size_t stale_poses_ = 0, bad_scans_ = 0, bad_plans_ = 0, non_finite_odom_ = 0;
  // --------------------------

  // ROS handles last: destroyed first, so no callback runs against destroyed members.
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<MoveBaseServer> action_server_;
  ros::ServiceClient make_plan_client_;
  ros::Subscriber plan_sub_, scan_sub_, odom_sub_;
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
    controller_ = std::make_unique<ctl::TwoStageController>(params_.controller);
    supervisor_ = std::make_unique<ctl::GoalSupervisor>(params_.supervisor);
  } catch (const std::invalid_argument& e) {  // validated above; a second line of defence
    NODELET_ERROR("Controller not started: parameter %s", e.what());
    return;
  }
  NODELET_INFO("Controller:\n%s", ros_params::describe(params_).c_str());
  controller_->setClearanceFunction([this](const Eigen::Vector2d&) {
    // Called from compute() with mutex_ held: the nearest laser return seen from the base.
    double best = std::numeric_limits<double>::infinity();
    for (const auto& p : scan_points_) best = std::min(best, p.norm());
    return best;
  });

  ros::NodeHandle& nh = getMTNodeHandle();
  ros::NodeHandle& pnh = getMTPrivateNodeHandle();
  tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
  guard_.advertise(pnh);
  cmd_pub_ = nh.advertise<geometry_msgs::Twist>("cmd_vel", 1);
  status_pub_ = pnh.advertise<actionlib_msgs::GoalStatus>("status", 1, true);
  make_plan_client_ = nh.serviceClient<nav_msgs::GetPlan>("make_plan");
  action_server_ = std::make_unique<MoveBaseServer>(nh, "move_base", false);
  // A goal whose callback threw is aborted (never left active with nobody driving it).
  action_server_->registerGoalCallback([this] {
    if (!guard_.run("move_base goal", [this] { goalCallback(); }))
      guard_.run("move_base goal (abort)", [this] {
        if (action_server_->isActive())
          action_server_->setAborted(move_base_msgs::MoveBaseResult(),
                                     "internal error in the goal callback (see the log)");
      });
  });
  action_server_->registerPreemptCallback(
      [this] { guard_.run("move_base preempt", [this] { preemptCallback(); }); });
  action_server_->start();
  plan_sub_ =
      nh.subscribe("plan", 1, guard_.message("plan", &ControllerNodelet::planCallback, this));
  if (params_.use_scan)
    scan_sub_ =
        nh.subscribe("scan", 1, guard_.message("scan", &ControllerNodelet::scanCallback, this));
  odom_sub_ =
      nh.subscribe("odom", 1, guard_.message("odom", &ControllerNodelet::odomCallback, this));
  // A control cycle that threw sends a zero command: the safe state until a cycle succeeds.
  control_timer_ =
      nh.createTimer(ros::Duration(1.0 / params_.control_rate), [this](const ros::TimerEvent& e) {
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
    if (!error.empty()) {
      ++bad_plans_;
      NODELET_WARN("Controller: plan refused (%zu refused): %s", bad_plans_, error.c_str());
      return;
    }
    const std::string refused = controller_->reset(points, goal);
    if (!refused.empty()) {
      ++bad_plans_;
      NODELET_WARN("Controller: plan refused: %s", refused.c_str());
      return;
    }
    preempt_action = source_ == Source::kAction;
    source_ = Source::kTopic;
    need_plan_ = false;
    blocked_ = false;
    goal_ = goal;
    path_ = points;
    supervisor_->start(ros::Time::now().toSec());
  }
  if (preempt_action && action_server_->isActive()) {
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
    points.reserve(msg->ranges.size());
    for (std::size_t i = 0; i < msg->ranges.size(); ++i) {
      const double r = msg->ranges[i];
      if (!std::isfinite(r) || r < msg->range_min || r >= msg->range_max) continue;
      const double a = msg->angle_min + static_cast<double>(i) * msg->angle_increment;
      const Eigen::Vector2d p =
          laser_in_base.transform(Eigen::Vector2d(r * std::cos(a), r * std::sin(a)));
      points.push_back(p);
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (!error.empty()) {
    ++bad_scans_;
    NODELET_WARN_THROTTLE(5.0, "Controller: scan ignored (%zu ignored): %s", bad_scans_,
                          error.c_str());
    return;
  }
  scan_points_ = std::move(points);
  scan_stamp_ = msg->header.stamp;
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
  measured_ = v;
  measured_stamp_ = msg->header.stamp;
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
    action_server_->setAborted(move_base_msgs::MoveBaseResult(), error);
    publishStatus(actionlib_msgs::GoalStatus::ABORTED, error);
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  controller_->cancel();  // ramp down until the plan is there
  source_ = Source::kAction;
  need_plan_ = true;
  blocked_ = false;
  goal_ = target;
  path_.clear();
  supervisor_->start(ros::Time::now().toSec());
  NODELET_INFO("Controller: move_base goal (%.2f, %.2f, %.2f)", target.x, target.y, target.yaw);
}

void ControllerNodelet::preemptCallback() {
  // Called by the action server with its lock held (cancel, or a new goal replacing this one).
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (source_ == Source::kAction) stopGoalLocked();
  }
  action_server_->setPreempted(move_base_msgs::MoveBaseResult(), "preempted: stopping");
  publishStatus(actionlib_msgs::GoalStatus::PREEMPTED, "preempted: stopping");
  NODELET_INFO("Controller: move_base goal preempted, stopping");
}

void ControllerNodelet::stopGoalLocked() {
  controller_->cancel();
  source_ = Source::kNone;
  need_plan_ = false;
  blocked_ = false;
  path_.clear();
  ramping_down_ = true;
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
  // 1. An accepted action goal needs its plan (a service call: outside mutex_).
  bool need_plan = false;
  core::Pose2 goal;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    need_plan = need_plan_ && source_ == Source::kAction;
    goal = goal_;
  }
  Report report;
  if (need_plan) {
    std::string error;
    std::vector<ctl::PathPoint> path = requestPlan(goal, error);
    std::lock_guard<std::mutex> lock(mutex_);
    if (source_ == Source::kAction && need_plan_) {  // not preempted meanwhile
      need_plan_ = false;
      if (error.empty()) error = controller_->reset(path, goal_);
      if (error.empty()) {
        path_ = std::move(path);
      } else {
        stopGoalLocked();
        report.kind = Report::Kind::kAborted;
        report.source = Source::kAction;
        report.text = error;
      }
    }
  }

  // 2. One control cycle.
  std::string pose_error;
  ros::Time pose_stamp;
  const std::optional<core::Pose2> pose = robotPose(pose_stamp, pose_error);
  bool publish = false;
  ctl::VelocityCommand command;
  bool replan = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const bool active = source_ != Source::kNone;
    if (!active && !ramping_down_) {
      last_cycle_ = now;
      // Idle and stopped: publish nothing.
    } else {
      // Differences by ros_time (never throws: the clock may jump, a stamp may be garbage).
      double dt = last_cycle_.isZero() ? 1.0 / params_.control_rate
                                       : ros_time::secondsBetween(last_cycle_, now);
      if (!(dt > 0.0) || dt > 1.0) dt = 1.0 / params_.control_rate;  // time jumped
      last_cycle_ = now;
      const bool stale = !pose ||
                         ros_time::secondsBetween(pose_stamp, now) > params_.pose_timeout ||
                         !pose->isFinite();
      const bool fresh_odom = !measured_stamp_.isZero() &&
                              ros_time::secondsBetween(measured_stamp_, now) < params_.pose_timeout;
      const ctl::VelocityCommand velocity = fresh_odom ? measured_ : controller_->lastCommand();
      if (stale) {
        ++stale_poses_;
        NODELET_WARN_THROTTLE(2.0, "Controller: stale or missing pose (%zu cycles): %s",
                              stale_poses_, pose ? "older than pose_timeout" : pose_error.c_str());
        // Ramp down (the final limiter below), keeping the goal for when the pose is back.
        command = {0.0, 0.0};
        publish = true;
      } else {
        const bool scan_stale = params_.use_scan && params_.scan_timeout > 0.0 &&
                                (scan_stamp_.isZero() ||
                                 ros_time::secondsBetween(scan_stamp_, now) > params_.scan_timeout);
        // Hysteresis: a blocked robot stands still, and at v = 0 only the footprint would be
        // checked; it resumes only when the corridor for its cruise speed is clear.
        const double last_v = controller_->lastCommand().v;
        if (last_v != 0.0) last_direction_ = last_v > 0.0 ? 1.0 : -1.0;
        const double v_check =
            blocked_ ? last_direction_ * params_.controller.follower.desired_linear_velocity
                     : last_v;
        // The path's points, for the safety check and the progress measure of this cycle.
        std::vector<Eigen::Vector2d> path;
        path.reserve(path_.size());
        for (const auto& p : path_) path.emplace_back(p.x, p.y);
        Eigen::Vector2d hit(0.0, 0.0);
        bool obstacle = false;
        if (params_.use_scan && path.size() >= 2) {
          // Along the path (see obstacleOnPath): returns in map coordinates.
          std::vector<Eigen::Vector2d> in_map;
          in_map.reserve(scan_points_.size());
          for (const auto& p : scan_points_) in_map.push_back(pose->transform(p));
          const double length = v_check * v_check / (2.0 * params_.safety.max_deceleration) +
                                params_.safety.stop_margin + params_.safety.robot_radius;
          obstacle = ctl::obstacleOnPath(
              in_map, pose->translation(), path, length,
              params_.safety.robot_radius + params_.safety.footprint_margin, &hit);
          if (obstacle) hit = pose->inverse().transform(hit);
        } else if (params_.use_scan) {
          obstacle = ctl::obstacleAhead(scan_points_, v_check, params_.safety, &hit);
        }
        const bool blocked_now = active && !need_plan_ && (obstacle || scan_stale);
        if (blocked_now && !blocked_) {
          if (obstacle)
            NODELET_WARN(
                "Controller: obstacle in the braking corridor at (%.2f, %.2f) m in %s "
                "(v %.2f m/s): stopping",
                hit.x(), hit.y(), params_.base_frame.c_str(), v_check);
          else
            NODELET_WARN("Controller: no scan for scan_timeout: stopping");
          controller_->cancel();  // the core ramps to zero within the limits
        } else if (!blocked_now && blocked_ && active) {
          NODELET_INFO("Controller: the way is clear again, resuming");
          controller_->reset(path_, goal_);
        }
        blocked_ = blocked_now;
        const ctl::ControllerOutput out = controller_->compute(*pose, velocity, dt);
        command = out.command;
        publish = true;
        if (active && !need_plan_) {
          // Progress is measured along the path: it may lead away from the goal first.
          const double remaining = path.empty()
                                       ? std::hypot(goal_.x - pose->x, goal_.y - pose->y)
                                       : ctl::remainingPathLength(path, pose->translation());
          const ctl::SupervisorVerdict verdict = supervisor_->update(
              now.toSec(), remaining, core::normalizeAngle(goal_.yaw - pose->yaw), blocked_);
          if (out.status == ctl::ControllerStatus::kSucceeded) {
            report.kind = Report::Kind::kSucceeded;
            report.source = source_;
            report.text = "goal reached";
            stopGoalLocked();
          } else if (verdict == ctl::SupervisorVerdict::kAbortBlocked ||
                     verdict == ctl::SupervisorVerdict::kAbortNoProgress) {
            report.kind = Report::Kind::kAborted;
            report.source = source_;
            report.text = verdict == ctl::SupervisorVerdict::kAbortBlocked
                              ? "blocked: an obstacle stayed in the way for blocked_timeout"
                              : "no progress towards the goal for progress_timeout";
            stopGoalLocked();
          } else if (verdict == ctl::SupervisorVerdict::kReplan) {
            replan = true;
          } else if (report.kind == Report::Kind::kNone && source_ == Source::kAction) {
            report.kind = Report::Kind::kFeedback;
            report.source = Source::kAction;
          }
        }
      }
      // The published stream is limited once more against what was really sent: after a stale
      // pose or a block the core's own last command may differ from it.
      command = ctl::limitVelocity(command, last_published_, dt, params_.controller.limits);
      last_published_ = command;
      if (source_ == Source::kNone && command.v == 0.0 && command.w == 0.0) ramping_down_ = false;
    }
    goal = goal_;
  }
  if (publish) publishCommand(command);

  // 3. Replan while blocked (service call outside the lock); the new path is used when the
  //    corridor clears.
  if (replan) {
    std::string error;
    std::vector<ctl::PathPoint> path = requestPlan(goal, error);
    std::lock_guard<std::mutex> lock(mutex_);
    if (!path.empty() && source_ != Source::kNone) {
      path_ = std::move(path);
      supervisor_->newPath(ros::Time::now().toSec());  // a detour is progress along it
      NODELET_INFO("Controller: replanned while blocked: %zu poses", path_.size());
    } else if (!error.empty()) {
      NODELET_WARN("Controller: replanning while blocked failed: %s", error.c_str());
    }
  }

  // 4. Reports, outside mutex_ (the action server has its own lock).
  if (report.kind == Report::Kind::kNone) return;
  if (report.kind == Report::Kind::kFeedback) {
    if (!pose || !action_server_->isActive()) return;
    move_base_msgs::MoveBaseFeedback feedback;
    feedback.base_position.header.frame_id = params_.map_frame;
    feedback.base_position.header.stamp = pose_stamp;
    feedback.base_position.pose = conv::toPoseMsg(*pose);
    action_server_->publishFeedback(feedback);
    return;
  }
  const bool ok = report.kind == Report::Kind::kSucceeded;
  if (ok)
    NODELET_INFO("Controller: %s", report.text.c_str());
  else
    NODELET_WARN("Controller: goal aborted: %s", report.text.c_str());
  publishStatus(ok ? actionlib_msgs::GoalStatus::SUCCEEDED : actionlib_msgs::GoalStatus::ABORTED,
                report.text);
  if (report.source == Source::kAction && action_server_->isActive()) {
    if (ok)
      action_server_->setSucceeded(move_base_msgs::MoveBaseResult(), report.text);
    else
      action_server_->setAborted(move_base_msgs::MoveBaseResult(), report.text);
  }
}

}  // namespace sparse_nav

PLUGINLIB_EXPORT_CLASS(sparse_nav::ControllerNodelet, nodelet::Nodelet)
