#include "cloud_registration.hpp"

namespace sparse_nav::offline {

core::ScanUpdate registerCloud(core::Mapper& mapper, const std::vector<Eigen::Vector2d>& points,
                               const Eigen::Vector2d& sensor_origin, double stamp,
                               const std::optional<core::Pose2>& odometry) {
  // As SlamNodelet::registerGroup with one laser (lasers: 1): one SensorPoints, no no-return
  // ends (a cloud carries only the returns).
  core::SensorPoints sensor;
  sensor.points = points;
  sensor.sensor_origin = sensor_origin;
  return mapper.processPoints(std::vector<core::SensorPoints>{std::move(sensor)}, stamp, odometry);
}

}  // namespace sparse_nav::offline
