#pragma once
// SE(2) pose in REP-103 units (metres, radians, yaw counter-clockwise about +z).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace sparse_nav::core {

/// Wraps an angle to (-pi, pi].
inline double normalizeAngle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

/// A rigid 2D transform: p_parent = R(yaw) * p_child + (x, y).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;

  Pose2() = default;
  Pose2(double x_, double y_, double yaw_) : x(x_), y(y_), yaw(yaw_) {}

  Eigen::Vector2d translation() const { return {x, y}; }
  Eigen::Matrix2d rotation() const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    Eigen::Matrix2d r;
    r << c, -s, s, c;
    return r;
  }
  Eigen::Vector2d transform(const Eigen::Vector2d& p) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {c * p.x() - s * p.y() + x, s * p.x() + c * p.y() + y};
  }
  /// this ⊕ other (apply `other` in this pose's frame).
  Pose2 operator*(const Pose2& o) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {x + c * o.x - s * o.y, y + s * o.x + c * o.y, normalizeAngle(yaw + o.yaw)};
  }
  Pose2 inverse() const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {-(c * x + s * y), -(-s * x + c * y), normalizeAngle(-yaw)};
  }
  /// Relative pose from a to b: a.inverse() * b.
  static Pose2 between(const Pose2& a, const Pose2& b) { return a.inverse() * b; }
  Eigen::Isometry2d toIsometry() const {
    Eigen::Isometry2d t = Eigen::Isometry2d::Identity();
    t.linear() = rotation();
    t.translation() = translation();
    return t;
  }
  static Pose2 fromIsometry(const Eigen::Isometry2d& t) {
    return {t.translation().x(), t.translation().y(),
            std::atan2(t.linear()(1, 0), t.linear()(0, 0))};
  }
  bool isFinite() const { return std::isfinite(x) && std::isfinite(y) && std::isfinite(yaw); }
};

}  // namespace sparse_nav::core
