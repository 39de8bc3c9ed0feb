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
    const bool inside = p.norm() < half_width ||  // inside the footprint (plus margin)
                        (!turning_in_place && along > 0.0 && along < reach &&
                         std::abs(p.y()) < half_width);
    if (inside) {
      if (hit) *hit = p;
      return true;
    }
  }
  return false;
}

namespace {
double segmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}
}  // namespace

bool obstacleOnPath(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& robot,
                    const std::vector<Eigen::Vector2d>& path, double length, double half_width,
                    Eigen::Vector2d* hit) {
  if (path.empty() || !robot.allFinite()) return false;
  // The nearest path vertex or segment point ahead of which the robot drives.
  std::size_t nearest = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double d = segmentDistance(robot, path[i], path[i + 1]);
    if (d < best) {
      best = d;
      nearest = i;
    }
  }
  // The stretch to check: robot -> projection on segment `nearest`, then along the path.
  std::vector<Eigen::Vector2d> stretch{robot};
  if (path.size() == 1) {
    stretch.push_back(path[0]);
  } else {
    const Eigen::Vector2d a = path[nearest], b = path[nearest + 1];
    const Eigen::Vector2d ab = b - a;
    const double l2 = ab.squaredNorm();
    const double t = l2 > 0.0 ? std::clamp((robot - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
    stretch.push_back(a + t * ab);
    double left = length;
    Eigen::Vector2d from = stretch.back();
    for (std::size_t i = nearest + 1; i < path.size() && left > 0.0; ++i) {
      const double d = (path[i] - from).norm();
      if (d >= left) {
        stretch.push_back(from + (path[i] - from) * (left / d));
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
  const Eigen::Vector2d ahead =
      path.size() == 1 ? Eigen::Vector2d(path[0] - robot) : Eigen::Vector2d(path[nearest + 1] - path[nearest]);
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
  std::size_t nearest = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double d = segmentDistance(robot, path[i], path[i + 1]);
    if (d < best) {
      best = d;
      nearest = i;
    }
  }
  const Eigen::Vector2d a = path[nearest], ab = path[nearest + 1] - path[nearest];
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((robot - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  double length = best + (1.0 - t) * std::sqrt(l2);
  for (std::size_t i = nearest + 1; i + 1 < path.size(); ++i) length += (path[i + 1] - path[i]).norm();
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
