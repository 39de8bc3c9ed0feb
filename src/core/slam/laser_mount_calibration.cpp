// The 2D hand-eye fit of laser_mount_calibration.hpp.

#include "sparse_nav/core/slam/laser_mount_calibration.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace sparse_nav::core {
namespace {

Eigen::Matrix2d rotation(double a) {
  Eigen::Matrix2d r;
  r << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return r;
}

/// Translation error of the step's laser motion predicted with `mount`.
double residual(const LaserMountStep& s, const Pose2& mount) {
  const Pose2 predicted = mount.inverse() * s.odometry * mount;
  return (predicted.translation() - s.laser.translation()).norm();
}

double meanResidual(const std::vector<const LaserMountStep*>& steps, const Pose2& mount) {
  if (steps.empty()) return 0.0;
  double sum = 0.0;
  for (const LaserMountStep* s : steps) sum += residual(*s, mount);
  return sum / static_cast<double>(steps.size());
}

/// The least-squares mounting over `steps`: first (cos phi, sin phi, L) jointly, linear; then L
/// again with phi fixed at the angle of the (cos, sin) found, so that L is not bent by (cos, sin)
/// not being a unit vector. Empty when the normal equations are singular.
bool solve(const std::vector<const LaserMountStep*>& steps, Pose2& mount) {
  Eigen::Matrix4d n = Eigen::Matrix4d::Zero();
  Eigen::Vector4d b = Eigen::Vector4d::Zero();
  for (const LaserMountStep* s : steps) {
    const Eigen::Vector2d t = s->laser.translation();
    Eigen::Matrix<double, 2, 4> a;
    a.col(0) = t;
    a.col(1) = Eigen::Vector2d(-t.y(), t.x());
    a.rightCols<2>() = -(rotation(s->odometry.yaw) - Eigen::Matrix2d::Identity());
    n += a.transpose() * a;
    b += a.transpose() * s->odometry.translation();
  }
  const Eigen::FullPivLU<Eigen::Matrix4d> lu(n);
  if (lu.rank() < 4) return false;
  const Eigen::Vector4d u = lu.solve(b);
  const double phi = std::atan2(u(1), u(0));
  const Eigen::Matrix2d r_phi = rotation(phi);
  Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const LaserMountStep* s : steps) {
    const Eigen::Matrix2d a = rotation(s->odometry.yaw) - Eigen::Matrix2d::Identity();
    m += a.transpose() * a;
    c += a.transpose() * (r_phi * s->laser.translation() - s->odometry.translation());
  }
  if (std::abs(m.determinant()) < 1e-12) return false;
  const Eigen::Vector2d l = m.inverse() * c;
  mount = Pose2(l.x(), l.y(), phi);
  return mount.isFinite();
}

double turnSquared(const std::vector<const LaserMountStep*>& steps) {
  double sum = 0.0;
  for (const LaserMountStep* s : steps) sum += s->odometry.yaw * s->odometry.yaw;
  return sum;
}

}  // namespace

std::string LaserMountFitConfig::validate() const {
  if (min_steps < 3) return "laser mount fit: min_steps must be at least 3";
  if (!(min_turn_squared > 0.0)) return "laser mount fit: min_turn_squared must be positive";
  if (!(max_step_m > 0.0)) return "laser mount fit: max_step_m must be positive";
  if (!(outlier_factor > 1.0)) return "laser mount fit: outlier_factor must be above 1";
  return "";
}

LaserMountFit fitLaserMount(const std::vector<LaserMountStep>& steps, const Pose2& assumed,
                            const LaserMountFitConfig& config) {
  LaserMountFit fit;
  fit.steps = steps.size();
  if (const std::string problem = config.validate(); !problem.empty()) {
    fit.reason = problem;
    return fit;
  }
  std::vector<const LaserMountStep*> use;
  for (const LaserMountStep& s : steps) {
    if (s.laser.isFinite() && s.odometry.isFinite() &&
        s.odometry.translation().norm() <= config.max_step_m &&
        s.laser.translation().norm() <= config.max_step_m)
      use.push_back(&s);
  }
  const auto refuse = [&](const std::string& why) {
    fit.ok = false;
    fit.reason = why;
    fit.used = use.size();
    fit.turn_squared = turnSquared(use);
    return fit;
  };
  if (use.size() < config.min_steps) return refuse("too few registered steps");
  if (turnSquared(use) < config.min_turn_squared)
    return refuse("too little turning to see where the laser sits");
  Pose2 mount;
  if (!solve(use, mount)) return refuse("singular fit");
  // Second fit without the outliers of the first.
  std::vector<double> r;
  r.reserve(use.size());
  for (const LaserMountStep* s : use) r.push_back(residual(*s, mount));
  std::vector<double> sorted = r;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                   sorted.end());
  const double limit = config.outlier_factor * std::max(sorted[sorted.size() / 2], 1e-6);
  std::vector<const LaserMountStep*> inliers;
  for (std::size_t i = 0; i < use.size(); ++i)
    if (r[i] <= limit) inliers.push_back(use[i]);
  use = inliers;
  if (use.size() < config.min_steps) return refuse("too few steps left without the outliers");
  if (turnSquared(use) < config.min_turn_squared)
    return refuse("too little turning left without the outliers");
  if (!solve(use, mount)) return refuse("singular fit");
  fit.ok = true;
  fit.mount = mount;
  fit.used = use.size();
  fit.turn_squared = turnSquared(use);
  fit.residual_m = meanResidual(use, mount);
  fit.residual_assumed_m = meanResidual(use, assumed);
  return fit;
}

std::vector<LaserMountStep> laserMountSteps(const std::vector<Pose2>& base_poses,
                                            const std::vector<Pose2>& odometry,
                                            const std::vector<bool>& registered,
                                            const Pose2& mount) {
  std::vector<LaserMountStep> steps;
  const std::size_t n = std::min({base_poses.size(), odometry.size(), registered.size()});
  for (std::size_t i = 1; i < n; ++i) {
    if (!registered[i - 1] || !registered[i]) continue;
    steps.push_back({Pose2::between(base_poses[i - 1] * mount, base_poses[i] * mount),
                     Pose2::between(odometry[i - 1], odometry[i])});
  }
  return steps;
}

}  // namespace sparse_nav::core
