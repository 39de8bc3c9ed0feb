#include "sparse_nav/core/control/velocity_limiter.hpp"

#include <algorithm>
#include <cmath>

namespace sparse_nav::core::control {

bool VelocityCommand::isFinite() const { return std::isfinite(v) && std::isfinite(w); }

std::string VelocityLimits::validate() const {
  auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (!positive(max_linear_velocity)) return "max_linear_velocity must be > 0";
  if (!std::isfinite(max_reverse_velocity) || max_reverse_velocity < 0.0)
    return "max_reverse_velocity must be >= 0";
  if (!positive(max_angular_velocity)) return "max_angular_velocity must be > 0";
  if (!positive(max_linear_acceleration)) return "max_linear_acceleration must be > 0";
  if (!positive(max_angular_acceleration)) return "max_angular_acceleration must be > 0";
  return "";
}

VelocityCommand scaleToVelocityLimits(const VelocityCommand& desired,
                                      const VelocityLimits& limits) {
  if (!desired.isFinite()) return {};
  double scale = 1.0;
  const double v_bound =
      desired.v >= 0.0 ? limits.max_linear_velocity : limits.max_reverse_velocity;
  if (std::abs(desired.v) > v_bound) scale = std::min(scale, v_bound / std::abs(desired.v));
  if (std::abs(desired.w) > limits.max_angular_velocity)
    scale = std::min(scale, limits.max_angular_velocity / std::abs(desired.w));
  VelocityCommand c{desired.v * scale, desired.w * scale};
  // Rounding of the product must not leave a component a hair above its bound.
  c.v = std::clamp(c.v, -limits.max_reverse_velocity, limits.max_linear_velocity);
  c.w = std::clamp(c.w, -limits.max_angular_velocity, limits.max_angular_velocity);
  return c;
}

VelocityCommand clampToVelocityBounds(const VelocityCommand& c, const VelocityLimits& limits) {
  if (!c.isFinite()) return {};
  return {std::clamp(c.v, -limits.max_reverse_velocity, limits.max_linear_velocity),
          std::clamp(c.w, -limits.max_angular_velocity, limits.max_angular_velocity)};
}

VelocityCommand limitVelocity(const VelocityCommand& desired, const VelocityCommand& previous,
                              double dt, const VelocityLimits& limits) {
  const VelocityCommand prev = clampToVelocityBounds(previous, limits);
  if (!std::isfinite(dt) || dt <= 0.0) return prev;
  const VelocityCommand target = scaleToVelocityLimits(desired, limits);
  const double dv = limits.max_linear_acceleration * dt;
  const double dw = limits.max_angular_acceleration * dt;
  VelocityCommand c{std::clamp(target.v, prev.v - dv, prev.v + dv),
                    std::clamp(target.w, prev.w - dw, prev.w + dw)};
  // Both the ramp and the bounds hold: prev is inside the bounds and target is inside them,
  // so the clamped value lies between the two.
  return c;
}

}  // namespace sparse_nav::core::control
