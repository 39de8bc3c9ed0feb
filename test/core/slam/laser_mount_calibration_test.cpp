// The laser mounting fit (laser_mount_calibration.hpp): recovers a known lever arm from noisy
// steps, refuses when the robot never turns, survives a few wrong registrations, and builds its
// steps from a run's base poses and the mounting the run assumed.

#include "sparse_nav/core/slam/laser_mount_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace sparse_nav::core {
namespace {

const Pose2 kTrueMount(0.6, 0.05, 0.1);

/// Odometry steps of a robot driving forward up to 0.1 m and turning up to +-0.15 rad a step.
std::vector<Pose2> odometrySteps(int n, double max_turn, std::mt19937& rng) {
  std::uniform_real_distribution<double> v(0.0, 0.1), w(-max_turn, max_turn);
  std::vector<Pose2> out;
  for (int i = 0; i < n; ++i) out.emplace_back(v(rng), 0.0, w(rng));
  return out;
}

std::vector<LaserMountStep> laserSteps(const std::vector<Pose2>& odometry, double noise_m,
                                       std::mt19937& rng) {
  std::normal_distribution<double> e(0.0, noise_m);
  std::vector<LaserMountStep> steps;
  for (const Pose2& o : odometry) {
    Pose2 laser = kTrueMount.inverse() * o * kTrueMount;
    laser.x += e(rng);
    laser.y += e(rng);
    steps.push_back({laser, o});
  }
  return steps;
}

TEST(LaserMountCalibration, RecoversTheLeverArmFromNoisySteps) {
  std::mt19937 rng(3);
  const std::vector<LaserMountStep> steps = laserSteps(odometrySteps(400, 0.15, rng), 0.005, rng);
  const LaserMountFit fit = fitLaserMount(steps, Pose2());
  ASSERT_TRUE(fit.ok) << fit.reason;
  EXPECT_NEAR(fit.mount.x, kTrueMount.x, 0.02);
  EXPECT_NEAR(fit.mount.y, kTrueMount.y, 0.02);
  EXPECT_NEAR(fit.mount.yaw, kTrueMount.yaw, 0.02);
  EXPECT_EQ(fit.steps, 400u);
  // The assumed (identity) mounting explains the steps much worse than the fitted one.
  EXPECT_LT(fit.residual_m, 0.5 * fit.residual_assumed_m);
  EXPECT_LT(fit.residual_m, 0.01);
}

TEST(LaserMountCalibration, ZeroLeverArmStaysNearZero) {
  std::mt19937 rng(5);
  std::vector<LaserMountStep> steps;
  for (const Pose2& o : odometrySteps(300, 0.15, rng)) steps.push_back({o, o});
  const LaserMountFit fit = fitLaserMount(steps, Pose2());
  ASSERT_TRUE(fit.ok) << fit.reason;
  EXPECT_NEAR(fit.mount.translation().norm(), 0.0, 1e-9);
  EXPECT_NEAR(fit.mount.yaw, 0.0, 1e-9);
}

TEST(LaserMountCalibration, RefusesWithoutTurning) {
  std::mt19937 rng(7);
  // +-0.01 rad a step: 300 steps give sum(theta^2) ~ 0.01 rad^2, far below the 0.5 needed.
  const std::vector<LaserMountStep> steps = laserSteps(odometrySteps(300, 0.01, rng), 0.005, rng);
  const LaserMountFit fit = fitLaserMount(steps, Pose2());
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.reason.find("turning"), std::string::npos) << fit.reason;
  EXPECT_FALSE(fitLaserMount({}, Pose2()).ok);
}

TEST(LaserMountCalibration, IgnoresAFewWrongRegistrations) {
  std::mt19937 rng(11);
  std::vector<LaserMountStep> steps = laserSteps(odometrySteps(400, 0.15, rng), 0.005, rng);
  for (std::size_t i = 0; i < steps.size(); i += 20) steps[i].laser.y += 0.3;  // 5 %: 0.3 m off
  const LaserMountFit fit = fitLaserMount(steps, Pose2());
  ASSERT_TRUE(fit.ok) << fit.reason;
  EXPECT_NEAR(fit.mount.x, kTrueMount.x, 0.02);
  EXPECT_NEAR(fit.mount.y, kTrueMount.y, 0.02);
  EXPECT_LE(fit.used, 400u - 20u);
}

TEST(LaserMountCalibration, StepsFromARunWithTheWrongMount) {
  std::mt19937 rng(13);
  const Pose2 assumed(0.1, 0.0, 0.0);
  std::vector<Pose2> odometry{Pose2()}, base;
  for (const Pose2& o : odometrySteps(300, 0.15, rng)) odometry.push_back(odometry.back() * o);
  // The registrations see the laser: base * assumed == truth * kTrueMount.
  for (const Pose2& o : odometry) base.push_back(o * kTrueMount * assumed.inverse());
  std::vector<bool> registered(odometry.size(), true);
  registered[10] = false;  // a rejected scan: the steps 9-10 and 10-11 are left out
  const std::vector<LaserMountStep> steps = laserMountSteps(base, odometry, registered, assumed);
  EXPECT_EQ(steps.size(), odometry.size() - 1 - 2);
  const LaserMountFit fit = fitLaserMount(steps, assumed);
  ASSERT_TRUE(fit.ok) << fit.reason;
  EXPECT_NEAR(fit.mount.x, kTrueMount.x, 1e-6);
  EXPECT_NEAR(fit.mount.y, kTrueMount.y, 1e-6);
  EXPECT_NEAR(fit.mount.yaw, kTrueMount.yaw, 1e-6);
  EXPECT_GT(fit.residual_assumed_m, 0.005);
}

TEST(LaserMountCalibration, ConfigValidates) {
  EXPECT_EQ(LaserMountFitConfig{}.validate(), "");
  LaserMountFitConfig c;
  c.outlier_factor = 1.0;
  EXPECT_NE(c.validate(), "");
  c = {};
  c.min_turn_squared = 0.0;
  EXPECT_NE(c.validate(), "");
}

}  // namespace
}  // namespace sparse_nav::core
