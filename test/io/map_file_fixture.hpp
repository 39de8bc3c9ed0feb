#pragma once
// Map-file fixtures shared by the map file's gtests (map_file_graph_test, map_file_stream_test).

#include <cmath>
#include <limits>
#include <random>

#include "sparse_nav/io/map_file.hpp"

namespace sparse_nav::io::testing {

using core::Pose2;
using core::RecordedScan;

/// A small valid map: two keyframes, three points, a 2 x 2 free grid.
inline core::MapSnapshot smallMap() {
  core::MapSnapshot m;
  m.keyframes.push_back({3, 10.0, Pose2(0.0, 0.0, 0.0)});
  m.keyframes.push_back({7, 11.0, Pose2(1.0, 0.5, 0.2)});
  for (int i = 0; i < 3; ++i) {
    core::MapSnapshot::Point p;
    p.x = p.local_x = 0.5 * i;
    p.y = p.local_y = 1.0;
    p.normal_y = -1.0f;
    p.keyframe = i == 2 ? 7 : 3;
    m.points.push_back(p);
  }
  m.free_width = m.free_height = 2;
  m.free_cells = {0, 1, 255, 3};
  return m;
}

/// Scans of both input kinds with awkward values (-0.0, subnormals, NaN ranges, no odometry).
inline MapFile fileWithGraph() {
  MapFile f;
  f.map = smallMap();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int k = 0; k < 4; ++k) {
    RecordedScan s;
    s.stamp = 100.0 + 0.1 * k;
    s.batch.pose = Pose2(u(rng), k == 1 ? -0.0 : u(rng), u(rng));
    s.batch.registered = k != 2;
    if (k != 3) s.batch.odometry = Pose2(u(rng), u(rng), std::numeric_limits<double>::denorm_min());
    s.batch.odometry_restart = k == 2;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) s.batch.information(r, c) = u(rng);
    for (int i = 0; i < 5 + k; ++i) {
      s.batch.points.emplace_back(u(rng), u(rng));
      s.batch.normals.emplace_back(i == 0 ? 0.0 : u(rng), u(rng));
    }
    if (k % 2 == 0) {
      core::LaserScan l;
      l.stamp = s.stamp;
      l.angle_min = -M_PI / 2;
      l.angle_increment = M_PI / 180;
      l.range_min = 0.1;
      l.range_max = 30.0;
      l.laser_in_base = Pose2(0.2, 0.0, 0.0);
      l.ranges = {1.0f, std::numeric_limits<float>::quiet_NaN(), 30.0f, -1.0f,
                  std::numeric_limits<float>::infinity()};
      s.scan = l;
    } else {
      for (int laser = 0; laser < k; ++laser) {
        core::SensorPoints sp;
        sp.sensor_origin = {0.1 * laser, -0.0};
        for (int i = 0; i < 4; ++i) sp.points.emplace_back(u(rng), u(rng));
        if (laser == 0) sp.no_return_ends.emplace_back(u(rng), u(rng));
        s.sensors.push_back(sp);
      }
    }
    f.scans.push_back(s);
  }
  f.loops.push_back({0, 3, Pose2(0.1, -0.2, 0.03)});
  f.robot_pose = Pose2(1.5, -2.5, 3.0);
  return f;
}

}  // namespace sparse_nav::io::testing
