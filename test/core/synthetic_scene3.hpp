#pragma once
// A synthetic 3D scene for the 3D mapper tests: a 12 x 8 x 3 m room (floor, ceiling, four walls)
// with a pillar and a box, so that every translation and rotation is constrained, sampled as a
// lidar in the room would see it (points within range, in the sensor frame, with noise).

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

namespace sparse_nav::core::test3 {

/// Dense surface samples of the scene in the world frame (spacing `step`).
inline std::vector<Eigen::Vector3d> sceneSurface(double step) {
  std::vector<Eigen::Vector3d> s;
  const auto plane = [&](Eigen::Vector3d origin, Eigen::Vector3d u, Eigen::Vector3d v) {
    const int nu = static_cast<int>(u.norm() / step), nv = static_cast<int>(v.norm() / step);
    for (int i = 0; i <= nu; ++i)
      for (int j = 0; j <= nv; ++j) s.push_back(origin + u * i / nu + v * j / nv);
  };
  const Eigen::Vector3d ex(1, 0, 0), ey(0, 1, 0), ez(0, 0, 1);
  plane({-6, -4, 0}, 12 * ex, 8 * ey);  // floor
  plane({-6, -4, 3}, 12 * ex, 8 * ey);  // ceiling
  plane({-6, -4, 0}, 12 * ex, 3 * ez);  // walls
  plane({-6, 4, 0}, 12 * ex, 3 * ez);
  plane({-6, -4, 0}, 8 * ey, 3 * ez);
  plane({6, -4, 0}, 8 * ey, 3 * ez);
  plane({2, 1, 0}, 0.6 * ex, 3 * ez);  // a pillar (0.6 x 0.6 m)
  plane({2, 1.6, 0}, 0.6 * ex, 3 * ez);
  plane({2, 1, 0}, 0.6 * ey, 3 * ez);
  plane({2.6, 1, 0}, 0.6 * ey, 3 * ez);
  plane({-3, -2, 0}, 1.5 * ex, 1.0 * ez);  // a box, 1.5 x 1 x 1 m, rotated walls by its faces
  plane({-3, -1, 0}, 1.5 * ex, 1.0 * ez);
  plane({-3, -2, 0}, 1.0 * ey, 1.0 * ez);
  plane({-1.5, -2, 0}, 1.0 * ey, 1.0 * ez);
  plane({-3, -2, 1}, 1.5 * ex, 1.0 * ey);
  return s;
}

/// The scene seen from `pose` (sensor -> world): the surface points within range, in the sensor
/// frame, each with Gaussian noise of `sigma` per axis. No occlusion: the tests need geometry,
/// not visibility.
inline std::vector<Eigen::Vector3d> scanFrom(const std::vector<Eigen::Vector3d>& surface,
                                             const Eigen::Isometry3d& pose, double sigma,
                                             unsigned seed, double range = 10.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  const Eigen::Isometry3d inv = pose.inverse();
  std::vector<Eigen::Vector3d> out;
  for (const auto& w : surface) {
    const Eigen::Vector3d p = inv * w;
    if (p.norm() > range) continue;
    out.push_back(p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  return out;
}

inline Eigen::Isometry3d makePose(double x, double y, double z, double roll, double pitch,
                                  double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

inline double rotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd((a.rotation().transpose() * b.rotation()).eval()).angle() * 180.0 / M_PI;
}

}  // namespace sparse_nav::core::test3
