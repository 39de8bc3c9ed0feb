#include "cloud_registration.hpp"

namespace sparse_nav::offline {

core::ScanUpdate registerCloud(core::Mapper& mapper, const std::vector<Eigen::Vector2d>& points,
                               const Eigen::Vector2d& sensor_origin, double stamp,
                               const std::optional<core::Pose2>& odometry) {
  // As SlamNodelet::processCloud: no no-return ends (a cloud carries only the returns).
  return mapper.processPoints(points, sensor_origin, stamp, odometry);
}

}  // namespace sparse_nav::offline
