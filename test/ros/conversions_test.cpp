// Round trips of the ROS <-> core conversions (no roscore needed).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/scan_projection.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;

void expectPoseNear(const core::Pose2& a, const core::Pose2& b, double tol = 1e-9) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(core::normalizeAngle(a.yaw - b.yaw), 0.0, tol);
}

TEST(Conversions, TimeRoundTrip) {
  const ros::Time t(1234567, 891011121);
  EXPECT_NEAR(conv::toSeconds(t), 1234567.891011121, 1e-6);
  const ros::Time back = conv::toRosTime(conv::toSeconds(t));
  EXPECT_NEAR((back - t).toSec(), 0.0, 1e-6);
  EXPECT_EQ(conv::toRosTime(-1.0), ros::Time(0, 0));
  EXPECT_EQ(conv::toRosTime(std::numeric_limits<double>::quiet_NaN()), ros::Time(0, 0));
}

TEST(Conversions, PoseRoundTrips) {
  for (const core::Pose2& p : {core::Pose2(0, 0, 0), core::Pose2(1.5, -2.25, 0.7),
                               core::Pose2(-3, 4, -3.1), core::Pose2(0.1, 0.2, M_PI)}) {
    expectPoseNear(conv::fromTransformMsg(conv::toTransformMsg(p)), p);
    expectPoseNear(conv::fromTf2(conv::toTf2(p)), p);
    expectPoseNear(conv::fromPoseMsg(conv::toPoseMsg(p)), p);
  }
}

TEST(Conversions, Tf2CompositionMatchesPose2) {
  const core::Pose2 a(1, 2, 0.5), b(-0.3, 0.4, -1.2);
  expectPoseNear(conv::fromTf2(conv::toTf2(a) * conv::toTf2(b)), a * b);
  expectPoseNear(conv::fromTf2(conv::toTf2(a).inverse()), a.inverse());
}

TEST(Conversions, LaserScanFromMsg) {
  sensor_msgs::LaserScan msg;
  msg.header.stamp = ros::Time(10, 500000000);
  msg.angle_min = -1.0f;
  msg.angle_increment = 0.5f;
  msg.angle_max = 0.5f;
  msg.range_min = 0.1f;
  msg.range_max = 30.0f;
  msg.ranges = {1.0f, 2.0f, std::numeric_limits<float>::quiet_NaN(), 4.0f};
  EXPECT_EQ(conv::checkLaserScan(msg), "");
  const core::LaserScan s = conv::fromMsg(msg);
  EXPECT_NEAR(s.stamp, 10.5, 1e-9);
  EXPECT_DOUBLE_EQ(s.angle_min, -1.0);
  EXPECT_DOUBLE_EQ(s.angle_increment, 0.5);
  EXPECT_DOUBLE_EQ(s.range_min, 0.1f);
  EXPECT_DOUBLE_EQ(s.range_max, 30.0);
  ASSERT_EQ(s.ranges.size(), 4u);
  EXPECT_TRUE(std::isnan(s.ranges[2]));
  expectPoseNear(s.laser_in_base, core::Pose2());
}

TEST(Conversions, CheckLaserScanRejectsMismatches) {
  sensor_msgs::LaserScan msg;
  msg.angle_min = -1.0f;
  msg.angle_increment = 0.01f;
  msg.angle_max = 1.0f;
  msg.range_min = 0.1f;
  msg.range_max = 30.0f;
  msg.ranges.assign(201, 1.0f);
  EXPECT_EQ(conv::checkLaserScan(msg), "");
  msg.ranges.assign(200, 1.0f);  // angle_max one increment beyond the last beam: accepted
  EXPECT_EQ(conv::checkLaserScan(msg), "");
  msg.ranges.assign(150, 1.0f);
  EXPECT_NE(conv::checkLaserScan(msg), "");
  msg.ranges.clear();  // empty: consistent, just no points
  EXPECT_EQ(conv::checkLaserScan(msg), "");
  msg.ranges.assign(201, 1.0f);
  msg.intensities.assign(10, 1.0f);
  EXPECT_NE(conv::checkLaserScan(msg), "");
  msg.intensities.clear();
  msg.angle_increment = 0.0f;
  EXPECT_NE(conv::checkLaserScan(msg), "");
  msg.angle_increment = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(conv::checkLaserScan(msg), "");
  msg.angle_increment = 0.01f;
  msg.range_max = 0.05f;
  EXPECT_NE(conv::checkLaserScan(msg), "");
}

TEST(Conversions, PointCloudRoundTrip) {
  const std::vector<Eigen::Vector2d> points = {{1.0, 2.0}, {-3.5, 0.25}, {0.0, -7.0}};
  sensor_msgs::PointCloud2 cloud;
  conv::toPointCloud2(points, cloud);
  EXPECT_EQ(cloud.width, 3u);
  EXPECT_EQ(cloud.height, 1u);
  EXPECT_EQ(cloud.fields.size(), 3u);
  EXPECT_EQ(cloud.fields[2].name, "z");
  std::vector<Eigen::Vector2d> back;
  std::string error;
  ASSERT_TRUE(conv::fromPointCloud2(cloud, back, &error)) << error;
  ASSERT_EQ(back.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) EXPECT_TRUE(back[i].isApprox(points[i], 1e-6));

  sensor_msgs::PointCloud2 empty;
  conv::toPointCloud2({}, empty);
  ASSERT_TRUE(conv::fromPointCloud2(empty, back));
  EXPECT_TRUE(back.empty());
}

TEST(Conversions, PointCloudRejectsBadLayouts) {
  sensor_msgs::PointCloud2 cloud;
  conv::toPointCloud2({{1.0, 2.0}, {3.0, 4.0}}, cloud);
  std::vector<Eigen::Vector2d> back;
  sensor_msgs::PointCloud2 truncated = cloud;
  truncated.data.resize(truncated.data.size() - 1);
  EXPECT_FALSE(conv::fromPointCloud2(truncated, back));
  sensor_msgs::PointCloud2 no_y = cloud;
  no_y.fields[1].name = "intensity";
  std::string error;
  EXPECT_FALSE(conv::fromPointCloud2(no_y, back, &error));
  EXPECT_NE(error.find("x and y"), std::string::npos);
}

TEST(Conversions, OccupancyGrid) {
  core::OccupancyGridData grid;
  grid.width = 3;
  grid.height = 2;
  grid.resolution = 0.05;
  grid.origin_x = -1.0;
  grid.origin_y = 2.5;
  grid.cells = {-1, 0, 100, 0, 0, -1};
  nav_msgs::OccupancyGrid msg;
  conv::toOccupancyGridMsg(grid, msg);
  EXPECT_EQ(msg.info.width, 3u);
  EXPECT_EQ(msg.info.height, 2u);
  EXPECT_FLOAT_EQ(msg.info.resolution, 0.05f);
  expectPoseNear(conv::fromPoseMsg(msg.info.origin), core::Pose2(-1.0, 2.5, 0.0));
  ASSERT_EQ(msg.data.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(msg.data[i], grid.cells[i]);
}

TEST(Conversions, ViewpointCloudRoundTrip) {
  const std::vector<Eigen::Vector3d> points = {{1.0, 2.0, 0.3}, {-3.5, 0.25, 0.3}};
  sensor_msgs::PointCloud2 cloud;
  conv::toViewpointCloud2(points, Eigen::Vector3d(0.2, -0.1, 0.3), cloud);
  ASSERT_EQ(cloud.fields.size(), 6u);
  EXPECT_EQ(cloud.fields[3].name, "vp_x");
  std::vector<Eigen::Vector2d> back;
  std::string error;
  ASSERT_TRUE(conv::fromPointCloud2(cloud, back, &error)) << error;
  ASSERT_EQ(back.size(), 2u);
  EXPECT_TRUE(back[1].isApprox(Eigen::Vector2d(-3.5, 0.25), 1e-6));
  Eigen::Vector2d vp;
  ASSERT_TRUE(conv::viewpointOf(cloud, vp));
  EXPECT_TRUE(vp.isApprox(Eigen::Vector2d(0.2, -0.1), 1e-6));
  sensor_msgs::PointCloud2 plain, empty;
  conv::toPointCloud2({{1.0, 2.0}}, plain);
  EXPECT_FALSE(conv::viewpointOf(plain, vp));  // no vp fields: the caller uses the base origin
  conv::toViewpointCloud2({}, Eigen::Vector3d(0.2, -0.1, 0.3), empty);
  EXPECT_FALSE(conv::viewpointOf(empty, vp));
}

sensor_msgs::LaserScan fourBeams() {
  sensor_msgs::LaserScan msg;
  msg.header.frame_id = "laser";
  msg.angle_min = 0.0f;
  msg.angle_increment = static_cast<float>(M_PI / 2);
  msg.angle_max = static_cast<float>(3 * M_PI / 2);
  msg.range_min = 0.1f;
  msg.range_max = 10.0f;
  msg.ranges = {1.0f, 2.0f, 3.0f, 4.0f};
  return msg;
}

TEST(ScanProjection, ClassifiesEveryReading) {
  sensor_msgs::LaserScan msg = fourBeams();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  msg.ranges = {nan, inf, 0.05f, 10.0f, 2.0f, 9.0f, -1.0f, 1.0f};
  msg.angle_increment = static_cast<float>(M_PI / 8);
  msg.angle_max = msg.angle_min + 7 * msg.angle_increment;
  ASSERT_EQ(conv::checkLaserScan(msg), "");
  conv::ScanProjectionConfig config;
  config.max_range = 8.0;             // 9 m: beyond the window
  config.angle_max = 6.5 * M_PI / 8;  // the last beam (7 pi / 8): out of window
  const conv::ProjectedScan p = conv::projectScan(msg, tf2::Transform::getIdentity(), config);
  EXPECT_EQ(p.stats.nan_or_inf, 2u);
  EXPECT_EQ(p.stats.below_min, 2u);  // 0.05 and -1
  EXPECT_EQ(p.stats.max_range, 2u);  // 10 (no return) and 9 (beyond max_range)
  EXPECT_EQ(p.out_of_window, 1u);
  EXPECT_EQ(p.stats.valid, 1u);
  ASSERT_EQ(p.points.size(), 1u);
  EXPECT_NEAR(p.points[0].x(), 2.0 * std::cos(M_PI / 2), 1e-6);
  EXPECT_NEAR(p.points[0].y(), 2.0, 1e-6);
  conv::ScanProjectionConfig bad;
  bad.angle_min = 1.0;
  bad.angle_max = 0.5;
  EXPECT_NE(bad.validate().find("angle_min"), std::string::npos);
}

TEST(ScanProjection, MountingAndViewpoint) {
  const sensor_msgs::LaserScan msg = fourBeams();
  tf2::Quaternion q;
  q.setRPY(M_PI, 0.0, 0.0);  // upside down: the laser's +y is the base's -y
  const tf2::Transform mount(q, tf2::Vector3(0.5, 0.1, 0.3));
  const conv::ProjectedScan p = conv::projectScan(msg, mount, conv::ScanProjectionConfig());
  ASSERT_EQ(p.points.size(), 4u);
  EXPECT_TRUE(p.viewpoint.isApprox(Eigen::Vector3d(0.5, 0.1, 0.3), 1e-9));
  EXPECT_TRUE(p.points[0].isApprox(Eigen::Vector3d(1.5, 0.1, 0.3), 1e-6));
  EXPECT_TRUE(p.points[1].isApprox(Eigen::Vector3d(0.5, -1.9, 0.3), 1e-6));
}

TEST(ScanProjection, DeskewMovesEachBeamByItsShareOfTheSweep) {
  sensor_msgs::LaserScan msg = fourBeams();
  msg.time_increment = 0.01f;
  EXPECT_NEAR(conv::sweepDuration(msg), 0.03, 1e-6);
  // The base drove 0.3 m forward during the sweep: beam i is seen from x = 0.1 * i.
  const core::Pose2 motion(0.3, 0.0, 0.0);
  const conv::ProjectedScan p =
      conv::projectScan(msg, tf2::Transform::getIdentity(), conv::ScanProjectionConfig(), motion);
  ASSERT_EQ(p.points.size(), 4u);
  EXPECT_NEAR(p.points[0].x(), 1.0, 1e-6);  // first beam: no correction
  EXPECT_NEAR(p.points[1].x(), 0.1, 1e-6);
  EXPECT_NEAR(p.points[1].y(), 2.0, 1e-6);
  EXPECT_NEAR(p.points[2].x(), -3.0 + 0.2, 1e-6);
  EXPECT_NEAR(p.points[3].x(), 0.3, 1e-6);  // last beam: the whole motion
  EXPECT_NEAR(p.points[3].y(), -4.0, 1e-6);
  // A turn: the last beam rotates by the sweep's yaw.
  const conv::ProjectedScan r =
      conv::projectScan(msg, tf2::Transform::getIdentity(), conv::ScanProjectionConfig(),
                        core::Pose2(0.0, 0.0, M_PI / 2));
  EXPECT_NEAR(r.points[3].x(), 4.0, 1e-6);
  EXPECT_NEAR(r.points[3].y(), 0.0, 1e-6);
}

}  // namespace
}  // namespace sparse_nav
