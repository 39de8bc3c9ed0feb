#include "sparse_nav/core/control/goal_supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sparse_nav::core::control {

namespace {
bool nonNegative(double x) { return std::isfinite(x) && x >= 0.0; }
bool positive(double x) { return std::isfinite(x) && x > 0.0; }
}  // namespace

std::string SafetyConfig::validate() const {
  if (!positive(robot_radius)) return "robot_radius must be > 0";
  if (!nonNegative(footprint_margin)) return "footprint_margin must be >= 0";
  if (!nonNegative(stop_margin)) return "stop_margin must be >= 0";
  if (!positive(max_deceleration)) return "max_deceleration must be > 0";
  if (!nonNegative(min_check_distance)) return "min_check_distance must be >= 0";
  return "";
}

bool obstacleAhead(const std::vector<Eigen::Vector2d>& points, double v, const SafetyConfig& c,
                   Eigen::Vector2d* hit) {
  const double half_width = c.robot_radius + c.footprint_margin;
  if (!std::isfinite(v)) v = 0.0;
  const double braking = v * v / (2.0 * c.max_deceleration) + c.stop_margin;
  const double reach = c.robot_radius + std::max(c.min_check_distance, braking);
  const bool turning_in_place = std::abs(v) < 1e-3;
  for (const Eigen::Vector2d& p : points) {
    if (!p.allFinite()) continue;
    const double along = v > 0.0 ? p.x() : -p.x();
    const bool inside =
        p.norm() < half_width ||  // inside the footprint (plus margin)
        (!turning_in_place && along > 0.0 && along < reach && std::abs(p.y()) < half_width);
    if (inside) {
      if (hit) *hit = p;
      return true;
    }
  }
  return false;
}

namespace {
/// Parameter in [0, 1] of the point of segment a-b nearest to p.
double segmentParameter(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  return l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
}
double segmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b) {
  return (a + segmentParameter(p, a, b) * (b - a) - p).norm();
}
/// Where the robot is on a path of >= 2 points: the nearest segment and the point on it.
struct PathProjection {
  std::size_t segment = 0;
  double t = 0.0;
  double distance = 0.0;
  Eigen::Vector2d point = Eigen::Vector2d::Zero();
};
PathProjection projectOnPath(const std::vector<Eigen::Vector2d>& path, const Eigen::Vector2d& p) {
  PathProjection best;
  best.distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double t = segmentParameter(p, path[i], path[i + 1]);
    const Eigen::Vector2d q = path[i] + t * (path[i + 1] - path[i]);
    const double d = (q - p).norm();
    if (d < best.distance) best = {i, t, d, q};
  }
  return best;
}
}  // namespace

bool obstacleOnPath(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& robot,
                    const std::vector<Eigen::Vector2d>& path, double length, double half_width,
                    Eigen::Vector2d* hit) {
  if (path.empty() || !robot.allFinite()) return false;
  // The stretch to check: robot -> its projection on the path, then along the path.
  const PathProjection proj = projectOnPath(path, robot);
  const std::size_t nearest = proj.segment;
  std::vector<Eigen::Vector2d> stretch{robot};
  if (path.size() == 1) {
    stretch.push_back(path[0]);
  } else {
    stretch.push_back(proj.point);
    double left = length;
    Eigen::Vector2d from = stretch.back();
    for (std::size_t i = nearest + 1; i < path.size() && left > 0.0; ++i) {
      const double d = (path[i] - from).norm();
      if (d >= left) {
        stretch.emplace_back(from + (path[i] - from) * (left / d));
        break;
      }
      stretch.push_back(path[i]);
      left -= d;
      from = path[i];
    }
  }
  // Only returns ahead of the robot count: a robot that stopped next to a wall (or was pushed
  // there) must be free to drive away from it.
  // "Ahead" is the direction of the path where the robot is on it.
  const Eigen::Vector2d ahead = path.size() == 1
                                    ? Eigen::Vector2d(path[0] - robot)
                                    : Eigen::Vector2d(path[nearest + 1] - path[nearest]);
  // A robot off its path drives back to it first: that way is ahead too.
  const Eigen::Vector2d back = stretch[1] - robot;
  const bool off_path = back.norm() > 0.05;
  if (ahead.squaredNorm() < 1e-12 && !off_path) return false;
  for (const Eigen::Vector2d& p : points) {
    if (!p.allFinite()) continue;
    const Eigen::Vector2d d = p - robot;
    if (!(d.dot(ahead) > 0.0 || (off_path && d.dot(back) > 0.0))) continue;
    for (std::size_t i = 0; i + 1 < stretch.size(); ++i)
      if (segmentDistance(p, stretch[i], stretch[i + 1]) < half_width) {
        if (hit) *hit = p;
        return true;
      }
  }
  return false;
}

double remainingPathLength(const std::vector<Eigen::Vector2d>& path, const Eigen::Vector2d& robot) {
  if (path.empty()) return 0.0;
  if (path.size() == 1) return (path[0] - robot).norm();
  const PathProjection proj = projectOnPath(path, robot);
  double length = proj.distance + (path[proj.segment + 1] - proj.point).norm();
  for (std::size_t i = proj.segment + 1; i + 1 < path.size(); ++i)
    length += (path[i + 1] - path[i]).norm();
  return length;
}

std::string SupervisorConfig::validate() const {
  if (!nonNegative(progress_timeout)) return "progress_timeout must be >= 0 (0: never)";
  if (!positive(progress_epsilon)) return "progress_epsilon must be > 0";
  if (!nonNegative(yaw_weight)) return "yaw_weight must be >= 0";
  if (!positive(blocked_timeout)) return "blocked_timeout must be > 0";
  if (!positive(replan_period)) return "replan_period must be > 0";
  return "";
}

const char* toString(SupervisorVerdict v) {
  switch (v) {
    case SupervisorVerdict::kContinue:
      return "continue";
    case SupervisorVerdict::kReplan:
      return "replan";
    case SupervisorVerdict::kAbortNoProgress:
      return "no_progress";
    case SupervisorVerdict::kAbortBlocked:
      return "blocked";
  }
  return "unknown";
}

GoalSupervisor::GoalSupervisor(const SupervisorConfig& config) : config_(config) {
  if (const std::string e = config_.validate(); !e.empty()) throw std::invalid_argument(e);
}

void GoalSupervisor::start(double now) {
  best_ = std::numeric_limits<double>::infinity();
  last_progress_time_ = now;
  blocked_since_ = -1.0;
  last_replan_ = now;
  last_now_ = now;
  started_ = true;
}

void GoalSupervisor::newPath(double now) {
  if (!started_) return;
  best_ = std::numeric_limits<double>::infinity();
  last_progress_time_ = std::max(now, last_now_);
}

SupervisorVerdict GoalSupervisor::update(double now, double distance, double yaw_error,
                                         bool blocked) {
  if (!started_ || now < last_now_) start(now);
  last_now_ = now;
  const double measure = distance + config_.yaw_weight * std::abs(yaw_error);
  if (std::isfinite(measure) && measure < best_ - config_.progress_epsilon) {
    best_ = measure;
    last_progress_time_ = now;
  }
  if (blocked) {
    if (blocked_since_ < 0.0) {
      blocked_since_ = now;
      last_replan_ = now;
      return SupervisorVerdict::kReplan;  // ask for a way around at once
    }
    if (now - blocked_since_ >= config_.blocked_timeout) return SupervisorVerdict::kAbortBlocked;
    if (now - last_replan_ >= config_.replan_period) {
      last_replan_ = now;
      return SupervisorVerdict::kReplan;
    }
    // Standing still while blocked is not "no progress": the blocked clock decides.
    last_progress_time_ = now;
    return SupervisorVerdict::kContinue;
  }
  blocked_since_ = -1.0;
  if (config_.progress_timeout > 0.0 && now - last_progress_time_ >= config_.progress_timeout)
    return SupervisorVerdict::kAbortNoProgress;
  return SupervisorVerdict::kContinue;
}

}  // namespace sparse_nav::core::control
