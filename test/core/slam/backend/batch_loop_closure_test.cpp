// The batch loop closure. Covers core/slam/backend/batch_loop_closure and
// registration_information.
#include "sparse_nav/core/slam/backend/batch_loop_closure.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <vector>

#include "loop_closure_world.hpp"
#include "sparse_nav/core/common/scan_points.hpp"
#include "sparse_nav/core/eval/trajectory_metrics.hpp"
#include "sparse_nav/core/slam/mapper.hpp"
#include "synthetic_world.hpp"

namespace sparse_nav::core {
namespace {

using Vec = Eigen::Vector2d;
using testing::drifted;
using testing::runOf;
using testing::twoLaps;

TEST(BatchLoopClosure, ClosesTheLoopsOfADriftedRun) {
  const std::vector<Pose2> truth = twoLaps();
  const std::vector<Pose2> front = drifted(truth, 0.0015);
  const std::vector<BatchScan> scans = runOf(truth, front);
  const BatchLoopClosureResult r = closeLoopsBatch(scans, BatchLoopClosureConfig());
  ASSERT_EQ(r.poses.size(), truth.size());
  const double before = computeAte(front, truth).rmse_m;
  const double after = computeAte(r.poses, truth).rmse_m;
  EXPECT_GT(before, 0.3);  // the test means something: the run is broken without loops
  EXPECT_LT(after, 0.08) << "before " << before;
  EXPECT_GT(r.kept, 20);
  EXPECT_TRUE(r.applied);
  EXPECT_EQ(static_cast<int>(r.loops.size()), r.kept);
  for (const BatchLoop& l : r.loops) {
    EXPECT_LT(l.from, l.to);
    // Every kept loop agrees with the truth (the two scans' true relative pose).
    const Pose2 t = Pose2::between(truth[l.from], truth[l.to]);
    EXPECT_LT(std::hypot(l.measurement.x - t.x, l.measurement.y - t.y), 0.1);
  }
}

// A run without drift: the loops are found and agree with the front end's poses, so the poses
// come back unchanged (loop_agree_chi); with the rule off, the graph moves them.
TEST(BatchLoopClosure, LoopsThatAgreeWithTheFrontEndChangeNothing) {
  const std::vector<Pose2> truth = twoLaps();
  const std::vector<BatchScan> scans = runOf(truth, truth);
  const BatchLoopClosureResult r = closeLoopsBatch(scans, BatchLoopClosureConfig());
  ASSERT_EQ(r.poses.size(), truth.size());
  EXPECT_GT(r.kept, 5);
  EXPECT_FALSE(r.applied);
  EXPECT_LE(r.front_loop_chi_max, BatchLoopClosureConfig().loop_agree_chi);
  // (Scans between keyframes are composed onto theirs again: equal up to rounding.)
  for (std::size_t k = 0; k < truth.size(); ++k) {
    ASSERT_NEAR(r.poses[k].x, truth[k].x, 1e-9) << k;
    ASSERT_NEAR(r.poses[k].y, truth[k].y, 1e-9) << k;
    ASSERT_NEAR(normalizeAngle(r.poses[k].yaw - truth[k].yaw), 0.0, 1e-9) << k;
  }
  BatchLoopClosureConfig always;
  always.loop_agree_chi = 0.0;
  const BatchLoopClosureResult moved = closeLoopsBatch(scans, always);
  EXPECT_TRUE(moved.applied);
  double largest = 0.0;
  for (std::size_t k = 0; k < truth.size(); ++k)
    largest =
        std::max(largest, std::hypot(moved.poses[k].x - truth[k].x, moved.poses[k].y - truth[k].y));
  EXPECT_GT(largest, 0.0);
}

TEST(BatchLoopClosure, NoLoopsOnAOneWayTrip) {
  std::vector<Pose2> truth;
  for (int k = 0; k < 50; ++k) truth.push_back({1.5 + 0.4 * k, 1.5, 0.0});
  const std::vector<Pose2> front = drifted(truth, 0.0006);
  const BatchLoopClosureResult r = closeLoopsBatch(runOf(truth, front), BatchLoopClosureConfig());
  ASSERT_EQ(r.poses.size(), truth.size());
  EXPECT_EQ(r.kept, 0);
  // Nothing to close: the front end's poses come back as they were.
  EXPECT_FALSE(r.applied);
  for (std::size_t k = 0; k < truth.size(); ++k) {
    EXPECT_DOUBLE_EQ(r.poses[k].x, front[k].x);
    EXPECT_DOUBLE_EQ(r.poses[k].yaw, front[k].yaw);
  }
}

TEST(BatchLoopClosure, ScansBetweenKeyframesRideOnTheirKeyframe) {
  // Four scans 0.1 m apart per keyframe (keyframe_distance 0.3 m): the graph has a quarter of
  // the nodes, and every scan keeps its front-end offset to its keyframe.
  std::vector<Pose2> coarse = twoLaps(), truth;
  for (std::size_t k = 0; k + 1 < coarse.size(); ++k)
    for (int q = 0; q < 4; ++q) {
      const Pose2 d = Pose2::between(coarse[k], coarse[k + 1]);
      const double f = q / 4.0;
      truth.push_back(coarse[k] * Pose2{f * d.x, f * d.y, f * d.yaw});
    }
  const std::vector<Pose2> front = drifted(truth, 0.0015);
  const BatchLoopClosureResult r = closeLoopsBatch(runOf(truth, front), BatchLoopClosureConfig());
  ASSERT_EQ(r.poses.size(), truth.size());
  EXPECT_TRUE(r.applied);
  EXPECT_LT(r.keyframes, static_cast<int>(truth.size()) / 2);
  EXPECT_GT(computeAte(front, truth).rmse_m, 0.3);
  EXPECT_LT(computeAte(r.poses, truth).rmse_m, 0.08);
}

// Scans far apart (every fourth of the laps, 1.6 m and up to 1.6 rad between scans): the
// sequential submap of the scans within sequential_travel often holds one scan of little
// overlap, and the retry against a longer stretch of the run registers more of them.
TEST(BatchLoopClosure, SparseScansRetryAgainstALongerStretch) {
  const std::vector<Pose2> dense = twoLaps();
  std::vector<Pose2> truth;
  for (std::size_t k = 0; k < dense.size(); k += 4) truth.push_back(dense[k]);
  const std::vector<Pose2> front = drifted(truth, 0.006);
  const std::vector<BatchScan> scans = runOf(truth, front);
  BatchLoopClosureConfig without;
  without.sequential_retry_travel = 0.0;
  const BatchLoopClosureResult a = closeLoopsBatch(scans, without);
  const BatchLoopClosureResult b = closeLoopsBatch(scans, BatchLoopClosureConfig());
  EXPECT_GT(a.sequential_fallbacks, 0);  // the case exists
  EXPECT_LT(b.sequential_fallbacks, a.sequential_fallbacks);
  EXPECT_LE(computeAte(b.poses, truth).rmse_m, computeAte(a.poses, truth).rmse_m + 0.01);
}

// An open square (walls 18-30 m from the path, a few pillars near it): most of each scan's
// returns lie beyond the fixed 15 m submap_range, as on the campus log. The submap range that
// follows the scans' own ranges lets the sequential re-registrations and the loops match.
std::vector<testing::Segment> openSquare() {
  std::vector<testing::Segment> s;
  testing::addBox(s, {-18.0, -18.0}, {38.0, 30.0});
  for (double x = -4.0; x <= 24.0; x += 7.0)
    for (double y = -4.0; y <= 16.0; y += 10.0) {
      if (x > 0.0 && x < 20.0 && y > 0.0 && y < 12.0) continue;  // nothing inside the lap
      testing::addBox(s, {x, y}, {x + 0.6, y + 0.6});
    }
  return s;
}

TEST(BatchLoopClosure, OutdoorSubmapsReachAsFarAsTheScans) {
  // A lap and a half of a 20 x 12 m rectangle, a scan every 0.5 m.
  const std::vector<Vec> corners{{0.0, 0.0}, {20.0, 0.0}, {20.0, 12.0}, {0.0, 12.0}};
  std::vector<Pose2> truth;
  for (int side = 0; side < 6; ++side) {
    const std::size_t c = static_cast<std::size_t>(side) % corners.size();
    const Vec a = corners[c], b = corners[(c + 1) % corners.size()];
    const double heading = std::atan2(b.y() - a.y(), b.x() - a.x());
    const int steps = static_cast<int>(std::round((b - a).norm() / 0.5));
    for (int k = 0; k < steps; ++k) {
      const Vec p = a + (b - a) * (static_cast<double>(k) / steps);
      truth.push_back({p.x(), p.y(), heading});
    }
  }
  const std::vector<Pose2> front = drifted(truth, 0.003);
  const std::vector<testing::Segment> world = openSquare();
  std::mt19937 rng(11);
  std::vector<BatchScan> scans;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    BatchScan s = testing::batchScanAt(world, truth[k], rng, 360, 2.0 * M_PI, 60.0);
    s.pose = front[k];
    s.odometry = front[k];
    scans.push_back(std::move(s));
  }
  BatchLoopClosureConfig fixed;
  fixed.submap_range_quantile = 0.0;  // every submap 15 m, as before
  const BatchLoopClosureResult a = closeLoopsBatch(scans, fixed);
  const BatchLoopClosureResult b = closeLoopsBatch(scans, BatchLoopClosureConfig());
  const double before = computeAte(front, truth).rmse_m;
  const double ate_fixed = computeAte(a.poses, truth).rmse_m;
  const double ate_follow = computeAte(b.poses, truth).rmse_m;
  std::printf("fallbacks %d -> %d, loops %d -> %d, ATE front %.3f fixed %.3f follow %.3f\n",
              a.sequential_fallbacks, b.sequential_fallbacks, a.kept, b.kept, before, ate_fixed,
              ate_follow);
  EXPECT_GT(a.sequential_fallbacks, a.keyframes);  // the case exists: most edges fail at 15 m
  EXPECT_LT(b.sequential_fallbacks, a.sequential_fallbacks / 10);
  EXPECT_GT(b.kept, 10);
  EXPECT_GT(before, 0.3);
  EXPECT_LT(ate_follow, 0.1);
  EXPECT_LT(ate_follow, ate_fixed / 2);
}

TEST(BatchLoopClosure, ShortRunsComeBackUnchanged) {
  EXPECT_TRUE(closeLoopsBatch({}, BatchLoopClosureConfig()).poses.empty());
  BatchScan one;
  one.pose = {1.0, 2.0, 0.3};
  const auto r = closeLoopsBatch({one}, BatchLoopClosureConfig());
  ASSERT_EQ(r.poses.size(), 1u);
  EXPECT_DOUBLE_EQ(r.poses[0].x, 1.0);
  EXPECT_DOUBLE_EQ(r.poses[0].yaw, 0.3);
}

TEST(BatchLoopClosure, ValidationNamesTheField) {
  EXPECT_EQ(BatchLoopClosureConfig().validate(), "");
  struct Case {
    void (*mutate)(BatchLoopClosureConfig&);
    const char* field;
  };
  const Case cases[] = {
      {[](BatchLoopClosureConfig& c) { c.submap_travel = 0.0; }, "submap_travel"},
      {[](BatchLoopClosureConfig& c) { c.submap_resolution = 0.0; }, "submap_resolution"},
      {[](BatchLoopClosureConfig& c) { c.submap_range_quantile = 1.5; }, "submap_range_quantile"},
      {[](BatchLoopClosureConfig& c) { c.submap_range_max = 10.0; }, "submap_range_max"},
      {[](BatchLoopClosureConfig& c) { c.loop_min_travel = -1.0; }, "loop_min_travel"},
      {[](BatchLoopClosureConfig& c) { c.loop_max_search_radius = 1.0; }, "loop_search_radius"},
      {[](BatchLoopClosureConfig& c) { c.loop_window_xy_max = 0.1; }, "loop_window_xy_min"},
      {[](BatchLoopClosureConfig& c) { c.loop_min_score = 1.5; }, "loop_min_score"},
      {[](BatchLoopClosureConfig& c) { c.loop_min_degeneracy = -0.1; }, "loop_min_degeneracy"},
      {[](BatchLoopClosureConfig& c) { c.sequential_max_rms = 0.0; }, "sequential_max_rms"},
      {[](BatchLoopClosureConfig& c) { c.sequential_retry_travel = -1.0; },
       "sequential_retry_travel"},
      {[](BatchLoopClosureConfig& c) { c.loop_sigma_xy = 0.0; }, "loop sigmas"},
      {[](BatchLoopClosureConfig& c) { c.rounds = 0; }, "rounds"},
      {[](BatchLoopClosureConfig& c) { c.odom_alpha3 = -1.0; }, "odom_alpha"},
      {[](BatchLoopClosureConfig& c) { c.icp.max_iterations = 0; }, "max_iterations"},
  };
  for (const Case& c : cases) {
    BatchLoopClosureConfig config;
    c.mutate(config);
    EXPECT_NE(config.validate().find(c.field), std::string::npos) << config.validate();
    BatchScan a, b;
    EXPECT_THROW(closeLoopsBatch({a, b}, config), std::invalid_argument) << c.field;
  }
}

TEST(MapperKnownPoses, InsertsAtTheGivenPoseWithoutRegistering) {
  Mapper mapper{MapperConfig()};
  LaserScan scan;
  scan.angle_min = -M_PI / 2;
  scan.angle_increment = M_PI / 179.0;
  scan.range_max = 30.0;
  scan.ranges.assign(180, 2.0f);  // a circle of radius 2 m round the laser
  const Pose2 first{1.0, -1.0, 0.5}, second{3.0, 0.0, -0.2};
  const ScanUpdate a = mapper.processScanAt(scan, first);
  const ScanUpdate b = mapper.processScanAt(scan, second);
  EXPECT_EQ(a.status, ScanUpdate::Status::kFirst);
  EXPECT_EQ(b.status, ScanUpdate::Status::kRegistered);
  ASSERT_EQ(mapper.trajectory().size(), 2u);
  EXPECT_DOUBLE_EQ(mapper.trajectory()[1].x, second.x);
  EXPECT_DOUBLE_EQ(mapper.pose().yaw, second.yaw);
  ASSERT_GT(mapper.map().size(), 10u);
  // Every map point lies on one of the two circles, i.e. where the poses put it.
  for (const auto& p : mapper.map().points()) {
    const double d1 = (p.position - Vec(first.x, first.y)).norm();
    const double d2 = (p.position - Vec(second.x, second.y)).norm();
    EXPECT_LT(std::min(std::abs(d1 - 2.0), std::abs(d2 - 2.0)), 1e-3);
  }
  EXPECT_EQ(mapper.counters().registered, 1u);
}

}  // namespace
}  // namespace sparse_nav::core
