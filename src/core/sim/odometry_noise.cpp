#include "sparse_nav/core/sim/odometry_noise.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sparse_nav::core::sim {

std::string OdometryNoiseConfig::validate() const {
  const double a[] = {alpha1, alpha2, alpha3, alpha4};
  for (int i = 0; i < 4; ++i)
    if (!(std::isfinite(a[i]) && a[i] >= 0.0))
      return "alpha" + std::to_string(i + 1) + " must be >= 0";
  return "";
}

OdometryNoise::OdometryNoise(const OdometryNoiseConfig& config, std::uint64_t seed)
    : config_(config), rng_(seed), normal_(0.0, 1.0) {
  if (std::string e = config_.validate(); !e.empty()) throw std::invalid_argument(e);
}

Pose2 OdometryNoise::apply(const Pose2& odom, const Pose2& inc) {
  const double trans = std::hypot(inc.x, inc.y);
  const double rot1 = trans > 1e-9 ? std::atan2(inc.y, inc.x) : 0.0;
  const double rot2 = normalizeAngle(inc.yaw - rot1);
  // Backward motion: the variance uses the angle to the nearer of forward and backward.
  auto folded = [](double a) { return std::min(std::abs(a), std::abs(M_PI - std::abs(a))); };
  const double r1 = folded(rot1), r2 = folded(rot2);
  const auto& c = config_;
  const double n1 = normal_(rng_), n2 = normal_(rng_), n3 = normal_(rng_);
  const double rot1_hat = rot1 + n1 * std::sqrt(c.alpha1 * r1 * r1 + c.alpha2 * trans * trans);
  const double trans_hat =
      trans + n2 * std::sqrt(c.alpha3 * trans * trans + c.alpha4 * (r1 * r1 + r2 * r2));
  const double rot2_hat = rot2 + n3 * std::sqrt(c.alpha1 * r2 * r2 + c.alpha2 * trans * trans);
  const Pose2 noisy(trans_hat * std::cos(rot1_hat), trans_hat * std::sin(rot1_hat),
                    rot1_hat + rot2_hat);
  return odom * noisy;
}

}  // namespace sparse_nav::core::sim
