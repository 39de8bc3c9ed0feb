// The Mapper's search window from the pose's uncertainty since the last registered scan: the
// odometry motion model's covariance per step, propagated along the drive (mapper.hpp; the
// rules are in docs/ARCHITECTURE.md, "The SLAM front end").
#include <algorithm>
#include <cmath>

#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/core/slam/odometry_motion_model.hpp"

namespace sparse_nav::core {

void Mapper::propagateCovariance(Eigen::Matrix3d& cov, const Pose2& from,
                                 const std::optional<Pose2>& inc) const {
  const double k = config_.window_sigmas > 0.0 ? config_.window_sigmas : 3.0;
  double s_xy, s_yaw;
  Pose2 step;
  if (inc) {
    // The motion model's sigmas of the increment: turn rot1, drive trans, turn rot2. The
    // position's sigma is taken as s_trans + trans * s_rot1 in every direction and the yaw's as
    // s_rot1 + s_rot2 (one step from a registered pose is the window of the plain model).
    const OdometryMotionNoise m = noise_.noise(*inc);
    s_xy = m.s_trans + m.trans * m.s_rot1;
    s_yaw = m.s_rot1 + m.s_rot2;
    step = *inc;
  } else {
    // The fixed window without odometry (base included).
    s_xy = std::max(0.0, config_.window_xy_no_odometry - config_.window_xy_base) / k;
    s_yaw = std::max(0.0, config_.window_yaw_no_odometry - config_.window_yaw_base) / k;
    step = last_delta_;
  }
  // p' = p * step: the pose's own uncertainty moves along (its yaw error swings the position
  // by the distance driven), then the step's noise is added.
  const double c = std::cos(from.yaw), s = std::sin(from.yaw);
  Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
  J(0, 2) = -s * step.x - c * step.y;
  J(1, 2) = c * step.x - s * step.y;
  cov = J * cov * J.transpose();
  cov(0, 0) += s_xy * s_xy;
  cov(1, 1) += s_xy * s_xy;
  cov(2, 2) += s_yaw * s_yaw;
}

SearchWindow Mapper::windowOf(const Eigen::Matrix3d& cov) const {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov.topLeftCorner<2, 2>());
  const double k = config_.window_sigmas;
  SearchWindow w;
  w.xy = config_.window_xy_base + k * std::sqrt(std::max(0.0, es.eigenvalues()(1)));
  w.yaw = config_.window_yaw_base + k * std::sqrt(std::max(0.0, cov(2, 2)));
  return w;
}

Eigen::Matrix3d Mapper::poseCovariance() const {
  const double k = config_.window_sigmas > 0.0 ? config_.window_sigmas : 3.0;
  Eigen::Matrix3d c = cov_;
  c(0, 0) += std::pow(config_.window_xy_base / k, 2);
  c(1, 1) += std::pow(config_.window_xy_base / k, 2);
  c(2, 2) += std::pow(config_.window_yaw_base / k, 2);
  return c;
}

}  // namespace sparse_nav::core
