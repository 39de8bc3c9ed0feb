#pragma once
// What the controller nodelet decides around the control law, as plain functions and a small
// state object so it is tested without ROS:
//  - obstacleAhead(): the laser's safety check. The robot stops when a return lies in the
//    corridor it will sweep while braking: the footprint width (2 * (robot_radius + margin))
//    and, ahead in the direction of travel, robot_radius + the braking distance
//    v^2 / (2 a_max) + stop_margin. Turning in place (|v| tiny) checks only the footprint disc.
//  - GoalSupervisor: aborts a goal that makes no progress for progress_timeout (progress =
//    the distance to the goal plus yaw_weight * |yaw error| falling by progress_epsilon), or
//    that stays blocked for blocked_timeout; says when to ask the planner for a new plan while
//    blocked (every replan_period).

#include <Eigen/Core>
#include <string>
#include <vector>

namespace sparse_nav::core::control {

struct SafetyConfig {
  double robot_radius = 0.25;        ///< m
  double footprint_margin = 0.0;     ///< m added to the radius sideways and ahead
  double stop_margin = 0.10;         ///< m added to the braking distance
  double max_deceleration = 0.8;     ///< m/s^2, as the velocity limits' linear acceleration
  double min_check_distance = 0.10;  ///< m: the corridor ahead is at least this long
  std::string validate() const;
};

/// True when one of `points` (base frame: x forward, y left; m) lies in the braking corridor for
/// linear velocity `v` (m/s; negative = backwards). `hit`, when given, receives the first such
/// point (for the log).
bool obstacleAhead(const std::vector<Eigen::Vector2d>& points, double v, const SafetyConfig& c,
                   Eigen::Vector2d* hit = nullptr);

/// True when one of `points` (map frame) lies within `half_width` of the stretch of `path` the
/// robot will drive while braking: from the robot's position to its nearest path point, then
/// `length` metres along the path, and ahead of the robot (a robot stopped beside a wall can
/// leave it). The planner keeps the path at least robot_radius +
/// safety_margin from every map point, so a return this close to it is something new in the way
/// (a person, a chair); door frames beside a path that turns through a door are not, as they
/// would be for a straight corridor ahead of a robot that is still turning.
bool obstacleOnPath(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& robot,
                    const std::vector<Eigen::Vector2d>& path, double length, double half_width,
                    Eigen::Vector2d* hit = nullptr);

/// The length still to drive: robot -> its nearest point on `path` -> along the path to its end
/// (the supervisor's progress measure: a path that first leads away from the goal, around a
/// wall, still makes progress). The straight distance to the last point without a path.
double remainingPathLength(const std::vector<Eigen::Vector2d>& path, const Eigen::Vector2d& robot);

struct SupervisorConfig {
  double progress_timeout = 20.0;  ///< s without progress -> abort (0: never)
  double progress_epsilon = 0.05;  ///< m (of the progress measure) that count as progress
  double yaw_weight = 0.5;         ///< m per rad in the progress measure
  double blocked_timeout = 10.0;   ///< s blocked -> abort
  double replan_period = 1.0;      ///< s between replans while blocked
  std::string validate() const;
};

enum class SupervisorVerdict { kContinue, kReplan, kAbortNoProgress, kAbortBlocked };
const char* toString(SupervisorVerdict v);

class GoalSupervisor {
 public:
  explicit GoalSupervisor(const SupervisorConfig& config);  ///< throws std::invalid_argument
  /// A new goal starts at time `now` (s).
  void start(double now);
  /// One cycle: the distance and yaw error to the goal and whether the safety check stops the
  /// robot. Time must not go backwards (a smaller `now` restarts the clocks).
  SupervisorVerdict update(double now, double distance, double yaw_error, bool blocked);
  /// The robot follows a new path from `now` (a replan round an obstacle): progress is measured
  /// along it from here, so a detour longer than what was left of the old path is not "no
  /// progress". The blocked clock is left alone: a replan does not clear the way.
  void newPath(double now);
  double blockedSince() const { return blocked_since_; }

 private:
  SupervisorConfig config_;
  double best_ = 0.0;
  double last_progress_time_ = 0.0;
  double blocked_since_ = -1.0;  ///< < 0: not blocked
  double last_replan_ = 0.0;
  double last_now_ = 0.0;
  bool started_ = false;
};

}  // namespace sparse_nav::core::control
