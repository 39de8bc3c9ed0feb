// Core scan -> LaserScan (ros/scan_messages.hpp, carmen_to_bag), no roscore: the message gives
// the reader's beams and readings, and the bridge's projection (projectScan) drops what the
// CARMEN path (core::scanToPoints) drops.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "sparse_nav/core/common/scan_points.hpp"
#include "sparse_nav/io/log_reader.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/scan_messages.hpp"
#include "sparse_nav/ros/scan_projection.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;

/// A CARMEN log with one FLASER line of n beams (readings 1..7 m), laser 0.25 m ahead.
std::string flaserLog(int n) {
  std::string line = "PARAM robot_frontlaser_offset 0.25\nFLASER " + std::to_string(n);
  for (int i = 0; i < n; ++i) line += " " + std::to_string(1 + i % 7);
  return line + " 1 2 0.3 1.5 2.5 0.4 12.5 host 12.5\n";
}

core::LaserScan readFirstScan(const std::string& log) {
  auto reader = io::openLogFromString(log, "test.log");
  io::LogRecord record;
  EXPECT_TRUE(reader->next(record));
  return record.scan;
}

TEST(ScanMessages, BeamAnglesAreTheReadersWithinFloat32) {
  for (const int n : {180, 181, 360, 361, 682}) {
    const core::LaserScan scan = readFirstScan(flaserLog(n));
    ASSERT_EQ(static_cast<int>(scan.ranges.size()), n);
    const sensor_msgs::LaserScan msg = conv::toLaserScanMsg(scan, "laser");
    EXPECT_EQ(conv::checkLaserScan(msg), "") << n;
    EXPECT_EQ(msg.header.frame_id, "laser");
    EXPECT_NEAR(msg.header.stamp.toSec(), 12.5, 1e-9);
    ASSERT_EQ(msg.ranges.size(), scan.ranges.size());
    for (int i = 0; i < n; ++i) {
      const double core_angle = scan.angle_min + i * scan.angle_increment;
      const double msg_angle =
          static_cast<double>(msg.angle_min) + i * static_cast<double>(msg.angle_increment);
      EXPECT_NEAR(msg_angle, core_angle, 2e-7) << n << " beams, beam " << i;
    }
    const double last =
        static_cast<double>(msg.angle_min) + (n - 1) * static_cast<double>(msg.angle_increment);
    EXPECT_NEAR(msg.angle_max, last, 1e-6) << "angle_max is the last beam's angle";
    // CARMEN's conventions survive: 180 beams cover [-90, +89] deg, 181 beams [-90, +90] deg.
    if (n == 180) {
      EXPECT_NEAR(msg.angle_max, M_PI / 2 - M_PI / 180, 1e-6);
    }
    if (n == 181) {
      EXPECT_NEAR(msg.angle_max, M_PI / 2, 1e-6);
    }
  }
}

TEST(ScanMessages, ReadingsAreCopiedAndDroppedAsTheOfflinePathDrops) {
  // NaN, inf, a negative reading, SICK no-return codes (>= 80 m: range_max) and a 50 m reading
  // (beyond the SLAM's 40 m window, kept by the reader).
  core::LaserScan scan = readFirstScan(flaserLog(180));
  scan.ranges[0] = std::numeric_limits<float>::quiet_NaN();
  scan.ranges[1] = std::numeric_limits<float>::infinity();
  scan.ranges[2] = -1.0f;
  scan.ranges[3] = 81.91f;
  scan.ranges[4] = 80.0f;
  scan.ranges[5] = 50.0f;
  scan.ranges[6] = 0.01f;
  const sensor_msgs::LaserScan msg = conv::toLaserScanMsg(scan, "laser");
  EXPECT_FLOAT_EQ(msg.range_max, 80.0f);
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    if (std::isnan(scan.ranges[i]))
      EXPECT_TRUE(std::isnan(msg.ranges[i]));
    else
      EXPECT_EQ(msg.ranges[i], scan.ranges[i]) << i;
  }

  const core::ScanPointsConfig config;
  core::LaserScan at_origin = scan;  // the bridge works in the laser frame
  at_origin.laser_in_base = core::Pose2();
  const core::ScanPoints direct = core::scanToPoints(at_origin, config);
  const core::ScanPoints via_msg = core::scanToPoints(conv::fromMsg(msg), config);
  EXPECT_EQ(via_msg.stats.valid, direct.stats.valid);
  EXPECT_EQ(via_msg.stats.nan_or_inf, direct.stats.nan_or_inf);
  EXPECT_EQ(via_msg.stats.below_min, direct.stats.below_min);
  EXPECT_EQ(via_msg.stats.max_range, direct.stats.max_range);
  EXPECT_EQ(direct.stats.max_range, 3u) << "81.91, 80 (no return) and 50 m (outside 40 m)";
  EXPECT_EQ(direct.stats.below_min, 2u);
  ASSERT_EQ(via_msg.points.size(), direct.points.size());
  for (std::size_t i = 0; i < direct.points.size(); ++i)
    EXPECT_LT((via_msg.points[i] - direct.points[i]).norm(), 1e-5) << i;

  // The bridge's projection keeps exactly the same readings, at the same points.
  conv::ScanProjectionConfig projection;
  projection.min_range = config.min_range;
  projection.max_range = config.max_range;
  const conv::ProjectedScan projected =
      conv::projectScan(msg, tf2::Transform::getIdentity(), projection);
  EXPECT_EQ(projected.stats.valid, direct.stats.valid);
  EXPECT_EQ(projected.stats.nan_or_inf, direct.stats.nan_or_inf);
  EXPECT_EQ(projected.stats.below_min, direct.stats.below_min);
  EXPECT_EQ(projected.stats.max_range, direct.stats.max_range);
  ASSERT_EQ(projected.points.size(), via_msg.points.size());
  for (std::size_t i = 0; i < via_msg.points.size(); ++i)
    EXPECT_EQ(projected.points[i].head<2>(), via_msg.points[i]) << i;
}

}  // namespace
}  // namespace sparse_nav
