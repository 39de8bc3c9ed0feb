#include "sparse_nav/ros/cloud3_conversions.hpp"

#include <sensor_msgs/point_cloud2_iterator.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace sparse_nav::ros_conversions {
namespace {

struct Field {
  int offset = -1;
  bool is_double = false;
};

double readField(const std::uint8_t* point, const Field& f) {
  if (f.is_double) {
    double v;
    std::memcpy(&v, point + f.offset, sizeof v);
    return v;
  }
  float v;
  std::memcpy(&v, point + f.offset, sizeof v);
  return static_cast<double>(v);
}

template <typename Vector>
void fillXyz(const std::vector<Vector>& points, sensor_msgs::PointCloud2& cloud) {
  sensor_msgs::PointCloud2Modifier modifier(cloud);
  modifier.setPointCloud2FieldsByString(1, "xyz");
  modifier.resize(points.size());
  cloud.height = 1;
  cloud.width = static_cast<std::uint32_t>(points.size());
  cloud.is_dense = true;
  cloud.is_bigendian = false;
  sensor_msgs::PointCloud2Iterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z");
  for (const Vector& p : points) {
    *x = static_cast<float>(p.x());
    *y = static_cast<float>(p.y());
    *z = static_cast<float>(p.z());
    ++x;
    ++y;
    ++z;
  }
}

}  // namespace

bool fromPointCloud2Xyz(const sensor_msgs::PointCloud2& cloud, std::vector<Eigen::Vector3d>& points,
                        std::size_t* non_finite, std::string* error) {
  points.clear();
  if (non_finite) *non_finite = 0;
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  Field xyz[3];
  const char* names[3] = {"x", "y", "z"};
  for (const sensor_msgs::PointField& f : cloud.fields) {
    const bool is_float = f.datatype == sensor_msgs::PointField::FLOAT32;
    const bool is_double = f.datatype == sensor_msgs::PointField::FLOAT64;
    if ((!is_float && !is_double) || f.count < 1) continue;
    for (int k = 0; k < 3; ++k)
      if (f.name == names[k]) xyz[k] = Field{static_cast<int>(f.offset), is_double};
  }
  int end = 0;  // bytes of a point the fields need
  for (const Field& f : xyz) {
    if (f.offset < 0) return fail("cloud has no float32/float64 x, y and z fields (a 3D cloud)");
    end = std::max(end, f.offset + (f.is_double ? 8 : 4));
  }
  if (cloud.is_bigendian) return fail("big-endian clouds are not supported");
  if (cloud.point_step < static_cast<std::uint32_t>(end) ||
      cloud.row_step < static_cast<std::uint64_t>(cloud.width) * cloud.point_step ||
      cloud.data.size() < static_cast<std::size_t>(cloud.row_step) * cloud.height)
    return fail("cloud sizes (width, height, point_step, row_step, data) are inconsistent");
  points.reserve(static_cast<std::size_t>(cloud.width) * cloud.height);
  std::size_t dropped = 0;
  for (std::uint32_t r = 0; r < cloud.height; ++r) {
    const std::uint8_t* row = cloud.data.data() + static_cast<std::size_t>(r) * cloud.row_step;
    for (std::uint32_t c = 0; c < cloud.width; ++c) {
      const std::uint8_t* p = row + static_cast<std::size_t>(c) * cloud.point_step;
      const Eigen::Vector3d v(readField(p, xyz[0]), readField(p, xyz[1]), readField(p, xyz[2]));
      if (v.allFinite())
        points.push_back(v);
      else
        ++dropped;
    }
  }
  if (non_finite) *non_finite = dropped;
  return true;
}

void toPointCloud2Xyz(const std::vector<Eigen::Vector3f>& points, sensor_msgs::PointCloud2& cloud) {
  fillXyz(points, cloud);
}

void toPointCloud2Xyz(const std::vector<Eigen::Vector3d>& points, sensor_msgs::PointCloud2& cloud) {
  fillXyz(points, cloud);
}

Eigen::Isometry3d fromTransformMsg3(const geometry_msgs::Transform& t) {
  Eigen::Quaterniond q(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z);
  // A zero quaternion (an unset message) is no rotation; any other is normalised.
  if (q.norm() < 1e-12) q = Eigen::Quaterniond::Identity();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = q.normalized().toRotationMatrix();
  pose.translation() = Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z);
  return pose;
}

geometry_msgs::Transform toTransformMsg3(const Eigen::Isometry3d& pose) {
  geometry_msgs::Transform t;
  const Eigen::Quaterniond q(pose.rotation());
  t.translation.x = pose.translation().x();
  t.translation.y = pose.translation().y();
  t.translation.z = pose.translation().z();
  t.rotation.w = q.w();
  t.rotation.x = q.x();
  t.rotation.y = q.y();
  t.rotation.z = q.z();
  return t;
}

geometry_msgs::Pose toPoseMsg3(const Eigen::Isometry3d& pose) {
  const geometry_msgs::Transform t = toTransformMsg3(pose);
  geometry_msgs::Pose p;
  p.position.x = t.translation.x;
  p.position.y = t.translation.y;
  p.position.z = t.translation.z;
  p.orientation = t.rotation;
  return p;
}

}  // namespace sparse_nav::ros_conversions
