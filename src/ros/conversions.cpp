#include "sparse_nav/ros/conversions.hpp"

#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2/LinearMath/Quaternion.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace sparse_nav::ros_conversions {

double toSeconds(const ros::Time& t) { return t.toSec(); }

ros::Time toRosTime(double seconds) {
  // ros::Time(double) throws beyond 2^32 s (and wraps just below): out of range or NaN is 0.
  if (!(seconds >= 0.0) || !(seconds < 4294967295.0)) return ros::Time(0, 0);
  return ros::Time(seconds);
}

core::LaserScan fromMsg(const sensor_msgs::LaserScan& msg) {
  core::LaserScan scan;
  scan.stamp = toSeconds(msg.header.stamp);
  scan.angle_min = msg.angle_min;
  scan.angle_increment = msg.angle_increment;
  scan.range_min = msg.range_min;
  scan.range_max = msg.range_max;
  scan.ranges = msg.ranges;
  return scan;
}

std::string checkLaserScan(const sensor_msgs::LaserScan& msg) {
  const double inc = msg.angle_increment;
  if (!std::isfinite(msg.angle_min) || !std::isfinite(msg.angle_max) || !std::isfinite(inc) ||
      inc == 0.0)
    return "angle_min/angle_max/angle_increment must be finite and angle_increment != 0";
  if (!std::isfinite(msg.range_min) || !(msg.range_min >= 0.0) || !(msg.range_max > msg.range_min))
    return "range_min must be finite and >= 0 and range_max > range_min";
  if (!msg.intensities.empty() && msg.intensities.size() != msg.ranges.size())
    return "intensities has " + std::to_string(msg.intensities.size()) + " entries, ranges " +
           std::to_string(msg.ranges.size());
  if (msg.ranges.empty()) return {};
  // Drivers disagree on whether angle_max is the last beam's angle or one increment beyond it,
  // so up to 1.5 increments of slack are accepted; anything more is a ranges/angles mismatch.
  const double expected = msg.angle_min + static_cast<double>(msg.ranges.size() - 1) * inc;
  if (std::abs(expected - msg.angle_max) > 1.5 * std::abs(inc) + 1e-6)
    return std::to_string(msg.ranges.size()) + " ranges do not match angle_min " +
           std::to_string(msg.angle_min) + ", angle_max " + std::to_string(msg.angle_max) +
           ", angle_increment " + std::to_string(inc);
  return {};
}

namespace {

tf2::Quaternion yawQuaternion(double yaw) {
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, yaw);
  return q;
}

double yawOf(double qx, double qy, double qz, double qw) {
  // Heading of the rotated x axis in the plane.
  return std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
}

}  // namespace

geometry_msgs::Transform toTransformMsg(const core::Pose2& p) {
  geometry_msgs::Transform t;
  t.translation.x = p.x;
  t.translation.y = p.y;
  t.translation.z = 0.0;
  const tf2::Quaternion q = yawQuaternion(p.yaw);
  t.rotation.x = q.x();
  t.rotation.y = q.y();
  t.rotation.z = q.z();
  t.rotation.w = q.w();
  return t;
}

core::Pose2 fromTransformMsg(const geometry_msgs::Transform& t) {
  return {t.translation.x, t.translation.y,
          yawOf(t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w)};
}

tf2::Transform toTf2(const core::Pose2& p) {
  return tf2::Transform(yawQuaternion(p.yaw), tf2::Vector3(p.x, p.y, 0.0));
}

core::Pose2 fromTf2(const tf2::Transform& t) {
  const tf2::Quaternion q = t.getRotation();
  return {t.getOrigin().x(), t.getOrigin().y(), yawOf(q.x(), q.y(), q.z(), q.w())};
}

geometry_msgs::Pose toPoseMsg(const core::Pose2& p) {
  const geometry_msgs::Transform t = toTransformMsg(p);
  geometry_msgs::Pose pose;
  pose.position.x = t.translation.x;
  pose.position.y = t.translation.y;
  pose.position.z = 0.0;
  pose.orientation = t.rotation;
  return pose;
}

core::Pose2 fromPoseMsg(const geometry_msgs::Pose& p) {
  return {p.position.x, p.position.y,
          yawOf(p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w)};
}

void toPointCloud2(const std::vector<Eigen::Vector2d>& points, sensor_msgs::PointCloud2& cloud) {
  sensor_msgs::PointCloud2Modifier modifier(cloud);
  modifier.setPointCloud2Fields(3, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1,
                                sensor_msgs::PointField::FLOAT32, "z", 1,
                                sensor_msgs::PointField::FLOAT32);
  modifier.resize(points.size());
  cloud.height = 1;
  cloud.width = static_cast<std::uint32_t>(points.size());
  cloud.is_dense = true;
  cloud.is_bigendian = false;
  // An iterator over an empty cloud binds a reference to data.front() of an empty vector
  // (undefined behaviour, reported by UBSan in conversions_test): nothing to write anyway.
  if (points.empty()) return;
  sensor_msgs::PointCloud2Iterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z");
  for (const Eigen::Vector2d& p : points) {
    *x = static_cast<float>(p.x());
    *y = static_cast<float>(p.y());
    *z = 0.0f;
    ++x;
    ++y;
    ++z;
  }
}

bool fromPointCloud2(const sensor_msgs::PointCloud2& cloud, std::vector<Eigen::Vector2d>& points,
                     std::string* error) {
  points.clear();
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  int x_offset = -1, y_offset = -1;
  for (const sensor_msgs::PointField& f : cloud.fields) {
    if (f.datatype != sensor_msgs::PointField::FLOAT32 || f.count < 1) continue;
    if (f.name == "x") x_offset = static_cast<int>(f.offset);
    if (f.name == "y") y_offset = static_cast<int>(f.offset);
  }
  if (x_offset < 0 || y_offset < 0) return fail("cloud has no float32 x and y fields");
  if (cloud.is_bigendian) return fail("big-endian clouds are not supported");
  const std::size_t n = static_cast<std::size_t>(cloud.width) * cloud.height;
  if (cloud.point_step < static_cast<std::uint32_t>(std::max(x_offset, y_offset) + 4) ||
      cloud.row_step < static_cast<std::uint64_t>(cloud.width) * cloud.point_step ||
      cloud.data.size() < static_cast<std::size_t>(cloud.row_step) * cloud.height)
    return fail("cloud sizes (width, height, point_step, row_step, data) are inconsistent");
  points.reserve(n);
  for (std::uint32_t r = 0; r < cloud.height; ++r) {
    const std::uint8_t* row = cloud.data.data() + static_cast<std::size_t>(r) * cloud.row_step;
    for (std::uint32_t c = 0; c < cloud.width; ++c) {
      const std::uint8_t* p = row + static_cast<std::size_t>(c) * cloud.point_step;
      float x, y;
      std::memcpy(&x, p + x_offset, sizeof x);
      std::memcpy(&y, p + y_offset, sizeof y);
      if (std::isfinite(x) && std::isfinite(y)) points.emplace_back(x, y);
    }
  }
  return true;
}

void toViewpointCloud2(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& viewpoint,
                       sensor_msgs::PointCloud2& cloud) {
  sensor_msgs::PointCloud2Modifier modifier(cloud);
  const auto f32 = sensor_msgs::PointField::FLOAT32;
  modifier.setPointCloud2Fields(6, "x", 1, f32, "y", 1, f32, "z", 1, f32, "vp_x", 1, f32, "vp_y", 1,
                                f32, "vp_z", 1, f32);
  modifier.resize(points.size());
  cloud.height = 1;
  cloud.width = static_cast<std::uint32_t>(points.size());
  cloud.is_dense = true;
  cloud.is_bigendian = false;
  const float vp[3] = {static_cast<float>(viewpoint.x()), static_cast<float>(viewpoint.y()),
                       static_cast<float>(viewpoint.z())};
  // The six fields are consecutive float32 (setPointCloud2Fields packs them in order).
  std::uint8_t* out = cloud.data.data();
  for (const Eigen::Vector3d& p : points) {
    const float xyz[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()),
                          static_cast<float>(p.z())};
    std::memcpy(out, xyz, sizeof xyz);
    std::memcpy(out + sizeof xyz, vp, sizeof vp);
    out += cloud.point_step;
  }
}

bool viewpointOf(const sensor_msgs::PointCloud2& cloud, Eigen::Vector2d& viewpoint) {
  int vx = -1, vy = -1;
  for (const sensor_msgs::PointField& f : cloud.fields) {
    if (f.datatype != sensor_msgs::PointField::FLOAT32 || f.count < 1) continue;
    if (f.name == "vp_x") vx = static_cast<int>(f.offset);
    if (f.name == "vp_y") vy = static_cast<int>(f.offset);
  }
  if (vx < 0 || vy < 0 || cloud.width == 0 || cloud.height == 0 ||
      cloud.point_step < static_cast<std::uint32_t>(std::max(vx, vy) + 4) ||
      cloud.data.size() < cloud.point_step)
    return false;
  float x, y;
  std::memcpy(&x, cloud.data.data() + vx, sizeof x);
  std::memcpy(&y, cloud.data.data() + vy, sizeof y);
  if (!std::isfinite(x) || !std::isfinite(y)) return false;
  viewpoint = Eigen::Vector2d(x, y);
  return true;
}

void toOccupancyGridMsg(const core::OccupancyGridData& grid, nav_msgs::OccupancyGrid& msg) {
  msg.info.resolution = static_cast<float>(grid.resolution);
  msg.info.width = static_cast<std::uint32_t>(grid.width);
  msg.info.height = static_cast<std::uint32_t>(grid.height);
  msg.info.origin = toPoseMsg(core::Pose2(grid.origin_x, grid.origin_y, 0.0));
  msg.data.assign(grid.cells.begin(), grid.cells.end());
}

}  // namespace sparse_nav::ros_conversions
