// Spreading a correction over the next publishes (correction_smoother.hpp).

#include "sparse_nav/core/slam/backend/correction_smoother.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sparse_nav::core {

CorrectionSmoother::CorrectionSmoother(double max_step_xy, double max_step_yaw)
    : max_step_xy_(max_step_xy), max_step_yaw_(max_step_yaw) {
  if (!(max_step_xy > 0.0) || !(max_step_yaw > 0.0))
    throw std::invalid_argument("max_correction_step: both steps must be > 0");
}

void CorrectionSmoother::correct(const Pose2& correction, const Pose2& base) {
  if (!correction.isFinite() || !base.isFinite()) return;
  // Displayed before: base * offset_. After: (correction * base) * offset' shows the same.
  offset_ = (correction * base).inverse() * (base * offset_);
  pending_ = true;
}

Pose2 CorrectionSmoother::publish(const Pose2& base) {
  if (!pending_) return base;
  const double d = std::hypot(offset_.x, offset_.y);
  const double a = std::abs(offset_.yaw);
  if (d <= max_step_xy_ && a <= max_step_yaw_) {
    offset_ = Pose2();
    pending_ = false;
    return base;
  }
  // One step of both parts at once (the larger share decides), so the robot's displayed pose
  // moves along a straight line in (x, y, yaw) towards the estimate.
  const double share =
      std::min({1.0, d > 0.0 ? max_step_xy_ / d : 1.0, a > 0.0 ? max_step_yaw_ / a : 1.0});
  const double keep = 1.0 - share;
  offset_ = Pose2(offset_.x * keep, offset_.y * keep, offset_.yaw * keep);
  return base * offset_;
}

}  // namespace sparse_nav::core
