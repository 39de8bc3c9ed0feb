#pragma once
// Robust initialisation for ICP: a coarse-to-fine correlative search (Olson, "Real-time
// correlative scan matching", ICRA 2009) over yaw and translation around the prior, scoring a
// subsampled scan against the map's precomputed match-score grids (NearestPointField).
//
// Coarse level: the max-pooled score grid (2x the fine cell), a coarse yaw step, few points; the
// best few candidates are then refined on the fine grid at the fine yaw step. Translations step by
// one grid cell, so a candidate costs one byte read per point; each yaw is rotated once. The
// window is only as wide as the prior's uncertainty needs (the mapper derives it from the
// odometry motion model), which keeps the search cheap.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/slam/nearest_point_field.hpp"

namespace sparse_nav::core {

struct CorrelativeConfig {
  double coarse_yaw_step = 0.026;  ///< yaw between coarse candidates (rad), 1.5 deg
  double fine_yaw_step = 0.0087;   ///< yaw between fine candidates (rad), 0.5 deg
  int coarse_candidates = 3;       ///< coarse maxima refined on the fine level
  /// Score penalty per metre and per radian away from the prior, in units of the mean score
  /// (0..1): breaks ties in favour of the prior in self-similar places (corridors).
  double translation_penalty = 0.05;
  double rotation_penalty = 0.05;
  std::string validate() const;
};

struct SearchWindow {
  double xy = 0.2;   ///< half-width of the translation window (m)
  double yaw = 0.1;  ///< half-width of the yaw window (rad)
};

struct CorrelativeResult {
  Pose2 pose;
  double score = 0.0;   ///< mean per-point fine score of the best candidate, 0..1
  long candidates = 0;  ///< candidate poses scored, both levels
};

/// Best pose within `window` around `prior`: `coarse_points` (base frame) are scored on the
/// coarse grid, `fine_points` on the fine grid.
CorrelativeResult correlativeSearch(const std::vector<Eigen::Vector2d>& coarse_points,
                                    const std::vector<Eigen::Vector2d>& fine_points,
                                    const NearestPointField& field, const Pose2& prior,
                                    const SearchWindow& window, const CorrelativeConfig& config);

}  // namespace sparse_nav::core
