#pragma once
// The ATE and RPE of trajectory_metrics.hpp for 6-DoF trajectories (3D SLAM): ATE after the
// least-squares SE(3) alignment of the positions (Umeyama 1991 without scale), RPE over a fixed
// index offset with the full relative rotation. Pose i of both must describe the same instant.

#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

namespace sparse_nav::core {

struct Ate3Result {
  double rmse_m = 0.0, mean_m = 0.0, max_m = 0.0;
  /// The rigid T minimising the RMSE: reference_i ~ T * estimate_i (positions).
  Eigen::Isometry3d alignment = Eigen::Isometry3d::Identity();
  std::size_t count = 0;
};

/// Throws std::invalid_argument for different sizes, empty input or non-finite poses.
Ate3Result computeAte3(const std::vector<Eigen::Isometry3d>& estimate,
                       const std::vector<Eigen::Isometry3d>& reference);

struct Rpe3Result {
  std::size_t k = 0;
  std::size_t pairs = 0;      ///< n - k, or 0 when the trajectory is not longer than k
  double mean_trans_m = 0.0;  ///< mean |t(E)|
  double mean_rot_deg = 0.0;  ///< mean rotation angle of E, degrees
  double rmse_trans_m = 0.0;
};

/// E = (ref_i^-1 ref_{i+k})^-1 (est_i^-1 est_{i+k}) over every pair; NaN means without pairs.
/// Throws std::invalid_argument for different sizes, k == 0 or non-finite poses.
Rpe3Result computeRpe3(const std::vector<Eigen::Isometry3d>& estimate,
                       const std::vector<Eigen::Isometry3d>& reference, std::size_t k);

}  // namespace sparse_nav::core
