#pragma once
// A simulated planar laser: beams ray-cast into the OccupancyWorld from the laser's mounting on
// the base, with Gaussian range noise. Beams without a return within range_max are reported the
// way real drivers do it, configurable: range_max itself (most drivers; the core's LaserScan
// reads range_max as "no return") or +inf (REP-117). Seeded and deterministic.

#include <cstdint>
#include <random>
#include <string>

#include "sparse_nav/core/common/laser_scan.hpp"
#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/sim/occupancy_world.hpp"
#include "sparse_nav/core/sim/walking_people.hpp"

namespace sparse_nav::core::sim {

enum class NoReturnReport { kRangeMax, kInfinity };

struct LaserSimConfig {
  int beams = 360;
  double field_of_view = 2.0 * M_PI;  ///< rad, centred on the laser's +x; 2 pi = full circle
  double range_min = 0.05;            ///< m
  double range_max = 10.0;            ///< m
  double noise_sigma = 0.01;          ///< m, standard deviation of the range noise
  NoReturnReport no_return = NoReturnReport::kRangeMax;
  Pose2 mounting{0.1, 0.0, 0.0};  ///< laser in the base frame
  std::string validate() const;

  /// angle_min = -fov/2; a full circle has beams * increment = 2 pi (no duplicate beam), a
  /// partial one spans the field exactly: increment = fov / (beams - 1).
  double angleMin() const;
  double angleIncrement() const;
};

class LaserSimulator {
 public:
  LaserSimulator(const LaserSimConfig& config, std::uint64_t seed);  ///< throws invalid_argument
  LaserSimulator(const LaserSimulator&) = delete;
  LaserSimulator& operator=(const LaserSimulator&) = delete;

  /// One scan from the base at `base_pose` (map frame). Readings: true range + N(0, sigma^2),
  /// at least 0; a reading at or beyond range_max (with the noise) is a no-return beam.
  /// `discs` are moving obstacles drawn on top of the world (walking people), map frame.
  LaserScan scan(const OccupancyWorld& world, const Pose2& base_pose, double stamp,
                 const std::vector<Disc>& discs = {});
  const LaserSimConfig& config() const { return config_; }

 private:
  LaserSimConfig config_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_;
};

}  // namespace sparse_nav::core::sim
