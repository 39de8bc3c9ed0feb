#include "sparse_nav/core/sim/laser_simulator.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace sparse_nav::core::sim {

std::string LaserSimConfig::validate() const {
  if (beams < 2 || beams > 100000) return "beams must be in [2, 100000]";
  if (!(std::isfinite(field_of_view) && field_of_view > 0.0 && field_of_view <= 2.0 * M_PI + 1e-9))
    return "field_of_view must be in (0, 2 pi]";
  if (!(std::isfinite(range_min) && range_min >= 0.0)) return "range_min must be >= 0";
  if (!(std::isfinite(range_max) && range_max > range_min)) return "range_max must be > range_min";
  if (!(std::isfinite(noise_sigma) && noise_sigma >= 0.0)) return "noise_sigma must be >= 0";
  if (!mounting.isFinite()) return "mounting must be finite";
  return "";
}

double LaserSimConfig::angleMin() const { return -0.5 * field_of_view; }

double LaserSimConfig::angleIncrement() const {
  const bool full_circle = field_of_view >= 2.0 * M_PI - 1e-9;
  return full_circle ? field_of_view / beams : field_of_view / (beams - 1);
}

LaserSimulator::LaserSimulator(const LaserSimConfig& config, std::uint64_t seed)
    : config_(config), rng_(seed), noise_(0.0, 1.0) {
  if (std::string e = config_.validate(); !e.empty()) throw std::invalid_argument(e);
}

LaserScan LaserSimulator::scan(const OccupancyWorld& world, const Pose2& base_pose, double stamp,
                               const std::vector<Disc>& discs) {
  LaserScan s;
  s.stamp = stamp;
  s.angle_min = config_.angleMin();
  s.angle_increment = config_.angleIncrement();
  s.range_min = config_.range_min;
  s.range_max = config_.range_max;
  s.laser_in_base = config_.mounting;
  s.ranges.resize(static_cast<std::size_t>(config_.beams));
  const Pose2 laser = base_pose * config_.mounting;
  const float no_return = config_.no_return == NoReturnReport::kRangeMax
                              ? static_cast<float>(config_.range_max)
                              : std::numeric_limits<float>::infinity();
  for (int i = 0; i < config_.beams; ++i) {
    const double angle = laser.yaw + s.angle_min + i * s.angle_increment;
    double r = world.castRay(laser.x, laser.y, angle, config_.range_max);
    if (!discs.empty()) {
      const Eigen::Vector2d origin(laser.x, laser.y), direction(std::cos(angle), std::sin(angle));
      for (const Disc& d : discs) {
        const double hit = rayDiscDistance(origin, direction, d);
        if (hit <= config_.range_max && !(hit >= r)) r = hit;
      }
    }
    // The noise is drawn for every beam, so a beam's noise does not depend on what others hit.
    const double noisy = r + config_.noise_sigma * noise_(rng_);
    s.ranges[static_cast<std::size_t>(i)] = std::isfinite(r) && noisy < config_.range_max
                                                ? static_cast<float>(std::max(0.0, noisy))
                                                : no_return;
  }
  return s;
}

}  // namespace sparse_nav::core::sim
