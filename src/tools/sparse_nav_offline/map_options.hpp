#pragma once
// sparse_nav_offline map's command line: the options, parsed and validated (a bad value is the
// user's mistake: UsageError, exit 2).

#include <string>
#include <vector>

#include "bag_scans.hpp"
#include "laser_mount.hpp"
#include "sparse_nav/core/slam/backend/batch_loop_closure.hpp"
#include "sparse_nav/core/slam/mapper.hpp"

namespace sparse_nav::offline {

struct MapOptions {
  std::string log, out;
  std::string odometry, init, icp, batch;
  bool quiet = false;
  core::MapperConfig config;
  core::BatchLoopClosureConfig batch_config;
  bool bag = false;  ///< the input is a rosbag
  BagScanOptions bag_options;
  std::string mount_mode = "log";  ///< --laser-mount as given
  LaserMountOption mount;
};

/// `help`: set when --help was given (the options are then not read).
MapOptions parseMapOptions(const std::vector<std::string>& argv, bool& help);

}  // namespace sparse_nav::offline
