#include "sparse_nav/core/eval/trajectory_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sparse_nav::core {
namespace {

void checkInputs(const std::vector<Pose2>& estimate, const std::vector<Pose2>& reference,
                 const char* who) {
  if (estimate.size() != reference.size()) {
    throw std::invalid_argument(std::string(who) + ": estimate has " +
                                std::to_string(estimate.size()) + " poses, reference " +
                                std::to_string(reference.size()));
  }
  for (std::size_t i = 0; i < estimate.size(); ++i) {
    if (!estimate[i].isFinite() || !reference[i].isFinite()) {
      throw std::invalid_argument(std::string(who) + ": pose " + std::to_string(i) +
                                  " is not finite");
    }
  }
}

}  // namespace

AteResult computeAte(const std::vector<Pose2>& estimate, const std::vector<Pose2>& reference) {
  checkInputs(estimate, reference, "computeAte");
  const std::size_t n = estimate.size();
  if (n == 0) throw std::invalid_argument("computeAte: empty trajectories");

  // Centroids first, then centred sums (two passes: subtracting large means after summing
  // squares would lose precision on trajectories far from the origin).
  Eigen::Vector2d mean_e = Eigen::Vector2d::Zero(), mean_r = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    mean_e += estimate[i].translation();
    mean_r += reference[i].translation();
  }
  mean_e /= static_cast<double>(n);
  mean_r /= static_cast<double>(n);

  // In 2D the Kabsch rotation has a closed form: the angle maximizing sum r_i . R e_i is
  // atan2(sum e x r, sum e . r) over centred points. No SVD, and no reflection case to handle.
  double sum_dot = 0.0, sum_cross = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e = estimate[i].translation() - mean_e;
    const Eigen::Vector2d r = reference[i].translation() - mean_r;
    sum_dot += e.dot(r);
    sum_cross += e.x() * r.y() - e.y() * r.x();
  }
  const double theta = std::atan2(sum_cross, sum_dot);  // 0 when degenerate (one point)
  const Pose2 rotation_only(0.0, 0.0, theta);
  const Eigen::Vector2d t = mean_r - rotation_only.rotation() * mean_e;

  AteResult result;
  result.alignment = Pose2(t.x(), t.y(), theta);
  result.count = n;
  double sum_sq = 0.0, sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double err =
        (result.alignment.transform(estimate[i].translation()) - reference[i].translation()).norm();
    sum_sq += err * err;
    sum += err;
    result.max_m = std::max(result.max_m, err);
  }
  result.rmse_m = std::sqrt(sum_sq / static_cast<double>(n));
  result.mean_m = sum / static_cast<double>(n);
  return result;
}

RpeResult computeRpe(const std::vector<Pose2>& estimate, const std::vector<Pose2>& reference,
                     std::size_t k) {
  checkInputs(estimate, reference, "computeRpe");
  if (k == 0) throw std::invalid_argument("computeRpe: k must be >= 1");

  RpeResult result;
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
    const Pose2 rel_ref = Pose2::between(reference[i], reference[i + k]);
    const Pose2 rel_est = Pose2::between(estimate[i], estimate[i + k]);
    const Pose2 error = rel_ref.inverse() * rel_est;
    const double t = std::hypot(error.x, error.y);
    sum_t += t;
    sum_t2 += t * t;
    sum_r += std::abs(error.yaw);  // yaw is wrapped to (-pi, pi] by Pose2's operators
  }
  const double pairs = static_cast<double>(result.pairs);
  result.mean_trans_m = sum_t / pairs;
  result.mean_rot_deg = sum_r / pairs * 180.0 / M_PI;
  result.rmse_trans_m = std::sqrt(sum_t2 / pairs);
  return result;
}

}  // namespace sparse_nav::core
