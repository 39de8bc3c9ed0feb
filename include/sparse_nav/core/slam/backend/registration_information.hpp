#pragma once
// The information matrix of a scan registration, for pose graphs: ICP's J^T J scaled to a number
// of independent points and divided by the residual variance, with a model-error floor on the
// covariance. Weak along a corridor (J^T J has no rows there), never infinitely strong.

#include <Eigen/Core>

#include "sparse_nav/core/slam/icp.hpp"

namespace sparse_nav::core {

struct RegistrationInformationConfig {
  /// J^T J is scaled to this many independent points: neighbouring scan points are correlated,
  /// and without it a graph trusts ICP far too much.
  double effective_points = 30.0;
  double sigma_min = 0.02;    ///< lower bound on the residual sigma (m)
  double floor_xy = 0.02;     ///< model-error floor on the sigma of x and y (m)
  double floor_yaw = 0.0087;  ///< ... and of yaw (rad), 0.5 deg
};

/// Information in the robot frame (x, y, yaw) of the pose `icp.transform`, from ICP's hessian
/// (whose translation is along the target axes).
Eigen::Matrix3d registrationInformation(const IcpResult<2>& icp,
                                        const RegistrationInformationConfig& config);

}  // namespace sparse_nav::core
