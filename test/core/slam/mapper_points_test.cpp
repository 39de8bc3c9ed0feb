// Mapper::processPoints (the ROS entry point: base-frame points + sensor origin) against
// Mapper::processScan on the bundled Intel log: both share one code path after the
// scan-to-points step, so the trajectories and maps must be identical, bit for bit.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/io/log_reader.hpp"

namespace sparse_nav::core {
namespace {

const std::string kData = std::string(SPARSE_NAV_SOURCE_DIR) + "/data/";

TEST(MapperPoints, SameTrajectoryAsProcessScanOnIntel) {
  const MapperConfig config;
  Mapper by_scan(config), by_points(config);
  auto reader = io::openLog(kData + "intel-odom.log.gz");
  io::LogRecord r;
  std::size_t n = 0, registered = 0;
  while (reader->next(r)) {
    const std::optional<Pose2> odom =
        r.has_odometry ? std::optional<Pose2>(r.odometry) : std::nullopt;
    const ScanUpdate a = by_scan.processScan(r.scan, odom);
    const ScanPoints sp = scanToPoints(r.scan, config.scan);
    const ScanUpdate b =
        by_points.processPoints(sp.points, sp.sensor_origin, r.scan.stamp, odom, sp.no_return_ends);
    ASSERT_EQ(a.status, b.status) << "scan " << n;
    ASSERT_EQ(a.pose.x, b.pose.x) << "scan " << n;
    ASSERT_EQ(a.pose.y, b.pose.y) << "scan " << n;
    ASSERT_EQ(a.pose.yaw, b.pose.yaw) << "scan " << n;
    ASSERT_EQ(a.inserted, b.inserted) << "scan " << n;
    ASSERT_EQ(a.valid_points, b.valid_points) << "scan " << n;
    EXPECT_EQ(b.filter.valid, sp.points.size());
    if (a.status == ScanUpdate::Status::kRegistered) ++registered;
    ++n;
  }
  EXPECT_EQ(n, 910u);
  EXPECT_GT(registered, 800u);  // the comparison covers real registrations, not only priors
  ASSERT_EQ(by_scan.trajectory().size(), by_points.trajectory().size());
  EXPECT_EQ(by_scan.map().size(), by_points.map().size());
  const MapSnapshot sa = by_scan.snapshot(), sb = by_points.snapshot();
  ASSERT_EQ(sa.points.size(), sb.points.size());
  for (std::size_t i = 0; i < sa.points.size(); ++i) {
    EXPECT_EQ(sa.points[i].x, sb.points[i].x);
    EXPECT_EQ(sa.points[i].y, sb.points[i].y);
  }
  EXPECT_EQ(sa.free_cells, sb.free_cells);  // no-return beams clear the same free space
}

TEST(MapperPoints, DropsAndCountsNonFiniteAndOutOfWindowPoints) {
  MapperConfig config;
  config.scan.min_range = 0.1;
  config.scan.max_range = 10.0;
  Mapper mapper(config);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<Eigen::Vector2d> points = {
      {nan, 1.0}, {1.0, inf}, {0.55, 0.0} /* 0.05 m from the sensor */, {20.0, 0.0}};
  for (int i = 0; i < 30; ++i) points.emplace_back(3.0, -1.5 + 0.1 * i);  // a wall
  const ScanUpdate up = mapper.processPoints(points, {0.5, 0.0}, 1.0, std::nullopt);
  EXPECT_EQ(up.filter.nan_or_inf, 2u);
  EXPECT_EQ(up.filter.below_min, 1u);
  EXPECT_EQ(up.filter.max_range, 1u);
  EXPECT_EQ(up.filter.valid, 30u);
  EXPECT_EQ(up.valid_points, 30);
  EXPECT_EQ(up.status, ScanUpdate::Status::kFirst);
  EXPECT_GT(up.inserted, 0);
  EXPECT_EQ(mapper.counters().filter.nan_or_inf, 2u);

  // An empty cloud keeps the prior and counts as too few points; a NaN origin is ignored.
  const ScanUpdate empty = mapper.processPoints({}, {nan, 0.0}, 2.0, std::nullopt);
  EXPECT_EQ(empty.status, ScanUpdate::Status::kTooFewPoints);
  EXPECT_TRUE(empty.pose.isFinite());
}

/// Points of a laser at `origin` (base frame, facing `yaw`) seeing a 180 deg half of a square
/// room of half-size 4 m around the base at `base` (world).
SensorPoints halfRoom(const Pose2& base, const Eigen::Vector2d& origin, double yaw) {
  SensorPoints s;
  s.sensor_origin = origin;
  const Eigen::Vector2d o = base.transform(origin);
  for (int i = 0; i <= 180; ++i) {
    const double a = base.yaw + yaw - M_PI / 2 + i * M_PI / 180;
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    double t = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 2; ++k)
      if (std::abs(d[k]) > 1e-9) t = std::min(t, ((d[k] > 0 ? 4.0 : -4.0) - o[k]) / d[k]);
    s.points.push_back(base.inverse().transform(o + t * d));
  }
  return s;
}

TEST(MapperPoints, SeveralLasersRegisterTogether) {
  Mapper mapper{MapperConfig()};
  const Eigen::Vector2d front(0.3, 0.0), rear(-0.25, 0.05);
  const ScanUpdate first = mapper.processPoints(
      {halfRoom(Pose2(), front, 0.0), halfRoom(Pose2(), rear, M_PI)}, 0.0, Pose2());
  EXPECT_EQ(first.status, ScanUpdate::Status::kFirst);
  EXPECT_EQ(first.valid_points, 2 * 181);
  bool behind = false, ahead = false;
  for (const auto& p : mapper.map().points()) {
    behind = behind || p.position.x() < -3.9;
    ahead = ahead || p.position.x() > 3.9;
  }
  EXPECT_TRUE(behind && ahead) << "both lasers' points are in the map";
  // The robot moved 0.2 m; odometry says 0.25 m: the registration corrects it.
  const Pose2 truth(0.2, 0.05, 0.05);
  const ScanUpdate next = mapper.processPoints(
      {halfRoom(truth, front, 0.0), halfRoom(truth, rear, M_PI)}, 0.1, Pose2(0.25, 0.05, 0.05));
  EXPECT_EQ(next.status, ScanUpdate::Status::kRegistered);
  EXPECT_NEAR(next.pose.x, truth.x, 0.02);
  EXPECT_NEAR(next.pose.y, truth.y, 0.02);
}

}  // namespace
}  // namespace sparse_nav::core
