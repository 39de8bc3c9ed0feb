#include "sparse_nav/core/eval/trajectory_metrics3.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "synthetic_scene3.hpp"

namespace sparse_nav::core {
namespace {

std::vector<Eigen::Isometry3d> helix(int n) {
  std::vector<Eigen::Isometry3d> out;
  for (int i = 0; i < n; ++i)
    out.push_back(test3::makePose(3.0 * std::cos(0.1 * i), 3.0 * std::sin(0.1 * i), 0.05 * i,
                                  0.01 * i, -0.02 * i, 0.1 * i));
  return out;
}

TEST(TrajectoryMetrics3, RigidlyMovedCopyHasZeroAteAndRpe) {
  const auto ref = helix(50);
  const Eigen::Isometry3d t = test3::makePose(10.0, -4.0, 2.0, 0.3, -0.2, 1.0);
  std::vector<Eigen::Isometry3d> est;
  for (const auto& p : ref) est.push_back(t * p);
  const Ate3Result ate = computeAte3(est, ref);
  EXPECT_LT(ate.rmse_m, 1e-9);
  EXPECT_TRUE(ate.alignment.isApprox(t.inverse(), 1e-9));
  const Rpe3Result rpe = computeRpe3(est, ref, 1);
  EXPECT_EQ(rpe.pairs, 49u);
  EXPECT_LT(rpe.mean_trans_m, 1e-9);
  EXPECT_LT(rpe.mean_rot_deg, 1e-5);
}

TEST(TrajectoryMetrics3, KnownErrors) {
  const auto ref = helix(20);
  std::vector<Eigen::Isometry3d> est = ref;
  // Every relative motion gets an extra 1 degree about x and 0.1 m along z, in the local frame.
  for (std::size_t i = 1; i < est.size(); ++i)
    est[i] = est[i - 1] * (ref[i - 1].inverse() * ref[i]) *
             test3::makePose(0.0, 0.0, 0.1, M_PI / 180.0, 0.0, 0.0);
  const Rpe3Result rpe = computeRpe3(est, ref, 1);
  EXPECT_NEAR(rpe.mean_trans_m, 0.1, 1e-9);
  EXPECT_NEAR(rpe.mean_rot_deg, 1.0, 1e-6);
  EXPECT_GT(computeAte3(est, ref).rmse_m, 0.1);
  EXPECT_TRUE(std::isnan(computeRpe3(est, ref, 20).mean_trans_m));
}

TEST(TrajectoryMetrics3, BadInputThrows) {
  const auto ref = helix(5);
  EXPECT_THROW(computeAte3(helix(4), ref), std::invalid_argument);
  EXPECT_THROW(computeAte3({}, {}), std::invalid_argument);
  EXPECT_THROW(computeRpe3(ref, ref, 0), std::invalid_argument);
  auto bad = ref;
  bad[2].translation().x() = std::nan("");
  EXPECT_THROW(computeAte3(bad, ref), std::invalid_argument);
}

}  // namespace
}  // namespace sparse_nav::core
