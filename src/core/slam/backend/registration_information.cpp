#include "sparse_nav/core/slam/backend/registration_information.hpp"

#include <algorithm>

namespace sparse_nav::core {

Eigen::Matrix3d registrationInformation(const IcpResult<2>& icp,
                                        const RegistrationInformationConfig& config) {
  // ICP's J^T J is about the result's origin along the map axes; the graph's error is in the
  // robot frame: H_local = A^T H A with A = diag(R, 1).
  Eigen::Matrix3d a = Eigen::Matrix3d::Identity();
  a.topLeftCorner<2, 2>() = icp.transform.linear();
  const Eigen::Matrix3d h = a.transpose() * icp.hessian * a;
  const double sigma = std::max(icp.rms_residual, config.sigma_min);
  const double scale = config.effective_points / std::max(1, icp.inliers);
  const Eigen::Matrix3d info = h * (scale / (sigma * sigma));
  // ICP's own covariance is optimistic (the map is not the truth; far points' errors are
  // correlated): add a model-error floor to the covariance before inverting back.
  const Eigen::Matrix3d floor =
      Eigen::Vector3d(config.floor_xy * config.floor_xy, config.floor_xy * config.floor_xy,
                      config.floor_yaw * config.floor_yaw)
          .asDiagonal();
  const Eigen::Matrix3d cov = (info + 1e-6 * Eigen::Matrix3d::Identity()).inverse() + floor;
  return cov.inverse();
}

}  // namespace sparse_nav::core
