#pragma once
// A small 3D world for the Slam3d rostest, made at test time (no scans in the repository): the
// inside of a box room plus solid axis-aligned boxes (furniture), and a spinning multi-ring
// lidar ray-cast against it (exact ray-box intersections, seeded range noise).

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace sparse_nav::box3 {

struct Box {
  Eigen::Vector3d lo, hi;
};

struct World {
  Box room;  ///< the ray starts inside it and leaves through a wall, floor or ceiling
  std::vector<Box> solids;  ///< furniture: the ray stops where it enters one
};

/// Distance along the unit ray (o, d) to the first surface of the world; infinity if none.
inline double castRay(const World& w, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t_best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {  // leaving the room
    if (d[k] > 1e-12) t_best = std::min(t_best, (w.room.hi[k] - o[k]) / d[k]);
    if (d[k] < -1e-12) t_best = std::min(t_best, (w.room.lo[k] - o[k]) / d[k]);
  }
  for (const Box& b : w.solids) {  // slab method: entering a solid
    double t_in = 0.0, t_out = std::numeric_limits<double>::infinity();
    bool hit = true;
    for (int k = 0; k < 3 && hit; ++k) {
      if (std::abs(d[k]) < 1e-12) {
        hit = o[k] >= b.lo[k] && o[k] <= b.hi[k];
        continue;
      }
      double t1 = (b.lo[k] - o[k]) / d[k], t2 = (b.hi[k] - o[k]) / d[k];
      if (t1 > t2) std::swap(t1, t2);
      t_in = std::max(t_in, t1);
      t_out = std::min(t_out, t2);
      hit = t_in <= t_out;
    }
    if (hit && t_in > 0.0) t_best = std::min(t_best, t_in);
  }
  return t_best;
}

struct Lidar {
  /// An HDL-32E-like sensor: 32 rings 1.33 deg apart (a coarser ring spacing leaves the floor's
  /// ring points without normals: see slam3d_test.cpp).
  int rings = 32;
  double min_elevation_deg = -30.67, max_elevation_deg = 10.67;
  int azimuths = 720;
  double noise_sigma = 0.01;  ///< m, range noise
};

/// One sweep from `world_from_sensor`, points in the sensor frame.
inline std::vector<Eigen::Vector3f> scan(const World& w, const Lidar& lidar,
                                         const Eigen::Isometry3d& world_from_sensor,
                                         unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, lidar.noise_sigma);
  std::vector<Eigen::Vector3f> out;
  const Eigen::Vector3d o = world_from_sensor.translation();
  for (int r = 0; r < lidar.rings; ++r) {
    const double el =
        (lidar.min_elevation_deg +
         (lidar.max_elevation_deg - lidar.min_elevation_deg) * r / std::max(1, lidar.rings - 1)) *
        M_PI / 180.0;
    for (int a = 0; a < lidar.azimuths; ++a) {
      const double az = 2.0 * M_PI * a / lidar.azimuths;
      const Eigen::Vector3d local(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                  std::sin(el));
      const Eigen::Vector3d d = world_from_sensor.linear() * local;
      const double t = castRay(w, o, d);
      if (!std::isfinite(t)) continue;
      out.push_back(((t + noise(rng)) * local).cast<float>());
    }
  }
  return out;
}

}  // namespace sparse_nav::box3
