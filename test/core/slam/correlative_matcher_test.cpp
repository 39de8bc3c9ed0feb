#include "sparse_nav/core/slam/correlative_matcher.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "sparse_nav/core/common/scan_points.hpp"
#include "sparse_nav/core/slam/icp.hpp"
#include "sparse_nav/core/slam/icp_targets.hpp"
#include "sparse_nav/core/slam/nearest_point_field.hpp"
#include "sparse_nav/core/slam/sparse_point_map.hpp"

#include "synthetic_world.hpp"

namespace sparse_nav::core {
namespace {

using Vec = Eigen::Vector2d;

using testing::castRay;
using testing::Segment;

/// An 8 x 6 m room with an inner wall and two boxes: no symmetry the search could confuse.
std::vector<Segment> room() {
  std::vector<Segment> s = {{{0, 0}, {8, 0}},
                            {{8, 0}, {8, 6}},
                            {{8, 6}, {0, 6}},
                            {{0, 6}, {0, 0}},
                            {{5.0, 0}, {5.0, 2.0}}};
  auto box = [&s](Vec lo, Vec hi) { testing::addBox(s, lo, hi); };
  box({1.5, 3.8}, {2.3, 4.4});
  box({6.2, 4.0}, {6.8, 5.2});
  return s;
}

/// A 360-beam scan of the room from `pose`, as base-frame points (range noise `sigma`).
std::vector<Vec> scanFrom(const std::vector<Segment>& segs, const Pose2& pose, double sigma,
                          std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<Vec> pts;
  for (int i = 0; i < 360; ++i) {
    const double a = -M_PI + i * M_PI / 180.0;
    const Vec dir(std::cos(pose.yaw + a), std::sin(pose.yaw + a));
    const double r = castRay(segs, pose.translation(), dir);
    if (!std::isfinite(r)) continue;
    const double rn = r + noise(rng);
    pts.emplace_back(rn * std::cos(a), rn * std::sin(a));
  }
  return pts;
}

/// The map side: points every 5 cm with normals, in a SparsePointMap and a NearestPointField,
/// inserted the way mapper.cpp does it.
struct RoomMap {
  SparsePointMap2 map{SparsePointMap2::Config{0.05}};
  NearestPointField field;
  RoomMap() {
    for (const auto& s : room()) {
      const Vec d = s.b - s.a;
      const Vec u = d.normalized();
      const Vec n(-u.y(), u.x());
      for (double t = 0.0; t <= d.norm() + 1e-9; t += 0.05) {
        const Vec p = s.a + t * u;
        const auto i = map.insert(p, p, n, 0);
        if (!i) continue;
        field.addPoint(p, static_cast<std::int32_t>(*i), [this](std::int32_t j) {
          return map.point(static_cast<std::uint32_t>(j)).position;
        });
      }
    }
  }
};

Eigen::Isometry2d toIso(const Pose2& p) {
  Eigen::Isometry2d t = Eigen::Isometry2d::Identity();
  t.linear() = p.rotation();
  t.translation() = p.translation();
  return t;
}

TEST(CorrelativeMatcher, FindsThePoseFromAFarPriorAndIcpRefinesIt) {
  const RoomMap rm;
  const auto segs = room();
  const double res = rm.field.config().resolution;
  const Pose2 truths[] = {{3.1, 2.4, 0.3}, {6.0, 1.5, -2.0}, {2.0, 5.0, 1.2}, {4.2, 3.3, 3.0}};
  const Pose2 offsets[] = {{0.3, -0.4, 20.0 * M_PI / 180},
                           {-0.4, -0.3, -20.0 * M_PI / 180},
                           {0.0, 0.5, -20.0 * M_PI / 180},
                           {-0.5, 0.0, 20.0 * M_PI / 180}};
  std::uint32_t seed = 1;
  for (const Pose2& truth : truths) {
    for (const Pose2& off : offsets) {
      const auto pts = scanFrom(segs, truth, 0.005, seed++);
      ASSERT_GT(pts.size(), 300u);
      const Pose2 prior(truth.x + off.x, truth.y + off.y, normalizeAngle(truth.yaw + off.yaw));
      SearchWindow window;
      window.xy = 0.7;
      window.yaw = 0.45;
      CorrelativeConfig cfg;
      ASSERT_TRUE(cfg.validate().empty());
      const auto coarse = pick(pts, voxelSubsample(pts, 0.4));
      const auto fine = pick(pts, voxelSubsample(pts, 0.2));
      const CorrelativeResult r = correlativeSearch(coarse, fine, rm.field, prior, window, cfg);
      const std::string what = "truth " + std::to_string(truth.x) + "," + std::to_string(truth.y) +
                               "," + std::to_string(truth.yaw) + " offset " +
                               std::to_string(off.x) + "," + std::to_string(off.y);
      EXPECT_LE(std::abs(r.pose.x - truth.x), 2 * res + 1e-9) << what;
      EXPECT_LE(std::abs(r.pose.y - truth.y), 2 * res + 1e-9) << what;
      EXPECT_LE(std::abs(normalizeAngle(r.pose.yaw - truth.yaw)), M_PI / 180.0) << what;
      EXPECT_GT(r.score, 0.5) << what;
      EXPECT_LE(r.score, 1.0) << what;
      EXPECT_GT(r.candidates, 1000) << what;

      const IcpResult<2> icp =
          alignIcp<2>(pick(pts, voxelSubsample(pts, 0.08)), FieldIcpTarget{rm.field, rm.map},
                      toIso(r.pose), IcpConfig());
      const Eigen::Vector2d t = icp.transform.translation();
      const double yaw = std::atan2(icp.transform.linear()(1, 0), icp.transform.linear()(0, 0));
      EXPECT_LT(std::hypot(t.x() - truth.x, t.y() - truth.y), 0.01) << what;
      EXPECT_LT(std::abs(normalizeAngle(yaw - truth.yaw)), 0.2 * M_PI / 180.0) << what;
      EXPECT_GT(icp.inlier_ratio, 0.9) << what;
    }
  }
}

TEST(CorrelativeMatcher, ThePriorWinsWhenItIsRight) {
  const RoomMap rm;
  const Pose2 truth(3.1, 2.4, 0.3);
  const auto pts = scanFrom(room(), truth, 0.0, 1);
  const auto coarse = pick(pts, voxelSubsample(pts, 0.4));
  const auto fine = pick(pts, voxelSubsample(pts, 0.2));
  const CorrelativeResult r =
      correlativeSearch(coarse, fine, rm.field, truth, SearchWindow(), CorrelativeConfig());
  EXPECT_LE(std::hypot(r.pose.x - truth.x, r.pose.y - truth.y),
            rm.field.config().resolution + 1e-9);
  EXPECT_LE(std::abs(normalizeAngle(r.pose.yaw - truth.yaw)), M_PI / 180.0);
}

TEST(CorrelativeMatcher, EmptyInputReturnsThePrior) {
  const RoomMap rm;
  const Pose2 prior(1.0, 2.0, 0.5);
  const std::vector<Vec> none;
  const std::vector<Vec> some = {{1.0, 0.0}, {0.0, 1.0}};
  for (const auto& [c, f] : {std::pair{none, none}, std::pair{none, some}, std::pair{some, none}}) {
    const CorrelativeResult r =
        correlativeSearch(c, f, rm.field, prior, SearchWindow(), CorrelativeConfig());
    EXPECT_EQ(r.pose.x, prior.x);
    EXPECT_EQ(r.pose.y, prior.y);
    EXPECT_EQ(r.pose.yaw, prior.yaw);
    EXPECT_EQ(r.score, 0.0);
  }
  // An empty map too.
  const NearestPointField empty;
  const CorrelativeResult r =
      correlativeSearch(some, some, empty, prior, SearchWindow(), CorrelativeConfig());
  EXPECT_EQ(r.pose.x, prior.x);
  EXPECT_EQ(r.pose.y, prior.y);
  EXPECT_EQ(r.pose.yaw, prior.yaw);
}

TEST(CorrelativeMatcher, ConfigValidation) {
  CorrelativeConfig c;
  EXPECT_TRUE(c.validate().empty());
  c.fine_yaw_step = 0.0;
  EXPECT_NE(c.validate().find("fine_yaw_step"), std::string::npos);
  c = {};
  c.coarse_yaw_step = 0.5 * c.fine_yaw_step;
  EXPECT_NE(c.validate().find("coarse_yaw_step"), std::string::npos);
  c = {};
  c.coarse_candidates = 0;
  EXPECT_NE(c.validate().find("coarse_candidates"), std::string::npos);
  c = {};
  c.translation_penalty = -1.0;
  EXPECT_FALSE(c.validate().empty());
  c = {};
  c.rotation_penalty = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(c.validate().empty());
}

}  // namespace
}  // namespace sparse_nav::core
