#include "sparse_nav/core/sim/diff_drive_base.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sparse_nav/core/control/unicycle.hpp"

namespace sparse_nav::core::sim {

std::string DiffDriveConfig::validate() const {
  if (!(std::isfinite(robot_radius) && robot_radius > 0.0)) return "robot_radius must be > 0";
  if (std::string e = limits.validate(); !e.empty()) return "limits." + e;
  return "";
}

DiffDriveBase::DiffDriveBase(const DiffDriveConfig& config,
                             std::shared_ptr<const OccupancyWorld> world, const Pose2& start)
    : config_(config), world_(std::move(world)), pose_(start) {
  if (std::string e = config_.validate(); !e.empty()) throw std::invalid_argument(e);
  if (!world_) throw std::invalid_argument("no world");
  if (std::string e = world_->validate(); !e.empty()) throw std::invalid_argument("world: " + e);
  if (!start.isFinite()) throw std::invalid_argument("start pose is not finite");
  if (world_->discCollides(start.x, start.y, config_.robot_radius))
    throw std::invalid_argument("start pose collides with an obstacle (robot_radius " +
                                std::to_string(config_.robot_radius) + " m)");
}

bool DiffDriveBase::teleport(const Pose2& pose) {
  if (!pose.isFinite() || world_->discCollides(pose.x, pose.y, config_.robot_radius)) return false;
  pose_ = pose;
  velocity_ = {};
  in_contact_ = false;
  return true;
}

bool DiffDriveBase::replaceWorld(std::shared_ptr<const OccupancyWorld> world) {
  if (!world || !world->validate().empty() ||
      world->discCollides(pose_.x, pose_.y, config_.robot_radius))
    return false;
  world_ = std::move(world);
  return true;
}

bool DiffDriveBase::step(const control::VelocityCommand& command, double dt) {
  if (!(std::isfinite(dt) && dt > 0.0)) return false;
  control::VelocityCommand target = command;
  if (!std::isfinite(target.v)) target.v = 0.0;
  if (!std::isfinite(target.w)) target.w = 0.0;
  const control::VelocityCommand executed =
      control::limitVelocity(target, velocity_, dt, config_.limits);
  const double max_substep = 0.25 * world_->resolution;
  const int n = std::max(1, static_cast<int>(std::ceil(std::abs(executed.v) * dt / max_substep)));
  const double h = dt / n;
  bool blocked = false;
  for (int i = 0; i < n; ++i) {
    const Pose2 next = control::integrateUnicycle(pose_, executed, h);
    if (world_->discCollides(next.x, next.y, config_.robot_radius)) {
      pose_.yaw = next.yaw;  // turning never moves a disc into a wall
      blocked = true;
      break;
    }
    pose_ = next;
  }
  if (blocked) {
    ++blocked_steps_;
    if (!in_contact_) ++collisions_;
    velocity_ = {};
    in_contact_ = true;
  } else {
    velocity_ = executed;
    // A blocked robot stops up to one sub-step short of the wall, so the next push may move it
    // a little before it is blocked again: the contact only ends once it is clear of the wall
    // by more than two sub-steps.
    if (in_contact_)
      in_contact_ =
          world_->discCollides(pose_.x, pose_.y, config_.robot_radius + 2.0 * max_substep);
  }
  return blocked;
}

}  // namespace sparse_nav::core::sim
