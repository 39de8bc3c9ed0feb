#pragma once
// The robot's navigation behaviour around the control law, as one ROS-free state machine used by
// the Controller nodelet, `sparse_nav_offline simmap`'s tour and the tests alike:
//
//   idle --followPath()/startGoal()--> (waiting for a plan) --> following --> succeeded
//                                                 |                 |  ^
//                                                 v                 v  | the corridor clears
//                                              aborted           blocked --> recovery ladder
//
// Every cycle (step()):
//  - Stale or missing pose: the command ramps to zero; the goal is kept for when it is back.
//  - Safety stop: a laser return in the braking corridor along the path (obstacleOnPath), or no
//    scan for scan_timeout, blocks the robot. The control law is cancelled, so the command ramps
//    to zero within the limits, and a new plan is asked for at once and every replan_period.
//    The robot resumes when the corridor for its cruise speed is clear (hysteresis: a stopped
//    robot would otherwise check only its footprint), on the newest path.
//  - Recovery ladder, while it stays blocked: after `wait_time` of waiting (a person crossing
//    walks on), in order, each followed by a replan: back up a short way, rotate in place to
//    re-see, clear the planner's live obstacles, replan once more. Each is a parameter (0 turns
//    it off) and each is reported (events, status()). Backing up goes only where the robot has
//    just driven (its trail, so into space known to be free even with a front-only laser) and
//    only while no current laser return lies in the corridor behind it; rotating in place sweeps
//    only the footprint disc, so it is done only while no return lies inside it.
//  - Abort `blocked` only when the ladder is used up and the robot has been blocked for
//    blocked_timeout; abort `no progress` after progress_timeout without progress along the path.
//  - Near people, slower: while a moving obstacle (updateMovingObstacles: what the planner's
//    live-obstacle layer saw move) is within caution.distance of the robot, the speed is capped
//    at caution.max_speed, keeping the path's curvature.
//  - Every published command passes through limitVelocity() against the last published one.
//
// The caller owns the I/O: it feeds scans and odometry as they arrive, asks make_plan when a
// step says so (then calls planResult()), calls the planner's clear service when a step says so,
// publishes the command, and reports the outcome. Times are seconds of one clock (ROS time in the
// nodelet, simulated time offline); a clock that jumps back restarts the supervisor's clocks.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/control/goal_supervisor.hpp"
#include "sparse_nav/core/control/two_stage_controller.hpp"

namespace sparse_nav::core::control {

struct RecoveryConfig {
  double wait_time = 2.0;         ///< s blocked before the first behaviour (a person walks on)
  double backup_distance = 0.30;  ///< m backed up along the trail (0: never back up)
  double backup_speed = 0.10;     ///< m/s
  double rotate_angle = 6.283185307179586;  ///< rad turned in place (0: never rotate)
  double rotate_speed = 0.8;                ///< rad/s
  bool clear_obstacles = true;              ///< ask the planner to forget its live obstacles
  /// s of unblocked driving (or 0.5 m of progress along the path) after which the ladder
  /// starts again
  double reset_after = 5.0;
  std::string validate() const;
};

struct CautionConfig {
  double distance = 1.5;    ///< m from the robot's centre to a moving obstacle (0: never slow)
  double max_speed = 0.25;  ///< m/s while one is that near
  double timeout = 1.0;     ///< s: moving obstacles older than this are forgotten
  std::string validate() const;
};

struct NavigationExecutorConfig {
  TwoStageControllerConfig controller;
  SafetyConfig safety;
  SupervisorConfig supervisor;
  RecoveryConfig recovery;
  CautionConfig caution;
  double control_rate = 20.0;    ///< Hz: the nominal cycle when the clock jumps
  double pose_timeout = 0.5;     ///< s: an older pose is stale (stop); also the odometry's
  double scan_timeout = 0.5;     ///< s: no scan for this long blocks the robot (0: no check)
  bool use_scan = true;          ///< the laser safety stop
  std::string validate() const;  ///< "" or a message naming the bad field (nested: safety.*)
};

enum class NavigationState {
  kIdle,
  kWaitingForPlan,
  kFollowing,
  kBlocked,
  kBackingUp,
  kRotating,
  kStale
};
const char* toString(NavigationState s);

enum class NavigationOutcome { kNone, kSucceeded, kAborted };

struct NavigationEvent {
  bool warning = false;
  std::string text;
};

struct NavigationStep {
  bool publish = false;          ///< send `command` (false: idle and stopped; teleop may drive)
  VelocityCommand command;       ///< limited against the previous published command
  bool request_plan = false;     ///< plan from the robot to goal() now; then planResult()
  bool clear_obstacles = false;  ///< ask the planner to forget its live obstacles now
  NavigationOutcome outcome = NavigationOutcome::kNone;
  std::string outcome_text;             ///< why it ended
  std::vector<NavigationEvent> events;  ///< state changes, for the log
  bool status_changed = false;          ///< status() differs from the last step's
};

class NavigationExecutor {
 public:
  /// Throws std::invalid_argument with validate()'s message.
  explicit NavigationExecutor(const NavigationExecutorConfig& config);

  /// Follow `path` (map frame) to `goal` now (a plan-topic goal). "" or why it is refused (the
  /// previous goal then continues).
  std::string followPath(const std::vector<PathPoint>& path, const Pose2& goal, double now);
  /// A goal without a path (an action goal): the next step asks for one.
  void startGoal(const Pose2& goal, double now);
  /// The answer to request_plan: a path, or an empty one with `error`. For a goal waiting for
  /// its first plan a failure ends it (outcome kAborted); while blocked the path is followed when
  /// the corridor clears. Ignored when idle.
  NavigationStep planResult(const std::vector<PathPoint>& path, const std::string& error,
                            double now);
  /// Forget the goal (preempt, cancel); the command ramps to zero.
  void cancel();

  /// The latest laser returns in the base frame (x forward, y left; m), stamped.
  void updateScan(std::vector<Eigen::Vector2d> points, double stamp);
  /// Moving obstacles (map frame), stamped; replaces the previous ones.
  void updateMovingObstacles(std::vector<Eigen::Vector2d> points, double stamp);
  /// The measured base velocity (odometry twist), stamped. Non-finite values are ignored.
  void updateVelocity(const VelocityCommand& v, double stamp);

  /// One control cycle at `now`: `pose` is map -> base at `pose_stamp` (nullopt: none).
  NavigationStep step(double now, const std::optional<Pose2>& pose, double pose_stamp);

  bool active() const { return state_ != NavigationState::kIdle; }
  NavigationState state() const;
  /// What the robot is doing, for ~status: "following the path", "blocked: waiting (replanning)",
  /// "recovery: backing up 0.30 m", ...
  const std::string& status() const { return status_; }
  const Pose2& goal() const { return goal_; }
  const std::vector<PathPoint>& path() const { return path_; }
  const NavigationExecutorConfig& config() const { return config_; }
  std::size_t staleCycles() const { return stale_cycles_; }

 private:
  enum class Rung { kWait, kBackUp, kRotate, kClear, kReplan, kExhausted };

  void stopGoal();
  void setPath(const std::vector<PathPoint>& path);
  void setStatus(const std::string& text, NavigationStep& out);
  bool obstacleInCorridor(const Pose2& pose, double v_check, Eigen::Vector2d* hit) const;
  /// Enters the next rung of the ladder that applies here; returns false when none is left.
  bool nextRung(const Pose2& pose, double now, NavigationStep& out);
  bool backUpIsSafe(const Pose2& pose, double distance) const;
  bool footprintClear() const;
  double remaining(const Pose2& pose) const;  ///< the supervisor's progress measure
  void recordTrail(const Pose2& pose);
  VelocityCommand recoveryMotion(const Pose2& pose, double now, NavigationStep& out);
  /// Caps `command` near a moving obstacle (reporting the change).
  void applyCaution(const Pose2& pose, double now, VelocityCommand& command, NavigationStep& out);
  void followOrBlock(const Pose2& pose, double now, double dt, NavigationStep& out,
                     VelocityCommand& command);

  NavigationExecutorConfig config_;
  TwoStageController controller_;
  GoalSupervisor supervisor_;

  NavigationState state_ = NavigationState::kIdle;
  std::string status_ = "idle";
  Pose2 goal_;
  std::vector<PathPoint> path_;
  std::vector<Eigen::Vector2d> path_xy_;  ///< path_'s points, for the safety and progress checks
  bool ramping_down_ = false;             ///< idle, but the last published command was not zero yet
  bool plan_requested_ = false;           ///< waiting for the first plan: asked for it already
  bool stale_ = false;                    ///< the last step had no fresh pose
  std::size_t stale_cycles_ = 0;

  std::vector<Eigen::Vector2d> scan_;
  double scan_stamp_ = -1.0;  ///< < 0: no scan yet
  std::vector<Eigen::Vector2d> moving_;
  double moving_stamp_ = -1.0;
  bool cautious_ = false;  ///< the speed is capped for a moving obstacle near
  VelocityCommand measured_;
  double measured_stamp_ = -1.0;
  VelocityCommand last_published_;
  double last_cycle_ = -1.0;
  double last_direction_ = 1.0;  ///< sign of the last non-zero linear command of the law

  // The ladder.
  Rung rung_ = Rung::kWait;
  double rung_since_ = 0.0;      ///< when the current rung (or the wait) began
  double unblocked_since_ = -1;  ///< driving freely since (resets the ladder after reset_after)
  double ladder_remaining_ = 0;  ///< the path left when the ladder began (progress resets it)
  Pose2 motion_start_;           ///< pose where a back-up or rotation began
  double motion_turned_ = 0.0;   ///< rad turned so far in a rotation
  double motion_last_yaw_ = 0.0;
  std::vector<Eigen::Vector2d> trail_;  ///< recent positions driven (map frame), oldest first
};

}  // namespace sparse_nav::core::control
