#include "sparse_nav/core/eval/trajectory_metrics3.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sparse_nav::core {
namespace {

void checkInputs(const std::vector<Eigen::Isometry3d>& estimate,
                 const std::vector<Eigen::Isometry3d>& reference, const char* who) {
  if (estimate.size() != reference.size())
    throw std::invalid_argument(std::string(who) + ": estimate has " +
                                std::to_string(estimate.size()) + " poses, reference " +
                                std::to_string(reference.size()));
  for (std::size_t i = 0; i < estimate.size(); ++i)
    if (!estimate[i].matrix().allFinite() || !reference[i].matrix().allFinite())
      throw std::invalid_argument(std::string(who) + ": pose " + std::to_string(i) +
                                  " is not finite");
}

}  // namespace

Ate3Result computeAte3(const std::vector<Eigen::Isometry3d>& estimate,
                       const std::vector<Eigen::Isometry3d>& reference) {
  checkInputs(estimate, reference, "computeAte3");
  const std::size_t n = estimate.size();
  if (n == 0) throw std::invalid_argument("computeAte3: empty trajectories");
  Eigen::Matrix3Xd e(3, n), r(3, n);
  for (std::size_t i = 0; i < n; ++i) {
    e.col(static_cast<Eigen::Index>(i)) = estimate[i].translation();
    r.col(static_cast<Eigen::Index>(i)) = reference[i].translation();
  }
  Ate3Result result;
  result.count = n;
  // Eigen's Umeyama (centred, SVD with the reflection guard); with fewer than 3 distinct
  // positions the rotation is not defined and only the centroids are matched.
  if (n >= 3) {
    result.alignment.matrix() = Eigen::umeyama(e, r, false);
  } else {
    result.alignment.translation() = r.rowwise().mean() - e.rowwise().mean();
  }
  if (!result.alignment.matrix().allFinite()) {
    result.alignment = Eigen::Isometry3d::Identity();
    result.alignment.translation() = r.rowwise().mean() - e.rowwise().mean();
  }
  double sum_sq = 0.0, sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double err =
        (result.alignment * estimate[i].translation() - reference[i].translation()).norm();
    sum_sq += err * err;
    sum += err;
    result.max_m = std::max(result.max_m, err);
  }
  result.rmse_m = std::sqrt(sum_sq / static_cast<double>(n));
  result.mean_m = sum / static_cast<double>(n);
  return result;
}

Rpe3Result computeRpe3(const std::vector<Eigen::Isometry3d>& estimate,
                       const std::vector<Eigen::Isometry3d>& reference, std::size_t k) {
  checkInputs(estimate, reference, "computeRpe3");
  if (k == 0) throw std::invalid_argument("computeRpe3: k must be >= 1");
  Rpe3Result result;
  result.k = k;
  const std::size_t n = estimate.size();
  if (n <= k) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    result.mean_trans_m = result.mean_rot_deg = result.rmse_trans_m = nan;
    return result;
  }
  result.pairs = n - k;
  double sum_t = 0.0, sum_t2 = 0.0, sum_r = 0.0;
  for (std::size_t i = 0; i + k < n; ++i) {
    const Eigen::Isometry3d rel_ref = reference[i].inverse() * reference[i + k];
    const Eigen::Isometry3d rel_est = estimate[i].inverse() * estimate[i + k];
    const Eigen::Isometry3d error = rel_ref.inverse() * rel_est;
    const double t = error.translation().norm();
    sum_t += t;
    sum_t2 += t * t;
    // The angle from the trace, clamped: acos of 1 + rounding would be NaN.
    const double c = std::clamp((error.rotation().trace() - 1.0) / 2.0, -1.0, 1.0);
    sum_r += std::acos(c);
  }
  const double pairs = static_cast<double>(result.pairs);
  result.mean_trans_m = sum_t / pairs;
  result.mean_rot_deg = sum_r / pairs * 180.0 / M_PI;
  result.rmse_trans_m = std::sqrt(sum_t2 / pairs);
  return result;
}

}  // namespace sparse_nav::core
