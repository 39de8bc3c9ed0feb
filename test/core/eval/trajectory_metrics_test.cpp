#include "sparse_nav/core/eval/trajectory_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace sparse_nav::core {
namespace {

std::vector<Pose2> randomWalk(std::uint32_t seed, int n) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> step(0.0, 0.3), turn(0.0, 0.2);
  std::vector<Pose2> poses{Pose2(1.0, 2.0, 0.3)};
  for (int i = 1; i < n; ++i)
    poses.push_back(poses.back() * Pose2(0.5 + step(rng), step(rng), turn(rng)));
  return poses;
}

std::vector<Pose2> moved(const std::vector<Pose2>& poses, const Pose2& t) {
  std::vector<Pose2> out;
  for (const auto& p : poses) out.push_back(t * p);
  return out;
}

TEST(Ate, IdenticalTrajectoriesHaveZeroError) {
  const auto ref = randomWalk(1, 100);
  const AteResult r = computeAte(ref, ref);
  EXPECT_EQ(r.count, 100U);
  EXPECT_NEAR(r.rmse_m, 0.0, 1e-12);
  EXPECT_NEAR(r.max_m, 0.0, 1e-12);
  EXPECT_NEAR(r.alignment.x, 0.0, 1e-12);
  EXPECT_NEAR(r.alignment.yaw, 0.0, 1e-12);
}

TEST(Ate, RigidlyMovedCopyAlignsToZero) {
  const auto ref = randomWalk(2, 200);
  const Pose2 motion(-30.0, 12.5, 2.5);
  const AteResult r = computeAte(moved(ref, motion), ref);
  EXPECT_NEAR(r.rmse_m, 0.0, 1e-9);
  EXPECT_NEAR(r.max_m, 0.0, 1e-9);
  // The alignment undoes the motion.
  const Pose2 inv = motion.inverse();
  EXPECT_NEAR(r.alignment.x, inv.x, 1e-9);
  EXPECT_NEAR(r.alignment.y, inv.y, 1e-9);
  EXPECT_NEAR(r.alignment.yaw, inv.yaw, 1e-12);
}

TEST(Ate, KnownNoiseGivesKnownRmse) {
  // Points on a circle about the origin, pushed radially out/in alternately by 0.1 m (and
  // by 0.3 m on every fourth): symmetric, so the best alignment is the identity and the errors
  // are exactly the offsets.
  std::vector<Pose2> ref, est;
  double sum_sq = 0.0, sum = 0.0;
  const int n = 16;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    const double d = (i % 2 == 0 ? 0.1 : -0.1) * (i % 4 == 0 ? 3.0 : 1.0);
    ref.emplace_back(5.0 * std::cos(a), 5.0 * std::sin(a), a);
    est.emplace_back((5.0 + d) * std::cos(a), (5.0 + d) * std::sin(a), a);
    sum_sq += d * d;
    sum += std::abs(d);
  }
  AteResult r = computeAte(est, ref);
  EXPECT_NEAR(r.rmse_m, std::sqrt(sum_sq / n), 1e-12);
  EXPECT_NEAR(r.mean_m, sum / n, 1e-12);
  EXPECT_NEAR(r.max_m, 0.3, 1e-12);
  // The same after moving the estimate away: alignment takes it back.
  r = computeAte(moved(est, Pose2(100.0, -50.0, -1.0)), ref);
  EXPECT_NEAR(r.rmse_m, std::sqrt(sum_sq / n), 1e-9);
}

TEST(Ate, SinglePoseAndBadInput) {
  EXPECT_NEAR(computeAte({Pose2(5, 5, 1)}, {Pose2(-1, 2, 0)}).rmse_m, 0.0, 1e-12);
  EXPECT_THROW(computeAte({Pose2()}, {}), std::invalid_argument);
  EXPECT_THROW(computeAte({}, {}), std::invalid_argument);
  EXPECT_THROW(computeAte({Pose2(NAN, 0, 0)}, {Pose2()}), std::invalid_argument);
}

TEST(Rpe, HandComputedCase) {
  // Reference: straight along x. Estimate: a 0.1 rad heading error appears in step 1.
  //   pair (0,1): E = (1,0,0)^-1 (1,0,0.1) = (0, 0, 0.1): 0 m, 0.1 rad
  //   pair (1,2): est relative = (cos 0.1, -sin 0.1, 0); E = (cos 0.1 - 1, -sin 0.1, 0):
  //               |t| = 2 sin(0.05), 0 rad
  const std::vector<Pose2> ref = {Pose2(0, 0, 0), Pose2(1, 0, 0), Pose2(2, 0, 0)};
  const std::vector<Pose2> est = {Pose2(0, 0, 0), Pose2(1, 0, 0.1), Pose2(2, 0, 0.1)};
  const RpeResult r = computeRpe(est, ref, 1);
  EXPECT_EQ(r.k, 1U);
  EXPECT_EQ(r.pairs, 2U);
  EXPECT_NEAR(r.mean_trans_m, std::sin(0.05), 1e-12);
  EXPECT_NEAR(r.rmse_trans_m, std::sqrt(2.0) * std::sin(0.05), 1e-12);
  EXPECT_NEAR(r.mean_rot_deg, 0.05 * 180.0 / M_PI, 1e-10);

  //   pair (0,2): est relative = (2, 0, 0.1) vs (2, 0, 0): 0 m, 0.1 rad
  const RpeResult r2 = computeRpe(est, ref, 2);
  EXPECT_EQ(r2.pairs, 1U);
  EXPECT_NEAR(r2.mean_trans_m, 0.0, 1e-12);
  EXPECT_NEAR(r2.mean_rot_deg, 0.1 * 180.0 / M_PI, 1e-10);
}

TEST(Rpe, IdenticalAndGloballyMovedAreZero) {
  const auto ref = randomWalk(3, 120);
  for (const std::size_t k : {1, 10, 50}) {
    const RpeResult r = computeRpe(moved(ref, Pose2(7, -3, 1.2)), ref, k);
    EXPECT_EQ(r.pairs, 120 - k);
    EXPECT_NEAR(r.mean_trans_m, 0.0, 1e-9);
    EXPECT_NEAR(r.mean_rot_deg, 0.0, 1e-9);
  }
}

TEST(Rpe, HeadingWrapIsNotAnError) {
  const std::vector<Pose2> ref = {Pose2(0, 0, 3.1), Pose2(1, 0, -3.1)};
  const std::vector<Pose2> est = {Pose2(0, 0, 3.1 - 2 * M_PI), Pose2(1, 0, -3.1 + 2 * M_PI)};
  EXPECT_NEAR(computeRpe(est, ref, 1).mean_rot_deg, 0.0, 1e-9);
}

TEST(Rpe, TooShortAndBadInput) {
  const auto ref = randomWalk(4, 10);
  const RpeResult r = computeRpe(ref, ref, 10);
  EXPECT_EQ(r.pairs, 0U);
  EXPECT_TRUE(std::isnan(r.mean_trans_m));
  EXPECT_TRUE(std::isnan(r.rmse_trans_m));
  EXPECT_THROW(computeRpe(ref, ref, 0), std::invalid_argument);
  EXPECT_THROW(computeRpe(ref, randomWalk(4, 9), 1), std::invalid_argument);
}

}  // namespace
}  // namespace sparse_nav::core
