#pragma once
// A planar range scan as the sensor gives it, independent of any file format or ROS message.

#include <cstddef>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"

namespace sparse_nav::core {

/// Beam i points at angle_min + i * angle_increment in the laser frame. Readings outside
/// [range_min, range_max), NaN or inf are invalid (range_max itself means "no return").
struct LaserScan {
  double stamp = 0.0;  ///< seconds
  double angle_min = 0.0;
  double angle_increment = 0.0;
  double range_min = 0.0;
  double range_max = 0.0;
  std::vector<float> ranges;
  Pose2 laser_in_base;  ///< mounting of the laser in the robot base frame
};

/// Counts of readings dropped while converting a scan to points.
struct ScanFilterStats {
  std::size_t valid = 0;
  std::size_t nan_or_inf = 0;
  std::size_t below_min = 0;  ///< includes negative readings
  std::size_t max_range = 0;  ///< >= range_max: no return
  void add(const ScanFilterStats& o) {
    valid += o.valid;
    nan_or_inf += o.nan_or_inf;
    below_min += o.below_min;
    max_range += o.max_range;
  }
};

}  // namespace sparse_nav::core
