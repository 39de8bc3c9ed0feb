#pragma once
// SLAM accuracy metrics of docs BENCHMARKS.md: absolute trajectory error (ATE) after a rigid
// alignment, and relative pose error (RPE) over a fixed index offset. Pose i of the estimate
// and pose i of the reference must describe the same instant (callers associate by stamp).

#include <cstddef>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"

namespace sparse_nav::core {

struct AteResult {
  double rmse_m = 0.0;  ///< sqrt(mean |aligned estimate_i - reference_i|^2): the ATE
  double mean_m = 0.0;
  double max_m = 0.0;
  /// The SE(2) transform T minimizing the RMSE: reference_i ~ T * estimate_i (positions).
  Pose2 alignment;
  std::size_t count = 0;
};

/// ATE of the positions after the least-squares rigid alignment (rotation + translation, no
/// scale: closed-form 2D Kabsch/Umeyama) of `estimate` onto `reference`; headings do not enter.
/// Throws std::invalid_argument for different sizes, empty input or non-finite poses.
AteResult computeAte(const std::vector<Pose2>& estimate, const std::vector<Pose2>& reference);

struct RpeResult {
  std::size_t k = 0;
  std::size_t pairs = 0;      ///< n - k, or 0 if the trajectory is not longer than k
  double mean_trans_m = 0.0;  ///< mean |t(E)|
  double mean_rot_deg = 0.0;  ///< mean |yaw(E)|, degrees
  double rmse_trans_m = 0.0;  ///< sqrt(mean |t(E)|^2)
};

/// RPE over every pair (i, i+k): E = (ref_i^-1 ref_{i+k})^-1 (est_i^-1 est_{i+k}). Independent
/// of any global alignment. With no pairs the means are NaN (undefined, not zero: a JSON
/// writer shows null). Throws std::invalid_argument for different sizes, k == 0 or non-finite
/// poses.
RpeResult computeRpe(const std::vector<Pose2>& estimate, const std::vector<Pose2>& reference,
                     std::size_t k);

}  // namespace sparse_nav::core
