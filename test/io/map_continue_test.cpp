// Continued mapping over a map file (io/map_session.hpp): a run saved half way, loaded into a
// new mapper and record, and mapped on with an odometry that starts anew, gives a batch pass
// over both sessions as good as the uninterrupted run's; the start-pose rule.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "../core/synthetic_world.hpp"
#include "sparse_nav/core/eval/trajectory_metrics.hpp"
#include "sparse_nav/core/slam/backend/batch_pass.hpp"
#include "sparse_nav/io/map_file.hpp"
#include "sparse_nav/io/map_session.hpp"

namespace sparse_nav::io {
namespace {

using core::Pose2;
using core::testing::Segment;

std::vector<Segment> corridorWorld() {
  std::vector<Segment> w;
  core::testing::addBox(w, {-8.0, -5.0}, {8.0, 5.0});
  core::testing::addBox(w, {-5.0, -2.0}, {5.0, 2.0});  // a block: the robot circles it
  core::testing::addBox(w, {-7.5, 3.0}, {-6.8, 3.6});
  core::testing::addBox(w, {6.0, -4.6}, {6.6, -3.8});
  return w;
}

/// Two laps round the block, 0.1 m apart: the second lap closes loops to the first.
std::vector<Pose2> twoLaps() {
  std::vector<Pose2> out;
  const int n = 300;
  for (int i = 0; i < 2 * n; ++i) {
    const double t = 2.0 * M_PI * i / n;
    out.push_back({6.5 * std::cos(t), 3.5 * std::sin(t), t + M_PI / 2.0});
  }
  return out;
}

/// Odometry with a scale error and a heading drift, in a frame of its own.
std::vector<Pose2> odometryOf(const std::vector<Pose2>& truth, const Pose2& start) {
  std::vector<Pose2> out{start};
  for (std::size_t k = 1; k < truth.size(); ++k) {
    Pose2 inc = Pose2::between(truth[k - 1], truth[k]);
    inc.x *= 1.04;
    inc.yaw += 0.006;
    out.push_back(out.back() * inc);
  }
  return out;
}

struct Session {
  core::Mapper mapper{core::MapperConfig()};
  core::BatchPass record;
};

void mapScans(Session& s, const std::vector<core::LaserScan>& scans,
              const std::vector<Pose2>& odometry, std::size_t from, std::size_t to) {
  for (std::size_t k = from; k < to; ++k) {
    const core::ScanUpdate up = s.mapper.processScan(scans[k], odometry[k]);
    s.record.record(scans[k], up, odometry[k], s.mapper);
  }
}

core::BatchPassResult optimize(const Session& s) {
  const core::MapperConfig& c = s.mapper.config();
  const core::OdometryNoiseAlphas noise =
      s.mapper.odometryNoise().odometryOnly(c.info_floor_xy, c.info_floor_yaw);
  return s.record.run(c, &noise);
}

TEST(MapContinue, TwoSessionsOptimizeAsWellAsOneRun) {
  const std::vector<Segment> world = corridorWorld();
  const std::vector<Pose2> truth = twoLaps();
  std::mt19937 rng(5);
  std::vector<core::LaserScan> scans;
  for (std::size_t k = 0; k < truth.size(); ++k)
    scans.push_back(core::testing::scanAt(world, truth[k], 0.1 * static_cast<double>(k), rng));
  const std::vector<Pose2> odometry = odometryOf(truth, Pose2());
  const std::size_t half = truth.size() / 2 + 17;

  Session whole;
  whole.mapper.setPose(truth[0]);
  mapScans(whole, scans, odometry, 0, truth.size());
  const core::BatchPassResult one = optimize(whole);

  // Session 1, saved through the file's bytes.
  Session first;
  first.mapper.setPose(truth[0]);
  mapScans(first, scans, odometry, 0, half);
  const MapFile saved =
      deserializeMapFile(serializeMapFile(mapFileOf(first.mapper, &first.record)), "session 1");
  ASSERT_EQ(saved.scans.size(), half);
  ASSERT_TRUE(saved.robot_pose);

  // Session 2: a new process; its odometry starts anew in another frame.
  Session second;
  const SessionStart start = continueMapping(saved, std::nullopt, second.mapper, second.record);
  EXPECT_EQ(start.source, "saved pose");
  std::vector<Pose2> odometry2 = odometry;
  const Pose2 other_frame(40.0, -12.0, 2.0);
  for (std::size_t k = half; k < odometry2.size(); ++k) odometry2[k] = other_frame * odometry[k];
  mapScans(second, scans, odometry2, half, truth.size());
  ASSERT_EQ(second.record.size(), truth.size());
  const std::vector<core::RecordedScan> record = second.record.recordedScans();
  EXPECT_FALSE(record[half - 1].batch.odometry_restart);
  EXPECT_TRUE(record[half].batch.odometry_restart);
  EXPECT_FALSE(record[half + 1].batch.odometry_restart);
  // The old map was mapped on (registered against, not started again).
  EXPECT_GE(second.mapper.map().size(), saved.map.points.size());
  const core::BatchPassResult two = optimize(second);
  ASSERT_EQ(two.result.poses.size(), truth.size());
  EXPECT_EQ(two.map->trajectory().size(), truth.size());

  const double ate_one = core::computeAte(one.result.poses, truth).rmse_m;
  const double ate_two = core::computeAte(two.result.poses, truth).rmse_m;
  EXPECT_LT(ate_one, 0.1);
  EXPECT_LE(ate_two, 1.1 * ate_one + 0.005) << "one run " << ate_one << " m";

  std::printf("ATE (m): one run %.4f, two sessions %.4f\n", ate_one, ate_two);
}

TEST(MapContinue, TheStartPoseRule) {
  MapFile f;
  EXPECT_EQ(sessionStart(f, std::nullopt).source, "global search");
  EXPECT_FALSE(sessionStart(f, std::nullopt).pose);
  f.robot_pose = Pose2(1.0, 2.0, 0.5);
  EXPECT_EQ(sessionStart(f, std::nullopt).pose->x, 1.0);
  EXPECT_EQ(sessionStart(f, Pose2(-3.0, 0.0, 0.0)).source, "initial_pose");
  EXPECT_EQ(sessionStart(f, Pose2(-3.0, 0.0, 0.0)).pose->x, -3.0);
}

TEST(MapContinue, AVersion1FileContinuesWithAGlobalSearch) {
  const MapFile old =
      loadMapFile(std::string(SPARSE_NAV_SOURCE_DIR) + "/test/data/map_v1_flat.snavmap");
  core::Mapper mapper{core::MapperConfig()};
  core::BatchPass record;
  const SessionStart start = continueMapping(old, std::nullopt, mapper, record);
  EXPECT_EQ(start.source, "global search");
  EXPECT_EQ(mapper.map().size(), old.map.points.size());
  EXPECT_EQ(mapper.trackingState(), core::TrackingState::kLost);  // searching
  EXPECT_EQ(record.size(), 0u);
}

}  // namespace
}  // namespace sparse_nav::io
