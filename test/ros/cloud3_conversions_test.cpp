// 3D clouds and poses between ROS messages and the core (ros/cloud3_conversions.hpp): float32
// round trip without rounding, float64 fields, organised clouds with NaN no-returns (dropped,
// counted), other fields and padding, and malformed clouds refused with a reason.

#include "sparse_nav/ros/cloud3_conversions.hpp"

#include <gtest/gtest.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace sparse_nav::ros_conversions {
namespace {

TEST(Cloud3Conversions, Float32RoundTripIsExact) {
  const std::vector<Eigen::Vector3f> in = {
      {1.1f, -2.2f, 3.3f}, {0.1f, 1e-7f, -1e6f}, {7.0f, 8.0f, 9.0f}};
  sensor_msgs::PointCloud2 cloud;
  toPointCloud2Xyz(in, cloud);
  EXPECT_EQ(cloud.width, 3u);
  EXPECT_EQ(cloud.height, 1u);
  std::vector<Eigen::Vector3d> out;
  std::size_t non_finite = 99;
  std::string error;
  ASSERT_TRUE(fromPointCloud2Xyz(cloud, out, &non_finite, &error)) << error;
  EXPECT_EQ(non_finite, 0u);
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) EXPECT_EQ(out[i], in[i].cast<double>());
}

TEST(Cloud3Conversions, OrganisedFloat64WithNaNsAndExtraFields) {
  sensor_msgs::PointCloud2 cloud;
  sensor_msgs::PointCloud2Modifier modifier(cloud);
  const auto f64 = sensor_msgs::PointField::FLOAT64;
  const auto f32 = sensor_msgs::PointField::FLOAT32;
  modifier.setPointCloud2Fields(4, "intensity", 1, f32, "x", 1, f64, "y", 1, f64, "z", 1, f64);
  modifier.resize(4);
  cloud.height = 2;  // organised 2 x 2
  cloud.width = 2;
  cloud.row_step = 2 * cloud.point_step;
  // x, y, z at offsets 4, 12, 20: not 8-byte aligned, as a driver's packed cloud may be, so
  // they are written (and read by the converter) with memcpy; PointCloud2Iterator<double>
  // would bind a misaligned double reference (undefined behaviour, UBSan).
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double values[4][3] = {{1.0, 2.0, 3.0}, {nan, nan, nan}, {0.5, 0.25, 0.125}, {1, nan, 1}};
  for (int i = 0; i < 4; ++i)
    for (int axis = 0; axis < 3; ++axis)
      std::memcpy(&cloud.data[i * cloud.point_step + cloud.fields[1 + axis].offset],
                  &values[i][axis], sizeof(double));
  std::vector<Eigen::Vector3d> out;
  std::size_t non_finite = 0;
  ASSERT_TRUE(fromPointCloud2Xyz(cloud, out, &non_finite));
  EXPECT_EQ(non_finite, 2u);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0], Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_EQ(out[1], Eigen::Vector3d(0.5, 0.25, 0.125));
}

TEST(Cloud3Conversions, RefusesMalformedClouds) {
  sensor_msgs::PointCloud2 cloud;
  toPointCloud2Xyz(std::vector<Eigen::Vector3f>{{1, 2, 3}, {4, 5, 6}}, cloud);
  std::vector<Eigen::Vector3d> out;
  std::string error;
  sensor_msgs::PointCloud2 flat = cloud;
  flat.fields.pop_back();  // no z: a 2D cloud
  EXPECT_FALSE(fromPointCloud2Xyz(flat, out, nullptr, &error));
  EXPECT_NE(error.find("z"), std::string::npos) << error;
  sensor_msgs::PointCloud2 short_data = cloud;
  short_data.data.resize(short_data.data.size() - 1);
  EXPECT_FALSE(fromPointCloud2Xyz(short_data, out, nullptr, &error));
  EXPECT_NE(error.find("inconsistent"), std::string::npos) << error;
  sensor_msgs::PointCloud2 big = cloud;
  big.is_bigendian = true;
  EXPECT_FALSE(fromPointCloud2Xyz(big, out, nullptr, &error));
  sensor_msgs::PointCloud2 bad_step = cloud;
  bad_step.point_step = 4;
  EXPECT_FALSE(fromPointCloud2Xyz(bad_step, out, nullptr, &error));
  EXPECT_TRUE(out.empty());
}

TEST(Cloud3Conversions, PosesRoundTrip) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  pose.translation() = Eigen::Vector3d(1.5, -2.0, 0.25);
  const Eigen::Isometry3d back = fromTransformMsg3(toTransformMsg3(pose));
  EXPECT_TRUE(back.isApprox(pose, 1e-12));
  const geometry_msgs::Pose p = toPoseMsg3(pose);
  EXPECT_DOUBLE_EQ(p.position.z, 0.25);
  geometry_msgs::Transform zero;  // an unset message: zero quaternion = no rotation
  zero.rotation.w = 0.0;
  EXPECT_TRUE(fromTransformMsg3(zero).isApprox(Eigen::Isometry3d::Identity()));
}

}  // namespace
}  // namespace sparse_nav::ros_conversions
