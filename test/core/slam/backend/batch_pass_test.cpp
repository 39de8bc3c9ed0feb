// core::BatchPass: the record of a mapping run, its correction and rebuild, and adopt() (the
// Slam nodelet's ~optimize while the front end goes on).

#include "sparse_nav/core/slam/backend/batch_pass.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "room_lap.hpp"
#include "sparse_nav/core/common/scan_points.hpp"
#include "synthetic_world.hpp"

namespace sparse_nav::core {
namespace {

using testing::Segment;

using testing::lap;
using testing::odometryOf;
using testing::roomWorld;

std::vector<SensorPoints> sensorsOf(const LaserScan& scan, const MapperConfig& config) {
  const ScanPoints sp = scanToPoints(scan, config.scan);
  return {SensorPoints{sp.points, sp.sensor_origin, sp.no_return_ends}};
}

struct Recorded {
  std::vector<LaserScan> scans;
  std::vector<Pose2> odometry;
};

Recorded recordedLap() {
  const std::vector<Segment> world = roomWorld();
  const std::vector<Pose2> truth = lap();
  Recorded r;
  r.odometry = odometryOf(truth);
  std::mt19937 rng(3);
  for (std::size_t k = 0; k < truth.size(); ++k)
    r.scans.push_back(testing::scanAt(world, truth[k], 0.1 * static_cast<double>(k), rng));
  return r;
}

TEST(BatchPass, ScanAndPointsRecordsGiveTheSameResult) {
  const Recorded lap = recordedLap();
  const MapperConfig config;
  Mapper by_scan(config), by_points(config);
  BatchPass scans, points;
  for (std::size_t k = 0; k < lap.scans.size(); ++k) {
    const ScanUpdate a = by_scan.processScan(lap.scans[k], lap.odometry[k]);
    scans.record(lap.scans[k], a, lap.odometry[k], by_scan);
    const std::vector<SensorPoints> s = sensorsOf(lap.scans[k], config);
    const ScanUpdate b = by_points.processPoints(s, lap.scans[k].stamp, lap.odometry[k]);
    points.record(s, lap.scans[k].stamp, b, lap.odometry[k], by_points);
  }
  ASSERT_EQ(scans.size(), lap.scans.size());
  EXPECT_GT(scans.memoryBytes(), lap.scans.size() * 1000);
  const BatchPassResult a = scans.run(config);
  const BatchPassResult b = points.run(config);
  ASSERT_TRUE(a.map && b.map);
  EXPECT_EQ(a.scans, lap.scans.size());
  ASSERT_EQ(a.result.poses.size(), b.result.poses.size());
  for (std::size_t k = 0; k < a.result.poses.size(); ++k) {
    EXPECT_NEAR(a.result.poses[k].x, b.result.poses[k].x, 1e-9) << k;
    EXPECT_NEAR(a.result.poses[k].yaw, b.result.poses[k].yaw, 1e-9) << k;
  }
  EXPECT_EQ(a.map->map().size(), b.map->map().size());
  EXPECT_EQ(a.map->trajectory().size(), lap.scans.size());
}

/// A recorded LaserScan's batch points and normals are made when read (not stored): exactly
/// the ICP-subsampled points of the scan and their normals from the full scan, with the settings
/// of the mapper that recorded it, through every accessor; a record restored from those (a saved
/// map's, stored) reads the same, and holds the points the derived record does not.
TEST(BatchPass, ARecordedScansPointsAreDerivedExactly) {
  const Recorded lap = recordedLap();
  MapperConfig config;
  config.icp_subsample = 0.11;  // not the defaults: the recording mapper's settings count
  config.normal_radius = 0.4;
  Mapper mapper(config);
  BatchPass record;
  for (std::size_t k = 0; k < lap.scans.size(); ++k)
    record.record(lap.scans[k], mapper.processScan(lap.scans[k], lap.odometry[k]), lap.odometry[k],
                  mapper);
  const std::vector<RecordedScan> all = record.recordedScans();
  BatchPass restored;
  restored.restore(all);
  std::size_t points = 0;
  for (std::size_t k = 0; k < lap.scans.size(); ++k) {
    const ScanPoints sp = scanToPoints(lap.scans[k], config.scan);
    std::vector<Eigen::Vector2d> normals, want_points, want_normals;
    estimateScanNormals(sp.points, sp.sensor_origin, config.normal_radius, 6, normals);
    for (const int i : voxelSubsample(sp.points, config.icp_subsample)) {
      want_points.push_back(sp.points[static_cast<std::size_t>(i)]);
      want_normals.push_back(normals[static_cast<std::size_t>(i)]);
    }
    ASSERT_GT(want_points.size(), 20u);
    ASSERT_LT(want_points.size(), sp.points.size());  // subsampled
    for (const BatchScan& b :
         {record.scan(k), record.recordedScan(k).batch, all[k].batch, restored.scan(k)}) {
      ASSERT_EQ(b.points, want_points) << k;
      ASSERT_EQ(b.normals, want_normals) << k;
    }
    EXPECT_EQ(record.scan(k).pose.x, record.poses()[k].x);
    points += want_points.size();
  }
  // The derived record holds no points: the restored one holds 32 bytes a point more (less a
  // few kB: its vectors were reserved, the record's grew).
  EXPECT_GT(restored.memoryBytes(), record.memoryBytes() + 30 * points);
  EXPECT_THROW(record.scan(lap.scans.size()), std::out_of_range);
  // The same loop closure and rebuild from either.
  const BatchPassResult a = record.run(config), b = restored.run(config);
  ASSERT_EQ(a.result.poses.size(), b.result.poses.size());
  for (std::size_t k = 0; k < a.result.poses.size(); ++k) {
    EXPECT_EQ(a.result.poses[k].x, b.result.poses[k].x) << k;
    EXPECT_EQ(a.result.poses[k].yaw, b.result.poses[k].yaw) << k;
  }
}

TEST(BatchPass, RunOnAPrefixThenAdoptTheScansOfTheMeantime) {
  const Recorded lap = recordedLap();
  const MapperConfig config;
  Mapper front(config);
  BatchPass live;
  const std::size_t n = 120;  // corrected; the rest arrive "during" the pass
  for (std::size_t k = 0; k < n; ++k) {
    const std::vector<SensorPoints> s = sensorsOf(lap.scans[k], config);
    live.record(s, lap.scans[k].stamp, front.processPoints(s, lap.scans[k].stamp, lap.odometry[k]),
                lap.odometry[k], front);
  }
  const BatchPass copy = live;  // what ~optimize runs on, outside the lock
  BatchPassResult result = copy.run(config);
  ASSERT_EQ(result.scans, n);
  const std::size_t m = lap.scans.size() - 10;
  for (std::size_t k = n; k < m; ++k) {
    const std::vector<SensorPoints> s = sensorsOf(lap.scans[k], config);
    live.record(s, lap.scans[k].stamp, front.processPoints(s, lap.scans[k].stamp, lap.odometry[k]),
                lap.odometry[k], front);
  }
  EXPECT_EQ(copy.size(), n);  // the copy did not see the later scans
  const std::vector<Pose2> front_poses = front.trajectory();
  const Pose2 correction = live.adopt(result, front);
  Mapper& adopted = *result.map;
  ASSERT_EQ(adopted.trajectory().size(), m);
  EXPECT_EQ(result.scans, m);
  // The corrected scans keep the pass's poses; the later ones moved by the last correction.
  for (std::size_t k = 0; k < n; ++k)
    EXPECT_NEAR(adopted.trajectory()[k].x, result.result.poses[k].x, 1e-12);
  for (std::size_t k = n; k < m; ++k) {
    const Pose2 expected = correction * front_poses[k];
    EXPECT_NEAR(adopted.trajectory()[k].x, expected.x, 1e-9) << k;
    EXPECT_NEAR(adopted.trajectory()[k].y, expected.y, 1e-9) << k;
  }
  const Pose2 expected_pose = correction * front.pose();
  EXPECT_NEAR(adopted.pose().x, expected_pose.x, 1e-9);
  EXPECT_NEAR(adopted.pose().yaw, expected_pose.yaw, 1e-9);
  EXPECT_EQ(adopted.odometryNoise().samples(), front.odometryNoise().samples());
  // The adopted map tracks on: the remaining scans register, next to the front end's poses
  // (moved by the correction).
  for (std::size_t k = m; k < lap.scans.size(); ++k) {
    const std::vector<SensorPoints> s = sensorsOf(lap.scans[k], config);
    const ScanUpdate up = adopted.processPoints(s, lap.scans[k].stamp, lap.odometry[k]);
    EXPECT_EQ(up.status, ScanUpdate::Status::kRegistered) << k;
    const ScanUpdate f = front.processPoints(s, lap.scans[k].stamp, lap.odometry[k]);
    const Pose2 moved = correction * f.pose;
    EXPECT_LT(std::hypot(up.pose.x - moved.x, up.pose.y - moved.y), 0.1) << k;
  }
  // A second pass starts from the adopted poses.
  const BatchPassResult again = live.run(config);
  EXPECT_EQ(again.scans, m);
}

/// The offline tool's rebuild: a map without a nearest-point field (field.with_nearest false)
/// is the same map (points, normals, keyframes, free space) as with one, with forget_seen_through
/// off and on (the static room forgets nothing, so removeMapPoints is not reached here), holds no
/// field, and refuses a scan to register; a field with scores but no nearest lookup is refused.
TEST(BatchPass, ARebuildWithoutAFieldIsTheSameMap) {
  const Recorded lap = recordedLap();
  for (const bool forget : {false, true}) {
    MapperConfig config;
    config.forget_seen_through = forget;
    Mapper front(config);
    BatchPass record;
    for (std::size_t k = 0; k < lap.scans.size(); ++k)
      record.record(lap.scans[k], front.processScan(lap.scans[k], lap.odometry[k]), lap.odometry[k],
                    front);
    MapperConfig bare = config;
    bare.field.with_scores = false;
    bare.field.with_nearest = false;
    const BatchPassResult a = record.run(config);
    const BatchPassResult b = record.run(bare);
    ASSERT_TRUE(a.map && b.map);
    EXPECT_GT(a.map->field().memoryBytes(), 0u);
    EXPECT_EQ(b.map->field().memoryBytes(), 0u);
    EXPECT_TRUE(b.map->field().nearest().empty());
    EXPECT_LT(b.map->memoryBytes(), a.map->memoryBytes());
    ASSERT_EQ(a.result.poses.size(), b.result.poses.size());
    for (std::size_t k = 0; k < a.result.poses.size(); ++k)
      ASSERT_TRUE(a.result.poses[k].x == b.result.poses[k].x &&
                  a.result.poses[k].y == b.result.poses[k].y &&
                  a.result.poses[k].yaw == b.result.poses[k].yaw)
          << k;
    const MapSnapshot sa = a.map->snapshot(), sb = b.map->snapshot();
    ASSERT_GT(sa.points.size(), 100u);
    ASSERT_EQ(sa.points.size(), sb.points.size());
    for (std::size_t i = 0; i < sa.points.size(); ++i)
      ASSERT_TRUE(sa.points[i].x == sb.points[i].x && sa.points[i].y == sb.points[i].y &&
                  sa.points[i].local_x == sb.points[i].local_x &&
                  sa.points[i].normal_x == sb.points[i].normal_x &&
                  sa.points[i].normal_y == sb.points[i].normal_y &&
                  sa.points[i].keyframe == sb.points[i].keyframe)
          << i;
    EXPECT_EQ(sa.free_cells, sb.free_cells);
    EXPECT_EQ(sa.keyframes.size(), sb.keyframes.size());
    EXPECT_EQ(a.map->counters().forgotten, b.map->counters().forgotten);
    EXPECT_THROW(b.map->processScan(lap.scans[0], lap.odometry[0]), std::logic_error);
  }
  MapperConfig scores_only;
  scores_only.field.with_nearest = false;  // with_scores stays true
  EXPECT_NE(scores_only.validate().find("with_nearest"), std::string::npos);
  EXPECT_THROW(Mapper{scores_only}, std::invalid_argument);
}

TEST(BatchPass, EmptyAndClear) {
  BatchPass b;
  EXPECT_TRUE(b.empty());
  const BatchPassResult r = b.run(MapperConfig());
  EXPECT_EQ(r.scans, 0u);
  ASSERT_TRUE(r.map);
  EXPECT_EQ(r.map->map().size(), 0u);
  Mapper front{MapperConfig()};
  BatchPassResult none;
  EXPECT_NEAR(b.adopt(none, front).x, 0.0, 0.0);
}

}  // namespace
}  // namespace sparse_nav::core
