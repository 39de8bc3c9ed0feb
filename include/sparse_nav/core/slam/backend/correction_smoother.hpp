#pragma once
// Spreads a back-end correction of the map frame over the next publishes, so that map->odom
// (and with it map->base_link) moves by at most max_step_xy / max_step_yaw per publish instead
// of jumping: a controller that follows a path in the map frame sees the robot move, not teleport.
//
// A correction moves the estimated base pose B to C * B (C in the map frame). The displayed pose
// is B * D, D an offset in the base frame: right after the correction, D makes the displayed
// pose the one shown before it; each publish shrinks D by at most one step, until it is gone.
// Between corrections D is the identity and the displayed pose is the estimate, untouched.

#include "sparse_nav/core/common/pose2.hpp"

namespace sparse_nav::core {

class CorrectionSmoother {
 public:
  /// max_step_xy (m) and max_step_yaw (rad) > 0, else std::invalid_argument.
  CorrectionSmoother(double max_step_xy, double max_step_yaw);
  /// The estimate of the base moved from `base` to correction * base (what was displayed stays
  /// displayed, at first).
  void correct(const Pose2& correction, const Pose2& base);
  /// The pose to publish for the estimate `base`; takes one step of the remaining offset.
  Pose2 publish(const Pose2& base);
  /// The remaining offset (base frame) and whether one is left.
  const Pose2& offset() const { return offset_; }
  bool pending() const { return pending_; }

 private:
  double max_step_xy_, max_step_yaw_;
  Pose2 offset_;
  bool pending_ = false;
};

}  // namespace sparse_nav::core
