#pragma once
// What a relocalization hypothesis must not contradict: the map points its scan sees through.
//
// A wrong place that matches the scan's walls (a look-alike corridor, a room of the same size)
// usually differs somewhere else: a wall the map has in front of the laser where the scan's
// beams go on past it. The ICP inlier ratio cannot see that (it only looks at the scan's points,
// and an unexplained point may be a person), nor can the free-space test (scan points in space
// the map saw free). This one looks the other way round: the map points, seen from the
// hypothesis, against the scan's beams. At the right place in a static map almost every map
// point the scan has a say about is hit; what the beams pass beyond is a door opened since, a
// person who left, a glass pane: a few percent.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/common/scan_points.hpp"
#include "sparse_nav/core/slam/sparse_point_map.hpp"

namespace sparse_nav::core {

struct ViewCheckConfig {
  double max_range = 8.0;       ///< map points farther from the laser are not looked at (m)
  double margin = 0.3;          ///< a beam passes a point when it ends this much beyond it (m)
  double hit_tolerance = 0.15;  ///< a beam hits a point when it ends this close to it (m)
  /// A wall met at a grazing angle is no evidence (the beams slide along it): |cos| between
  /// the beam and the point's normal at least this (points without a normal always count).
  double min_incidence = 0.34;
  std::string validate() const;
};

struct ViewCheck {
  int hit = 0;           ///< map points a bracketing beam ends at
  int seen_through = 0;  ///< map points both bracketing beams pass beyond by the margin
  /// seen_through / (hit + seen_through): of the map points the scan has a say about, the
  /// share it contradicts (0 when it has a say about none).
  double seenThroughShare() const {
    return hit + seen_through > 0 ? static_cast<double>(seen_through) / (hit + seen_through) : 0.0;
  }
};

/// The map points within config.max_range of each laser of `parts` (base frame, as the Mapper
/// filtered them), with the robot at `pose` in the map, against that laser's returns (not the
/// no-return beams: a dropout is no evidence). A map point in a gap of the scan (no beam within 2.5
/// beam spacings of its bearing) or in front of a shorter beam (occluded) counts for nothing.
ViewCheck checkView(const SparsePointMap2& map, const Pose2& pose,
                    const std::vector<ScanPoints>& parts, const ViewCheckConfig& config);

}  // namespace sparse_nav::core
