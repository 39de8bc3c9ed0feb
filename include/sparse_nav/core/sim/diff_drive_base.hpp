#pragma once
// A simulated differential-drive base: executes (v, w) commands through its own velocity and
// acceleration limits (control::limitVelocity, as a motor controller ramps), integrates the
// unicycle model exactly along the arc, and stops at walls. Motion is cut into sub-steps of at
// most a quarter cell, each checked for a collision of the robot's disc, so the robot never
// tunnels through a one-cell wall; a blocked sub-step leaves the robot at the last free pose
// with zero velocity. A collision is counted once per contact (the first blocked step after the
// robot was clear of obstacles by more than two sub-steps); pushing on into the wall counts
// blocked steps, not new collisions.

#include <cstdint>
#include <memory>
#include <string>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/control/velocity_limiter.hpp"
#include "sparse_nav/core/sim/occupancy_world.hpp"

namespace sparse_nav::core::sim {

struct DiffDriveConfig {
  double robot_radius = 0.2;                                ///< m, disc footprint
  control::VelocityLimits limits{1.0, 0.5, 2.0, 1.5, 4.0};  ///< the base's own limits
  std::string validate() const;
};

class DiffDriveBase {
 public:
  /// Throws std::invalid_argument when the config or world is invalid or the start pose is not
  /// finite or collides.
  DiffDriveBase(const DiffDriveConfig& config, std::shared_ptr<const OccupancyWorld> world,
                const Pose2& start);
  DiffDriveBase(const DiffDriveBase&) = delete;
  DiffDriveBase& operator=(const DiffDriveBase&) = delete;

  /// Advances dt seconds with `command` (non-finite components count as 0). Returns true when
  /// the motion was blocked by an obstacle.
  bool step(const control::VelocityCommand& command, double dt);

  const Pose2& pose() const { return pose_; }
  /// The velocity the base executed in the last step (zero after a blocked step).
  const control::VelocityCommand& velocity() const { return velocity_; }
  std::uint64_t collisions() const { return collisions_; }
  std::uint64_t blockedSteps() const { return blocked_steps_; }
  bool inContact() const { return in_contact_; }
  const OccupancyWorld& world() const { return *world_; }
  /// Swaps in a changed world (e.g. with an obstacle added); refused (false, world kept) when it
  /// is invalid or the robot would overlap an obstacle in it where it stands.
  bool replaceWorld(std::shared_ptr<const OccupancyWorld> world);
  /// Puts the robot at `pose` at once (a kidnap: carried, the wheels do not turn); refused
  /// (false, nothing changes) when the pose is not finite or the robot would overlap an obstacle.
  bool teleport(const Pose2& pose);

 private:
  DiffDriveConfig config_;
  std::shared_ptr<const OccupancyWorld> world_;
  Pose2 pose_;
  control::VelocityCommand velocity_;
  std::uint64_t collisions_ = 0;
  std::uint64_t blocked_steps_ = 0;
  bool in_contact_ = false;
};

}  // namespace sparse_nav::core::sim
