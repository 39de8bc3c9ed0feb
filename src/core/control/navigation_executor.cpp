#include "sparse_nav/core/control/navigation_executor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <utility>

namespace sparse_nav::core::control {

namespace {

constexpr double kTrailSpacing = 0.05;     ///< m between recorded trail positions
constexpr double kTrailLength = 3.0;       ///< m of trail kept
constexpr double kTrailTolerance = 0.10;   ///< m: a back-up point this near the trail is driven
constexpr double kBackUpTimeFactor = 3.0;  ///< a back-up gives up after 3x its nominal time
/// m of progress along the path since the ladder began that end it: the way was clear after all
/// (a person walked on), and a later block is a new one.
constexpr double kLadderProgress = 0.5;

std::string positive(const char* name, double v) {
  return std::isfinite(v) && v > 0.0 ? "" : std::string(name) + " must be > 0";
}
std::string nonNegative(const char* name, double v) {
  return std::isfinite(v) && v >= 0.0 ? "" : std::string(name) + " must be >= 0";
}

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), fmt, a, b, c);
  return buffer;
}

double distanceToPolyline(const std::vector<Eigen::Vector2d>& line, const Eigen::Vector2d& p) {
  if (line.empty()) return std::numeric_limits<double>::infinity();
  double best = (line.front() - p).norm();
  for (std::size_t i = 1; i < line.size(); ++i) {
    const Eigen::Vector2d d = line[i] - line[i - 1];
    const double len2 = d.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p - line[i - 1]).dot(d) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (line[i - 1] + t * d - p).norm());
  }
  return best;
}

}  // namespace

std::string RecoveryConfig::validate() const {
  for (const std::string& e : {nonNegative("recovery.wait_time", wait_time),
                               nonNegative("recovery.backup_distance", backup_distance),
                               positive("recovery.backup_speed", backup_speed),
                               nonNegative("recovery.rotate_angle", rotate_angle),
                               positive("recovery.rotate_speed", rotate_speed),
                               nonNegative("recovery.reset_after", reset_after)})
    if (!e.empty()) return e;
  return "";
}

std::string CautionConfig::validate() const {
  for (const std::string& e :
       {nonNegative("caution.distance", distance), positive("caution.max_speed", max_speed),
        positive("caution.timeout", timeout)})
    if (!e.empty()) return e;
  return "";
}

std::string NavigationExecutorConfig::validate() const {
  if (std::string e = controller.validate(); !e.empty()) return e;
  if (std::string e = safety.validate(); !e.empty()) return "safety." + e;
  if (std::string e = supervisor.validate(); !e.empty()) return "supervisor." + e;
  if (std::string e = recovery.validate(); !e.empty()) return e;
  if (std::string e = caution.validate(); !e.empty()) return e;
  for (const std::string& e :
       {positive("control_rate", control_rate), positive("pose_timeout", pose_timeout),
        nonNegative("scan_timeout", scan_timeout)})
    if (!e.empty()) return e;
  if (recovery.backup_speed > controller.limits.max_reverse_velocity)
    return "recovery.backup_speed must be <= limits.max_reverse_velocity";
  if (recovery.rotate_speed > controller.limits.max_angular_velocity)
    return "recovery.rotate_speed must be <= limits.max_angular_velocity";
  return "";
}

const char* toString(NavigationState s) {
  switch (s) {
    case NavigationState::kIdle:
      return "idle";
    case NavigationState::kWaitingForPlan:
      return "waiting for a plan";
    case NavigationState::kFollowing:
      return "following";
    case NavigationState::kBlocked:
      return "blocked";
    case NavigationState::kBackingUp:
      return "backing up";
    case NavigationState::kRotating:
      return "rotating";
    case NavigationState::kStale:
      return "stale pose";
  }
  return "?";
}

static const TwoStageControllerConfig& checked(const NavigationExecutorConfig& c) {
  if (const std::string e = c.validate(); !e.empty()) throw std::invalid_argument(e);
  return c.controller;
}

NavigationExecutor::NavigationExecutor(const NavigationExecutorConfig& config)
    : config_(config), controller_(checked(config)), supervisor_(config.supervisor) {
  // The control law slows down near the nearest laser return seen from the base.
  controller_.setClearanceFunction([this](const Eigen::Vector2d&) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& p : scan_) best = std::min(best, p.norm());
    return best;
  });
}

std::string NavigationExecutor::followPath(const std::vector<PathPoint>& path, const Pose2& goal,
                                           double now) {
  if (std::string refused = controller_.reset(path, goal); !refused.empty()) {
    // reset() left the law idle; the previous goal, if any, goes on from its path.
    if (active() && state_ != NavigationState::kWaitingForPlan) controller_.reset(path_, goal_);
    return refused;
  }
  goal_ = goal;
  setPath(path);
  state_ = NavigationState::kFollowing;
  rung_ = Rung::kWait;
  unblocked_since_ = now;
  supervisor_.start(now);
  status_ = "following the path";
  return "";
}

void NavigationExecutor::startGoal(const Pose2& goal, double now) {
  controller_.cancel();  // ramp down until the plan is there
  goal_ = goal;
  setPath({});
  state_ = NavigationState::kWaitingForPlan;
  plan_requested_ = false;
  rung_ = Rung::kWait;
  supervisor_.start(now);
  status_ = "waiting for a plan";
}

NavigationStep NavigationExecutor::planResult(const std::vector<PathPoint>& path,
                                              const std::string& error, double now) {
  NavigationStep out;
  if (state_ == NavigationState::kWaitingForPlan) {
    const std::string refused = error.empty() ? controller_.reset(path, goal_) : error;
    if (!refused.empty()) {
      out.outcome = NavigationOutcome::kAborted;
      out.outcome_text = refused;
      stopGoal();
      return out;
    }
    setPath(path);
    state_ = NavigationState::kFollowing;
    unblocked_since_ = now;
    setStatus("following the path", out);
    return out;
  }
  if (!active()) return out;
  if (path.empty()) {
    out.events.push_back({true, "replanning while blocked failed: " + error});
    return out;
  }
  // Followed when the corridor clears (the robot stands still while blocked), at once when the
  // robot drives already.
  setPath(path);
  if (state_ == NavigationState::kFollowing) controller_.reset(path_, goal_);
  supervisor_.newPath(now);  // a detour is progress along it
  char text[96];
  std::snprintf(text, sizeof(text), "replanned while blocked: %zu poses", path_.size());
  out.events.push_back({false, text});
  return out;
}

void NavigationExecutor::cancel() { stopGoal(); }

void NavigationExecutor::setPath(const std::vector<PathPoint>& path) {
  path_ = path;
  path_xy_.clear();
  path_xy_.reserve(path.size());
  for (const auto& p : path) path_xy_.emplace_back(p.x, p.y);
}

void NavigationExecutor::stopGoal() {
  controller_.cancel();
  state_ = NavigationState::kIdle;
  stale_ = false;
  setPath({});
  ramping_down_ = true;
  status_ = "idle";
}

void NavigationExecutor::updateScan(std::vector<Eigen::Vector2d> points, double stamp) {
  scan_ = std::move(points);
  scan_stamp_ = stamp;
}

void NavigationExecutor::updateMovingObstacles(std::vector<Eigen::Vector2d> points, double stamp) {
  moving_ = std::move(points);
  moving_stamp_ = stamp;
}

void NavigationExecutor::applyCaution(const Pose2& pose, double now, VelocityCommand& command,
                                      NavigationStep& out) {
  const CautionConfig& c = config_.caution;
  bool near = false;
  if (c.distance > 0.0 && moving_stamp_ >= 0.0 && now - moving_stamp_ <= c.timeout)
    for (const auto& p : moving_)
      near = near || (p - pose.translation()).squaredNorm() <= c.distance * c.distance;
  if (near != cautious_) {
    cautious_ = near;
    out.events.push_back({false, near ? format("a moving obstacle within %.1f m: at most %.2f m/s",
                                               c.distance, c.max_speed)
                                      : "no moving obstacle near: full speed"});
  }
  if (near && std::abs(command.v) > c.max_speed) {
    const double scale = c.max_speed / std::abs(command.v);  // keeps the curvature w / v
    command.v *= scale;
    command.w *= scale;
  }
}

void NavigationExecutor::updateVelocity(const VelocityCommand& v, double stamp) {
  if (!v.isFinite() || !std::isfinite(stamp)) return;
  measured_ = v;
  measured_stamp_ = stamp;
}

void NavigationExecutor::setStatus(const std::string& text, NavigationStep& out) {
  if (text == status_) return;
  status_ = text;
  out.status_changed = true;
}

NavigationState NavigationExecutor::state() const {
  return stale_ && active() ? NavigationState::kStale : state_;
}

NavigationStep NavigationExecutor::step(double now, const std::optional<Pose2>& pose,
                                        double pose_stamp) {
  NavigationStep out;
  const std::string status_before = status_;
  if (!active() && !ramping_down_) {
    last_cycle_ = now;  // idle and stopped: publish nothing (teleop may drive)
    return out;
  }
  const double nominal = 1.0 / config_.control_rate;
  double dt = last_cycle_ < 0.0 ? nominal : now - last_cycle_;
  if (!(dt > 0.0) || dt > 1.0) dt = nominal;  // the clock jumped
  last_cycle_ = now;
  out.publish = true;
  VelocityCommand command{0.0, 0.0};
  if (state_ == NavigationState::kWaitingForPlan) {
    out.request_plan = !plan_requested_;
    plan_requested_ = true;
  } else if (active()) {
    const bool stale = !pose || !pose->isFinite() || !std::isfinite(pose_stamp) ||
                       now - pose_stamp > config_.pose_timeout;
    if (stale != stale_) {
      stale_ = stale;
      out.events.push_back(stale ? NavigationEvent{true, "stale or missing pose: stopping"}
                                 : NavigationEvent{false, "the pose is back: going on"});
    }
    if (stale) {
      // Ramp down (the limiter below), keeping the goal for when the pose is back.
      ++stale_cycles_;
      setStatus("stale pose: stopped", out);
    } else {
      recordTrail(*pose);
      if (state_ == NavigationState::kBackingUp || state_ == NavigationState::kRotating)
        command = recoveryMotion(*pose, now, out);
      else
        followOrBlock(*pose, now, dt, out, command);
    }
  }
  // Limited once more against what was really sent: after a stale pose, a block or a
  // recovery motion the law's own last command may differ from it.
  command = limitVelocity(command, last_published_, dt, config_.controller.limits);
  last_published_ = command;
  if (!active() && command.v == 0.0 && command.w == 0.0) ramping_down_ = false;
  out.command = command;
  out.status_changed = out.status_changed || status_ != status_before;
  return out;
}

bool NavigationExecutor::obstacleInCorridor(const Pose2& pose, double v_check,
                                            Eigen::Vector2d* hit) const {
  if (path_.size() < 2) return obstacleAhead(scan_, v_check, config_.safety, hit);
  // Along the path (see obstacleOnPath): returns in map coordinates.
  std::vector<Eigen::Vector2d> in_map;
  in_map.reserve(scan_.size());
  for (const auto& p : scan_) in_map.push_back(pose.transform(p));
  const SafetyConfig& s = config_.safety;
  const double length =
      v_check * v_check / (2.0 * s.max_deceleration) + s.stop_margin + s.robot_radius;
  const bool obstacle = obstacleOnPath(in_map, pose.translation(), path_xy_, length,
                                       s.robot_radius + s.footprint_margin, hit);
  if (obstacle && hit) *hit = pose.inverse().transform(*hit);
  return obstacle;
}

void NavigationExecutor::followOrBlock(const Pose2& pose, double now, double dt,
                                       NavigationStep& out, VelocityCommand& command) {
  const bool was_blocked = state_ == NavigationState::kBlocked;
  // Hysteresis: a blocked robot stands still, and at v = 0 only the footprint would be
  // checked; it resumes only when the corridor for its cruise speed is clear.
  const double last_v = controller_.lastCommand().v;
  if (last_v != 0.0) last_direction_ = last_v > 0.0 ? 1.0 : -1.0;
  const double v_check =
      was_blocked ? last_direction_ * config_.controller.follower.desired_linear_velocity : last_v;
  Eigen::Vector2d hit(0.0, 0.0);
  const bool obstacle = config_.use_scan && obstacleInCorridor(pose, v_check, &hit);
  const bool scan_stale = config_.use_scan && config_.scan_timeout > 0.0 &&
                          (scan_stamp_ < 0.0 || now - scan_stamp_ > config_.scan_timeout);
  const bool blocked_now = obstacle || scan_stale;
  if (blocked_now && !was_blocked) {
    out.events.push_back(
        {true, obstacle ? format("obstacle in the braking corridor at (%.2f, %.2f) m in the base "
                                 "frame (v %.2f m/s): stopping",
                                 hit.x(), hit.y(), v_check)
                        : "no scan for scan_timeout: stopping"});
    controller_.cancel();  // the law ramps to zero within the limits
    state_ = NavigationState::kBlocked;
    rung_since_ = now;
    if (rung_ == Rung::kWait) ladder_remaining_ = remaining(pose);
    setStatus(rung_ == Rung::kWait ? "blocked: waiting (replanning)"
                                   : "blocked again: waiting before the next recovery",
              out);
  } else if (!blocked_now && was_blocked) {
    out.events.push_back({false, "the way is clear again: resuming"});
    controller_.reset(path_, goal_);
    state_ = NavigationState::kFollowing;
    unblocked_since_ = now;
    setStatus("following the path", out);
  }
  if (state_ == NavigationState::kFollowing && rung_ != Rung::kWait &&
      (now - unblocked_since_ >= config_.recovery.reset_after ||
       remaining(pose) < ladder_remaining_ - kLadderProgress)) {
    rung_ = Rung::kWait;  // driving freely again: a later block starts the ladder anew
    out.events.push_back({false, "recovery finished: driving freely again"});
  }

  const bool fresh_odom = measured_stamp_ >= 0.0 && now - measured_stamp_ < config_.pose_timeout;
  const VelocityCommand velocity = fresh_odom ? measured_ : controller_.lastCommand();
  const ControllerOutput law = controller_.compute(pose, velocity, dt);
  command = law.command;
  applyCaution(pose, now, command, out);
  if (law.status == ControllerStatus::kSucceeded) {
    out.outcome = NavigationOutcome::kSucceeded;
    out.outcome_text = "goal reached";
    stopGoal();
    return;
  }
  // While the ladder is in use the robot counts as blocked even when a back-up let it drive
  // again towards the same obstacle: the blocked clock, not "no progress", ends such a goal.
  const bool blocked = state_ == NavigationState::kBlocked || rung_ != Rung::kWait;
  const SupervisorVerdict verdict =
      supervisor_.update(now, remaining(pose), normalizeAngle(goal_.yaw - pose.yaw), blocked);
  if (verdict == SupervisorVerdict::kAbortNoProgress) {
    out.outcome = NavigationOutcome::kAborted;
    out.outcome_text = "no progress towards the goal for progress_timeout";
    stopGoal();
    return;
  }
  if (state_ != NavigationState::kBlocked) return;
  if (verdict == SupervisorVerdict::kReplan) out.request_plan = true;
  const bool timed_out = verdict == SupervisorVerdict::kAbortBlocked;
  if (rung_ != Rung::kExhausted) {
    // Each behaviour, and the replan that follows it, gets wait_time to act, also once
    // blocked_timeout has passed: rushing the rest of the ladder in three control cycles
    // aborted goals 0.1 s after a replan had found a way (the soak, bench/RESULTS.md session 16).
    if (now - rung_since_ < config_.recovery.wait_time) return;
    nextRung(pose, now, out);
    return;
  }
  if (timed_out) {
    out.outcome = NavigationOutcome::kAborted;
    out.outcome_text =
        "blocked: an obstacle stayed in the way for blocked_timeout (recoveries tried: wait, "
        "back up, rotate, clear live obstacles, replan)";
    stopGoal();
  }
}

double NavigationExecutor::remaining(const Pose2& pose) const {
  if (path_.empty()) return std::hypot(goal_.x - pose.x, goal_.y - pose.y);
  return remainingPathLength(path_xy_, pose.translation());
}

bool NavigationExecutor::nextRung(const Pose2& pose, double now, NavigationStep& out) {
  const RecoveryConfig& r = config_.recovery;
  rung_since_ = now;
  while (rung_ != Rung::kExhausted) {
    rung_ = static_cast<Rung>(static_cast<int>(rung_) + 1);
    switch (rung_) {
      case Rung::kBackUp:
        if (r.backup_distance <= 0.0) break;
        if (!backUpIsSafe(pose, r.backup_distance)) {
          out.events.push_back(
              {false,
               "recovery: not backing up (the way back is not the trail just driven, or "
               "a laser return is behind the robot)"});
          break;
        }
        state_ = NavigationState::kBackingUp;
        motion_start_ = pose;
        out.events.push_back({false, format("recovery: backing up %.2f m", r.backup_distance)});
        setStatus(format("recovery: backing up %.2f m", r.backup_distance), out);
        return true;
      case Rung::kRotate:
        if (r.rotate_angle <= 0.0) break;
        if (!footprintClear()) {
          out.events.push_back({false, "recovery: not rotating (a return inside the footprint)"});
          break;
        }
        state_ = NavigationState::kRotating;
        motion_turned_ = 0.0;
        motion_last_yaw_ = pose.yaw;
        out.events.push_back({false, format("recovery: rotating %.0f deg in place to re-see",
                                            r.rotate_angle * 180.0 / M_PI)});
        setStatus(format("recovery: rotating %.0f deg in place", r.rotate_angle * 180.0 / M_PI),
                  out);
        return true;
      case Rung::kClear:
        if (!r.clear_obstacles) break;
        out.clear_obstacles = true;
        out.request_plan = true;
        out.events.push_back(
            {false, "recovery: clearing the planner's live obstacles, replanning"});
        setStatus("recovery: cleared live obstacles, replanning", out);
        return true;
      case Rung::kReplan:
        out.request_plan = true;
        out.events.push_back({false, "recovery: replanning once more"});
        setStatus("recovery: replanning", out);
        return true;
      case Rung::kWait:
      case Rung::kExhausted:
        break;
    }
  }
  setStatus("blocked: recoveries used up, waiting for blocked_timeout", out);
  return false;
}

bool NavigationExecutor::backUpIsSafe(const Pose2& pose, double distance) const {
  // The corridor behind: robot_radius wide each side, distance + stop_margin long.
  const SafetyConfig& s = config_.safety;
  const double half_width = s.robot_radius + s.footprint_margin;
  for (const auto& p : scan_)
    if (p.x() < 0.0 && p.x() > -(s.robot_radius + distance + s.stop_margin) &&
        std::abs(p.y()) < half_width)
      return false;
  // Only where the robot has just been: known free even for a laser that does not see behind.
  const Eigen::Vector2d back(std::cos(pose.yaw), std::sin(pose.yaw));
  for (double d = kTrailSpacing; d <= distance + 1e-9; d += kTrailSpacing)
    if (distanceToPolyline(trail_, pose.translation() - d * back) > kTrailTolerance) return false;
  return true;
}

bool NavigationExecutor::footprintClear() const {
  const double r = config_.safety.robot_radius + config_.safety.footprint_margin;
  for (const auto& p : scan_)
    if (p.norm() < r) return false;
  return true;
}

void NavigationExecutor::recordTrail(const Pose2& pose) {
  if (state_ == NavigationState::kBackingUp) return;  // the trail is where it came from
  const Eigen::Vector2d p = pose.translation();
  if (!trail_.empty() && (trail_.back() - p).norm() < kTrailSpacing) return;
  trail_.push_back(p);
  const std::size_t keep = static_cast<std::size_t>(kTrailLength / kTrailSpacing);
  if (trail_.size() > keep) trail_.erase(trail_.begin(), trail_.end() - keep);
}

VelocityCommand NavigationExecutor::recoveryMotion(const Pose2& pose, double now,
                                                   NavigationStep& out) {
  const RecoveryConfig& r = config_.recovery;
  // The blocked clock keeps running (see followOrBlock).
  supervisor_.update(now, remaining(pose), normalizeAngle(goal_.yaw - pose.yaw), true);
  bool done = false;
  VelocityCommand command{0.0, 0.0};
  if (state_ == NavigationState::kBackingUp) {
    const double backed = (pose.translation() - motion_start_.translation()).norm();
    const double stop_distance =
        r.backup_speed * r.backup_speed / (2.0 * config_.controller.limits.max_linear_acceleration);
    const bool timeout =
        now - rung_since_ > kBackUpTimeFactor * r.backup_distance / r.backup_speed + 1.0;
    if (backed + stop_distance >= r.backup_distance || timeout) {
      done = true;
    } else if (!backUpIsSafe(pose, std::max(kTrailSpacing, r.backup_distance - backed))) {
      out.events.push_back({true, "recovery: back-up stopped (a return behind the robot)"});
      done = true;
    } else {
      command = {-r.backup_speed, 0.0};
    }
  } else {
    motion_turned_ += std::abs(normalizeAngle(pose.yaw - motion_last_yaw_));
    motion_last_yaw_ = pose.yaw;
    const double stop_angle = r.rotate_speed * r.rotate_speed /
                              (2.0 * config_.controller.limits.max_angular_acceleration);
    const bool timeout = now - rung_since_ > 3.0 * r.rotate_angle / r.rotate_speed + 1.0;
    if (motion_turned_ + stop_angle >= r.rotate_angle || timeout)
      done = true;
    else if (!footprintClear()) {
      out.events.push_back({true, "recovery: rotation stopped (a return inside the footprint)"});
      done = true;
    } else {
      command = {0.0, r.rotate_speed};
    }
  }
  if (done) {
    // Back to blocked: replan from here; it resumes at once when the corridor is clear.
    state_ = NavigationState::kBlocked;
    rung_since_ = now;
    out.request_plan = true;
    setStatus("blocked: replanning after a recovery", out);
  }
  return command;
}

}  // namespace sparse_nav::core::control
