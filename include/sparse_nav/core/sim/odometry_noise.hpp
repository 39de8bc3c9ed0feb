#pragma once
// Simulated wheel odometry: each true motion increment is corrupted with the odometry motion
// model of Thrun, Burgard, Fox, "Probabilistic Robotics" §5.4 (Table 5.6, used here forwards:
// it generates the odometry reading from the true motion) and added to the odometry pose, so
// the odometry drifts like a real one. The increment (in the previous base frame) is split into
// rot1 = atan2(dy, dx), trans = |(dx, dy)|, rot2 = dyaw - rot1 and
//   rot1'  = rot1  + N(0, alpha1 rot1^2 + alpha2 trans^2)
//   trans' = trans + N(0, alpha3 trans^2 + alpha4 (rot1^2 + rot2^2))
//   rot2'  = rot2  + N(0, alpha1 rot2^2 + alpha2 trans^2)
// (alphas are variance coefficients, as in the book and amcl). For backward motion rot1 is
// taken modulo pi in the variances (amcl does the same), so reversing is not a half turn of
// noise. The noise is per increment: the simulator applies it once per published odometry
// message, so the drift per metre depends on the odometry rate (documented with the params).
// Seeded and deterministic.

#include <cstdint>
#include <random>
#include <string>

#include "sparse_nav/core/common/pose2.hpp"

namespace sparse_nav::core::sim {

struct OdometryNoiseConfig {
  double alpha1 = 0.002;   ///< rotation noise from rotation
  double alpha2 = 0.0005;  ///< rotation noise from translation (rad^2 / m^2)
  double alpha3 = 0.002;   ///< translation noise from translation
  double alpha4 = 0.0005;  ///< translation noise from rotation (m^2 / rad^2)
  std::string validate() const;
};

class OdometryNoise {
 public:
  OdometryNoise(const OdometryNoiseConfig& config, std::uint64_t seed);  ///< throws
  OdometryNoise(const OdometryNoise&) = delete;
  OdometryNoise& operator=(const OdometryNoise&) = delete;

  /// The odometry pose after `true_increment` (Pose2::between(true_before, true_after)).
  Pose2 apply(const Pose2& odometry_pose, const Pose2& true_increment);

 private:
  OdometryNoiseConfig config_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
};

}  // namespace sparse_nav::core::sim
