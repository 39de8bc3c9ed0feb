// Maximum speed-up of the simulator core alone (no ROS): the demo flat, the Simulator
// nodelet's default rates (100 Hz physics, 10 Hz scans of 360 beams to 10 m, 50 Hz odometry),
// the base roaming (a wobbling arc; after a collision it backs off turning for a second). Prints
// sim seconds per wall second, and the cost of a step and of a scan.
//
//   build/bin/simulator_speed [--sim-seconds 600] [--beams 360]

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "sparse_nav/core/sim/diff_drive_base.hpp"
#include "sparse_nav/core/sim/laser_simulator.hpp"
#include "sparse_nav/core/sim/odometry_noise.hpp"
#include "sparse_nav/io/sim_world.hpp"

#ifndef SPARSE_NAV_SOURCE_DIR
#define SPARSE_NAV_SOURCE_DIR "."
#endif

using namespace sparse_nav;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  double sim_seconds = 600.0;
  int beams = 360;
  std::string world_path = std::string(SPARSE_NAV_SOURCE_DIR) + "/data/worlds/flat.yaml";
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--sim-seconds") == 0) sim_seconds = std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--beams") == 0) beams = std::atoi(argv[i + 1]);
    if (std::strcmp(argv[i], "--world") == 0) world_path = argv[i + 1];
  }
  auto world =
      std::make_shared<core::sim::OccupancyWorld>(io::toSimWorld(io::readMapServerMap(world_path)));
  core::sim::DiffDriveBase base(core::sim::DiffDriveConfig{}, world, core::Pose2(3.5, 3.0, 0.0));
  core::sim::LaserSimConfig laser_config;
  laser_config.beams = beams;
  core::sim::LaserSimulator laser(laser_config, 1);
  core::sim::OdometryNoise odom(core::sim::OdometryNoiseConfig{}, 2);
  const double step = 0.01;
  const long steps = static_cast<long>(sim_seconds / step);
  double scan_seconds = 0.0, checksum = 0.0;
  long scans = 0, escape_until = 0;
  core::Pose2 odom_pose, last_truth = base.pose();
  const auto start = Clock::now();
  for (long i = 1; i <= steps; ++i) {
    // Roam: a wobbling arc; after a collision back off turning for a second, then go on.
    if (base.inContact()) escape_until = i + 100;
    if (i < escape_until) {
      base.step({-0.2, 1.5}, step);
    } else {
      base.step({0.6, 0.3 * std::sin(0.1 * i * step)}, step);
    }
    if (i % 2 == 0) {
      odom_pose = odom.apply(odom_pose, core::Pose2::between(last_truth, base.pose()));
      last_truth = base.pose();
    }
    if (i % 10 == 0) {
      const auto s0 = Clock::now();
      const core::LaserScan s = laser.scan(*world, base.pose(), i * step);
      scan_seconds += std::chrono::duration<double>(Clock::now() - s0).count();
      checksum += s.ranges[0];
      ++scans;
    }
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  std::printf("simulator_speed: %s, %.0f sim s, step %.3f s, %d beams at 10 Hz, odometry 50 Hz\n",
              world_path.c_str(), sim_seconds, step, beams);
  std::printf("wall %.3f s -> max speed-up x%.0f (sim s per wall s)\n", wall, sim_seconds / wall);
  std::printf(
      "per step (physics + share of scans) %.2f us; per scan %.1f us; collisions %llu, "
      "blocked steps %llu (checksum %.3f)\n",
      1e6 * wall / steps, 1e6 * scan_seconds / scans,
      static_cast<unsigned long long>(base.collisions()),
      static_cast<unsigned long long>(base.blockedSteps()), checksum);
  return 0;
}
