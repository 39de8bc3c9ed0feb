// The front end's tracking (issue 12): the search window grows while scans are rejected, a
// registration after a gap re-anchors the pose, a kidnapped robot is relocalized in its map
// (and a symmetric map gives no answer rather than a wrong one), nothing is inserted while
// lost, and the odometry noise is estimated from the registrations.
// Covers core/slam/odometry_motion_model and relocalizer with the Mapper around them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <random>
#include <utility>
#include <vector>

#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/core/slam/odometry_motion_model.hpp"
#include "sparse_nav/core/slam/relocalizer.hpp"
#include "synthetic_world.hpp"

namespace sparse_nav::core {
namespace {

using Vec = Eigen::Vector2d;
using testing::Segment;

/// An 8 x 6 m room with three interior boxes (not symmetric).
std::vector<Segment> roomWithBoxes() {
  std::vector<Segment> s;
  testing::addBox(s, {0.0, 0.0}, {8.0, 6.0});
  testing::addBox(s, {2.0, 1.5}, {2.6, 2.1});
  testing::addBox(s, {5.5, 3.5}, {6.3, 4.0});
  testing::addBox(s, {3.5, 4.3}, {4.0, 4.9});
  return s;
}

/// The same room without the boxes: symmetric under a half turn about its centre.
std::vector<Segment> emptyRoom() {
  std::vector<Segment> s;
  testing::addBox(s, {0.0, 0.0}, {8.0, 6.0});
  return s;
}

using testing::scanAt;

using testing::garbageScan;

/// A loop inside the room, 0.15 m / 6 deg steps.
std::vector<Pose2> loopPath() {
  std::vector<Pose2> path;
  const std::vector<Vec> corners = {{1.2, 0.8}, {7.0, 0.8}, {7.0, 5.2}, {1.2, 5.2}};
  for (std::size_t k = 0; k < corners.size(); ++k) {
    const Vec& a = corners[k];
    const Vec& b = corners[(k + 1) % corners.size()];
    const double heading = std::atan2(b.y() - a.y(), b.x() - a.x());
    if (!path.empty()) {
      const double from = path.back().yaw;
      const double turn = normalizeAngle(heading - from);
      const int n = static_cast<int>(std::ceil(std::abs(turn) / 0.1));
      for (int i = 1; i <= n; ++i) path.emplace_back(a.x(), a.y(), from + turn * i / n);
    }
    const int steps = static_cast<int>(std::round((b - a).norm() / 0.15));
    for (int i = path.empty() ? 0 : 1; i <= steps; ++i)
      path.emplace_back(a.x() + (b - a).x() * i / steps, a.y() + (b - a).y() * i / steps, heading);
  }
  return path;
}

/// Odometry: the true increments with Gaussian noise (1 cm, 0.5 deg per step).
struct Odometry {
  explicit Odometry(const Pose2& start, std::uint32_t seed) : pose(start), rng(seed) {}
  Pose2 step(const Pose2& increment, const Pose2& bias = Pose2()) {
    std::normal_distribution<double> dxy(0.0, 0.01), dyaw(0.0, 0.5 * M_PI / 180.0);
    pose = pose * Pose2(increment.x + dxy(rng) + bias.x, increment.y + dxy(rng) + bias.y,
                        increment.yaw + dyaw(rng) + bias.yaw);
    return pose;
  }
  Pose2 pose;
  std::mt19937 rng;
};

double xyError(const Pose2& a, const Pose2& b) { return std::hypot(a.x - b.x, a.y - b.y); }
double yawError(const Pose2& a, const Pose2& b) { return std::abs(normalizeAngle(a.yaw - b.yaw)); }

/// Maps the room along the loop; returns the odometry at the end (truth = path.back()).
Odometry mapTheRoom(Mapper& mapper, const std::vector<Segment>& world, std::mt19937& rng,
                    double& t) {
  const auto path = loopPath();
  Odometry odom(path.front(), 11);
  for (std::size_t i = 0; i < path.size(); ++i) {
    const Pose2 o = i == 0 ? odom.pose : odom.step(Pose2::between(path[i - 1], path[i]));
    const ScanUpdate up = mapper.processScan(scanAt(world, path[i], t, rng), o);
    t += 0.1;
    EXPECT_NE(up.status, ScanUpdate::Status::kRejected) << "mapping scan " << i;
  }
  EXPECT_EQ(mapper.trackingState(), TrackingState::kTracking);
  EXPECT_LT(xyError(mapper.pose(), path.back()), 0.05);
  return odom;
}

TEST(MapperTracking, WindowGrowsWhileScansAreRejected) {
  MapperConfig cfg;
  cfg.relocalize = false;  // the window alone
  Mapper mapper(cfg);
  std::mt19937 rng(1);
  double t = 0.0;
  const auto world = roomWithBoxes();
  Odometry odom = mapTheRoom(mapper, world, rng, t);
  const Pose2 step(0.15, 0.0, 0.05);
  std::vector<SearchWindow> windows;
  for (int k = 0; k < 6; ++k) {
    const ScanUpdate up = mapper.processScan(garbageScan(t), odom.step(step));
    t += 0.1;
    ASSERT_EQ(up.status, ScanUpdate::Status::kRejected);
    windows.push_back(up.window);
  }
  for (std::size_t k = 1; k < windows.size(); ++k) {
    std::printf("rejection %zu: window %.3f m %.3f rad\n", k + 1, windows[k].xy, windows[k].yaw);
    // Each unregistered step adds its motion-model uncertainty (until the bound).
    EXPECT_TRUE(windows[k].xy > windows[k - 1].xy || windows[k].xy == cfg.window_xy_max);
    EXPECT_TRUE(windows[k].yaw > windows[k - 1].yaw || windows[k].yaw == cfg.window_yaw_max);
  }
  EXPECT_GT(windows.back().xy, windows.front().xy * 1.5);
  EXPECT_GT(windows.back().yaw, windows.front().yaw * 1.5);
  // The uncertainty is reported too.
  EXPECT_GT(mapper.poseCovariance()(2, 2), 0.0);
  EXPECT_EQ(mapper.consecutiveRejections(), 6);
}

// An in-place turn whose odometry is 0.75 rad off: the motion model's heading sigma for a turn
// on the spot is wide (rot2 noise), and the window covers it, so the scan registers at the
// true heading. With the heading window capped at 0.6 rad (the former default) the right
// answer lies beyond the search and the scan is rejected.
TEST(MapperTracking, AWideHeadingUncertaintyIsSearchedInFull) {
  auto turnOnTheSpot = [](MapperConfig cfg) {
    cfg.adapt_odometry_noise = false;
    cfg.odom_alpha1 = 1.2;  // rotation noise per radian of rotation: 3 sigma of a 0.25 rad turn
    Mapper mapper(cfg);     // is 0.9 rad
    std::mt19937 rng(4);
    double t = 0.0;
    const auto world = roomWithBoxes();
    Odometry odom = mapTheRoom(mapper, world, rng, t);
    const Pose2 truth = loopPath().back() * Pose2(0.0, 0.0, 1.0);
    const Pose2 reading = odom.pose * Pose2(0.0, 0.0, 0.25);
    return std::make_pair(mapper.processScan(scanAt(world, truth, t, rng), reading), truth);
  };
  const auto [wide, truth] = turnOnTheSpot(MapperConfig());
  std::printf("window %.3f m %.3f rad, error %.4f m %.2f deg\n", wide.window.xy, wide.window.yaw,
              xyError(wide.pose, truth), yawError(wide.pose, truth) * 180 / M_PI);
  EXPECT_GT(wide.window.yaw, 0.75);
  EXPECT_EQ(wide.status, ScanUpdate::Status::kRegistered);
  EXPECT_LT(xyError(wide.pose, truth), 0.05);
  EXPECT_LT(yawError(wide.pose, truth), 1.5 * M_PI / 180.0);
  MapperConfig capped;
  capped.window_yaw_max = 0.6;
  const auto [cut, truth_again] = turnOnTheSpot(capped);
  EXPECT_EQ(cut.status, ScanUpdate::Status::kRejected) << "the test would mean nothing";
}

TEST(MapperTracking, RegistrationAfterAGapReanchorsThePose) {
  MapperConfig cfg;
  cfg.relocalize = false;  // the growing window alone must bring it back
  Mapper mapper(cfg);
  std::mt19937 rng(2);
  double t = 0.0;
  const auto world = roomWithBoxes();
  Odometry odom = mapTheRoom(mapper, world, rng, t);
  Pose2 truth = loopPath().back();
  // Twenty scans that match nothing, while the odometry drifts steadily: 1.5 cm and 0.7 deg a
  // step (about one sigma of the model a step, in the same direction every time).
  // The loop ends at (1.2, 0.8) facing south: the robot backs up north, turning slowly.
  const Pose2 step(-0.1, 0.0, 0.03);
  const Pose2 bias(0.015, 0.0, 0.7 * M_PI / 180.0);
  for (int k = 0; k < 20; ++k) {
    truth = truth * step;
    mapper.processScan(garbageScan(t), odom.step(step, bias));
    t += 0.1;
  }
  const double drift_xy = xyError(mapper.pose(), truth), drift_yaw = yawError(mapper.pose(), truth);
  std::printf("after the gap: dead reckoning off by %.3f m %.2f deg\n", drift_xy,
              drift_yaw * 180 / M_PI);
  // More than the window of one step from a registered pose plus ICP's largest correction.
  ASSERT_GT(drift_yaw, 0.2);
  // The next real scan registers and takes the pose back.
  truth = truth * step;
  const ScanUpdate up = mapper.processScan(scanAt(world, truth, t, rng), odom.step(step));
  std::printf("window %.3f m %.3f rad; error after %.4f m %.3f deg\n", up.window.xy, up.window.yaw,
              xyError(up.pose, truth), yawError(up.pose, truth) * 180 / M_PI);
  EXPECT_EQ(up.status, ScanUpdate::Status::kRegistered);
  EXPECT_LT(xyError(up.pose, truth), 0.05);
  EXPECT_LT(yawError(up.pose, truth), 1.5 * M_PI / 180.0);
  EXPECT_EQ(mapper.consecutiveRejections(), 0);
  EXPECT_LT(mapper.poseCovariance()(2, 2), 1e-3);  // the accumulated uncertainty is dropped
  // Tracking from the re-anchored pose: the next scans are on the truth.
  for (int k = 0; k < 3; ++k) {
    truth = truth * step;
    const ScanUpdate next = mapper.processScan(scanAt(world, truth, t, rng), odom.step(step));
    t += 0.1;
    EXPECT_EQ(next.status, ScanUpdate::Status::kRegistered);
    EXPECT_LT(xyError(next.pose, truth), 0.05) << "scan " << k + 2 << " after the gap";
  }
}

struct KidnapRun {
  bool recovered = false;
  int scans_to_recover = -1;
  std::size_t map_before = 0, map_at_recovery = 0;
  bool inserted_while_not_tracking = false;
  int became_lost = 0;
  double max_lost_sigma_xy = 0.0;  ///< of the dead-reckoning covariance while lost
  Pose2 truth, pose;
};

/// Maps `world`, then carries the robot 5 m and a quarter turn away while the odometry goes on
/// as if nothing happened; drives on for up to `scans` scans.
KidnapRun kidnap(const std::vector<Segment>& world, const MapperConfig& cfg, int scans,
                 Mapper*& out) {
  static std::unique_ptr<Mapper> keep;
  keep = std::make_unique<Mapper>(cfg);
  Mapper& mapper = *keep;
  out = keep.get();
  std::mt19937 rng(3);
  double t = 0.0;
  Odometry odom = mapTheRoom(mapper, world, rng, t);
  KidnapRun run;
  run.map_before = mapper.map().size();
  // The loop ends at (1.2, 0.8) facing east; the robot is put down at (6.2, 0.8) facing north.
  Pose2 truth = loopPath().back();
  truth = Pose2(truth.x + 5.0, truth.y, normalizeAngle(truth.yaw + M_PI / 2));
  const Pose2 step(0.05, 0.0, 0.02);  // it creeps on, turning slowly
  for (int k = 0; k < scans; ++k) {
    truth = truth * step;
    const ScanUpdate up = mapper.processScan(scanAt(world, truth, t, rng), odom.step(step));
    t += 0.1;
    if (up.tracking != TrackingState::kTracking && up.inserted > 0)
      run.inserted_while_not_tracking = true;
    run.became_lost += up.became_lost ? 1 : 0;
    if (up.tracking == TrackingState::kLost)
      run.max_lost_sigma_xy =
          std::max(run.max_lost_sigma_xy, std::sqrt(up.dead_reckoning_covariance(0, 0)));
    if (up.recovered && !run.recovered) {
      run.recovered = true;
      run.scans_to_recover = k + 1;
      run.map_at_recovery = mapper.map().size() - static_cast<std::size_t>(up.inserted);
    }
    run.truth = truth;
    run.pose = up.pose;
  }
  if (!run.recovered) run.map_at_recovery = mapper.map().size();
  return run;
}

TEST(MapperTracking, RelocalizesAfterAKidnapOf5mAnd90Degrees) {
  MapperConfig cfg;
  Mapper* mapper = nullptr;
  const KidnapRun run = kidnap(roomWithBoxes(), cfg, 20, mapper);
  const MapperCounters& c = mapper->counters();
  std::printf(
      "kidnap: recovered after %d scans, error %.4f m %.3f deg; %zu searches, max %.1f ms\n",
      run.scans_to_recover, xyError(run.pose, run.truth),
      yawError(run.pose, run.truth) * 180 / M_PI, c.relocalization_searches,
      c.relocalization_ms_max);
  ASSERT_TRUE(run.recovered);
  EXPECT_LE(run.scans_to_recover,
            cfg.lost_after + cfg.relocalize_global_every + cfg.relocalize_confirm + 1);
  EXPECT_LT(xyError(run.pose, run.truth), 0.05);
  EXPECT_LT(yawError(run.pose, run.truth), 1.5 * M_PI / 180.0);
  EXPECT_EQ(mapper->trackingState(), TrackingState::kTracking);
  EXPECT_EQ(c.lost_episodes, 1u);
  EXPECT_EQ(run.became_lost, 1);
  EXPECT_GT(run.max_lost_sigma_xy, 0.0);  // what the Slam nodelet's pose covariance reports
  EXPECT_EQ(c.recoveries, 1u);
  EXPECT_GE(c.relocalizations, 1u);
  ASSERT_EQ(mapper->lostEpisodes().size(), 1u);
  const LostEpisode& e = mapper->lostEpisodes().front();
  ASSERT_TRUE(e.recovered_at_scan.has_value());
  EXPECT_EQ(e.scans, *e.recovered_at_scan - e.first_rejected_scan);
  EXPECT_EQ(c.lost_scans, e.scans);
  // Never inserted from a lost or unconfirmed pose.
  EXPECT_FALSE(run.inserted_while_not_tracking);
  EXPECT_EQ(run.map_at_recovery, run.map_before);
}

TEST(MapperTracking, DoesNotInsertWhileLostAndStaysLostWithoutRelocalization) {
  MapperConfig cfg;
  cfg.relocalize_global_every = 1000000;  // the local search only: 5 m is beyond it
  cfg.relocalize_xy_local_max = 2.0;
  // The episode's first lost scan still searches the whole map (0 % every == 0); in this room
  // that search verifies the right place and a look-alike within the ambiguity ratio. Told
  // apart by the next scans (the hypotheses), the robot would recover at the right place
  // (session 14, checked); this test is about a mapper that finds nothing, so without them.
  cfg.relocalize_hypothesis_scans = 0;
  Mapper* mapper = nullptr;
  const KidnapRun run = kidnap(roomWithBoxes(), cfg, 25, mapper);
  EXPECT_FALSE(run.recovered);
  EXPECT_EQ(mapper->trackingState(), TrackingState::kLost);
  EXPECT_EQ(mapper->map().size(), run.map_before);  // 25 scans, not one point added
  EXPECT_FALSE(run.inserted_while_not_tracking);
  EXPECT_EQ(mapper->counters().lost_episodes, 1u);
  EXPECT_EQ(mapper->counters().recoveries, 0u);
  ASSERT_EQ(mapper->lostEpisodes().size(), 1u);
  EXPECT_FALSE(mapper->lostEpisodes().front().recovered_at_scan.has_value());
  EXPECT_EQ(mapper->lostEpisodes().front().scans, 25u);
}

TEST(MapperTracking, SymmetricMapGivesNoRelocalizationRatherThanAWrongOne) {
  // In an empty rectangle the kidnapped pose and its half turn about the centre look the same:
  // the ambiguity test must refuse both.
  MapperConfig cfg;
  Mapper* mapper = nullptr;
  const KidnapRun run = kidnap(emptyRoom(), cfg, 15, mapper);
  const MapperCounters& c = mapper->counters();
  EXPECT_GE(c.relocalization_searches, 1u);
  EXPECT_EQ(c.relocalizations, 0u);
  EXPECT_FALSE(run.recovered);
  EXPECT_EQ(mapper->map().size(), run.map_before);
}

TEST(Relocalizer, FindsTheTruePoseOverTheWholeMapAndReportsAmbiguity) {
  std::mt19937 rng(4);
  const auto world = roomWithBoxes();
  EXPECT_TRUE(ScorePyramid(TiledGrid<std::uint8_t>(0.1, 0), 6).empty());
  NearestPointField field;
  SparsePointMap2 map;
  for (const Segment& s : world)
    for (double u = 0.0; u <= 1.0; u += 0.005) {
      const Vec p = s.a + u * (s.b - s.a);
      if (const auto i = map.insert(p, p, Vec::Zero(), 0))
        field.addPoint(p, static_cast<std::int32_t>(*i), [&map](std::int32_t j) {
          return map.point(static_cast<std::uint32_t>(j)).position;
        });
    }
  const ScorePyramid pyr(field.coarseScores(), 6);
  const Pose2 truth(5.3, 2.7, 2.5);
  const LaserScan scan = scanAt(world, truth, 0.0, rng);
  const ScanPoints sp = scanToPoints(scan, ScanPointsConfig());
  const RelocalizationResult r = relocalize(sp.points, pyr, wholeMapWindow(pyr), {});
  EXPECT_TRUE(r.found);
  EXPECT_FALSE(r.ambiguous);
  EXPECT_LT(xyError(r.pose, truth), 0.15);
  EXPECT_LT(yawError(r.pose, truth), 0.03);
  // Branch and bound gives the exhaustive search's answer with far fewer evaluations.
  const long exhaustive =
      static_cast<long>(r.yaws) *
      static_cast<long>(std::pow(2 * std::ceil(wholeMapWindow(pyr).xy / 0.1) + 1, 2));
  std::printf("relocalize: %ld nodes of %ld exhaustive, score %.2f\n", r.nodes, exhaustive,
              r.score);
  EXPECT_LT(r.nodes * 10, exhaustive);

  // The empty room: the half turn about the centre matches as well.
  std::vector<Segment> empty = emptyRoom();
  NearestPointField field2;
  SparsePointMap2 map2;
  for (const Segment& s : empty)
    for (double u = 0.0; u <= 1.0; u += 0.005) {
      const Vec p = s.a + u * (s.b - s.a);
      if (const auto i = map2.insert(p, p, Vec::Zero(), 0))
        field2.addPoint(p, static_cast<std::int32_t>(*i), [&map2](std::int32_t j) {
          return map2.point(static_cast<std::uint32_t>(j)).position;
        });
    }
  const ScorePyramid pyr2(field2.coarseScores(), 6);
  const ScanPoints sp2 = scanToPoints(scanAt(empty, truth, 0.0, rng), ScanPointsConfig());
  const RelocalizationResult r2 = relocalize(sp2.points, pyr2, wholeMapWindow(pyr2), {});
  EXPECT_FALSE(r2.found);
  EXPECT_TRUE(r2.ambiguous);
}

/// Feeds `est` `n` residuals drawn from the motion model with `truth`'s alphas: steps of
/// `trans` m and half / whole `turn` rad turns (rot1, rot2), the true motion with the model's
/// noise, each residual in the prior's frame.
void feedModelResiduals(OdometryNoiseEstimator& est, const OdometryNoiseAlphas& truth, int n,
                        std::uniform_real_distribution<double> trans,
                        std::uniform_real_distribution<double> turn, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int k = 0; k < n; ++k) {
    const double r1 = turn(rng) * 0.5, t = trans(rng), r2 = turn(rng);
    const Pose2 inc(t * std::cos(r1), t * std::sin(r1), r1 + r2);
    const OdometryMotionNoise m = odometryMotionNoise(inc, truth);
    const double e1 = m.s_rot1 * n01(rng), et = m.s_trans * n01(rng), e2 = m.s_rot2 * n01(rng);
    const Pose2 actual((t + et) * std::cos(r1 + e1), (t + et) * std::sin(r1 + e1),
                       r1 + e1 + r2 + e2);
    est.addResidual(inc, Pose2::between(inc, actual));
  }
}

TEST(OdometryNoiseEstimator, RecoversTheAlphasOfSimulatedResiduals) {
  // Residuals drawn from the model with known alphas; the estimator starts from its generic
  // prior (4 x 0.2) and must end near the truth, for small and large noise alike.
  for (const OdometryNoiseAlphas truth :
       {OdometryNoiseAlphas{0.03, 0.02, 0.04, 0.01}, OdometryNoiseAlphas{0.12, 0.09, 0.12, 0.03}}) {
    OdometryNoiseEstimator est;
    feedModelResiduals(est, truth, 400, std::uniform_real_distribution<double>(0.2, 0.8),
                       std::uniform_real_distribution<double>(-0.5, 0.5), 5);
    const OdometryNoiseAlphas& a = est.alphas();
    std::printf("truth %.3f %.3f %.3f %.3f -> estimate %.3f %.3f %.3f %.3f\n", truth.alpha1,
                truth.alpha2, truth.alpha3, truth.alpha4, a.alpha1, a.alpha2, a.alpha3, a.alpha4);
    // What the window uses: the sigmas of a typical step, within 35 %.
    const Pose2 typical(0.5 * std::cos(0.1), 0.5 * std::sin(0.1), 0.3);
    const OdometryMotionNoise want = odometryMotionNoise(typical, truth);
    const OdometryMotionNoise got = est.noise(typical);
    EXPECT_NEAR(got.s_trans / want.s_trans, 1.0, 0.35);
    EXPECT_NEAR((got.s_rot1 + got.s_rot2) / (want.s_rot1 + want.s_rot2), 1.0, 0.35);
    EXPECT_EQ(est.samples(), 400);
  }
}

TEST(OdometryNoiseEstimator, RecoversSmallNoiseAtSmallSteps) {
  // A robot scanning at 10 Hz moves ~5 cm a scan; with good odometry (the simulator's scale)
  // the generic prior (4 x 0.2) must not hold the estimate (it held a third of it while the
  // prior's pseudo-residuals sat at a fixed 0.5 m / 0.3 rad step; RESULTS.md 2026-12-20).
  const OdometryNoiseAlphas truth{0.02, 0.007, 0.02, 0.01};
  OdometryNoiseEstimator est;
  feedModelResiduals(est, truth, 1000, std::uniform_real_distribution<double>(0.03, 0.07),
                     std::uniform_real_distribution<double>(-0.05, 0.05), 7);
  const OdometryNoiseAlphas& a = est.alphas();
  std::printf("small steps: truth %.3f %.3f %.3f %.3f -> estimate %.3f %.3f %.3f %.3f\n",
              truth.alpha1, truth.alpha2, truth.alpha3, truth.alpha4, a.alpha1, a.alpha2, a.alpha3,
              a.alpha4);
  const Pose2 typical(0.05 * std::cos(0.01), 0.05 * std::sin(0.01), 0.02);
  const OdometryMotionNoise want = odometryMotionNoise(typical, truth);
  const OdometryMotionNoise got = est.noise(typical);
  EXPECT_NEAR(got.s_trans / want.s_trans, 1.0, 0.35);
  EXPECT_NEAR((got.s_rot1 + got.s_rot2) / (want.s_rot1 + want.s_rot2), 1.0, 0.35);
}

}  // namespace
}  // namespace sparse_nav::core
