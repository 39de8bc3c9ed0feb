#pragma once
// The parameters of the sparse_nav/Slam nodelet (frames, mode, map file, timing) plus the core
// MapperConfig, loaded and validated in one place so that a bad value refuses to start the
// nodelet with the parameter's name, and so that the loader is testable without the nodelet
// (test/ros/slam_params_test.cpp). config/slam.yaml documents every parameter.

#include <ros/node_handle.h>

#include <optional>
#include <string>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/slam/backend/batch_loop_closure.hpp"
#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/core/slam/slam_health.hpp"

namespace sparse_nav::ros_params {

struct SlamParams {
  enum class Mode { kMapping, kLocalization };

  std::string map_frame = "map";
  std::string odom_frame = "odom";  ///< "" (or use_odometry false): no odometry prior
  std::string base_frame = "base_link";
  bool use_odometry = true;
  Mode mode = Mode::kMapping;
  /// Default path of ~load_map (and of ~save_map without map_file_out); loaded at start when
  /// set: localization mode localizes on it, mapping mode continues it (when the file exists).
  std::string map_file;
  /// Mapping: where the autosave and the save on shutdown write ("" = neither), and ~save_map's
  /// default path when set.
  std::string map_file_out;
  /// Mapping: save to map_file_out every this many s of wall time while the map changes (0 =
  /// off); a crash or a power cut then loses at most that much.
  double autosave_period = 0.0;
  /// Pose of the base in the map at start of localization (after a map load); [x, y, yaw].
  std::optional<core::Pose2> initial_pose;
  double map_publish_period = 1.0;  ///< s, wall
  double map_resolution = 0.05;     ///< m, occupancy grid
  int tf_queue_size = 20;           ///< clouds waiting in the tf MessageFilter for odometry
  /// Lasers publishing into `points` (one LaserBridge each). With more than one, the clouds of
  /// one instant (stamps within merge_window of the first, one per viewpoint) are registered
  /// together as one scan.
  int lasers = 1;
  double merge_window = 0.05;        ///< s
  double transform_tolerance = 0.1;  ///< s the map -> odom tf is future-dated by
  double time_jump_tolerance = 1.0;  ///< s a stamp may go back before the map is reset
  /// Mapping: keep every scan (about 5 kB per 180-beam scan) for ~optimize, the batch loop
  /// closure of the whole run (core/slam/backend/batch_pass.hpp). false: ~optimize is refused.
  bool record_scans = true;
  /// At most this many poses in the published `trajectory` Path (evenly decimated over the run,
  /// the newest always in); in localization also the trajectory kept in memory (the newest
  /// ones), so a long run's memory stays bounded.
  int trajectory_max_poses = 2000;
  /// Mapping: the online back end (core/slam/backend/online_back_end.hpp, the batch pass's rules
  /// while mapping) on a worker thread; needs record_scans. (The Mapper's experimental pose graph,
  /// MapperConfig::loop_closure, is no longer reachable from the nodelet.)
  bool loop_closure = false;
  /// A back-end correction (online or ~optimize) moves the published map -> base_link by at most
  /// this per publish (m, rad); the rest follows with the next publishes.
  double max_correction_step_xy = 0.05;
  double max_correction_step_yaw = 0.02;
  /// The loop closure's rules, shared by the online back end and ~optimize's batch pass
  /// (back_end/* parameters: a few of core::BatchLoopClosureConfig's fields, the rest default;
  /// reject_back_faces follows the mapper's).
  core::BatchLoopClosureConfig back_end;
  /// /diagnostics: published every this many s (wall; diagnostic_updater's own parameter name).
  double diagnostic_period = 1.0;
  /// The health rules' thresholds (diagnostic_window, diagnostic_rejection_warn,
  /// diagnostic_stale_after, diagnostic_recent; core/slam/slam_health.hpp).
  core::SlamHealthConfig health;
  core::MapperConfig mapper;

  /// True when clouds wait for (and are registered with) tf odom_frame <- base_frame.
  bool odometry() const { return use_odometry && !odom_frame.empty(); }
};

const char* toString(SlamParams::Mode mode);

/// Fills `params` (starting from its current values) from the private node handle and
/// validates them. Returns "" or a message starting with "parameter NAME".
std::string loadSlamParams(const ros::NodeHandle& pnh, SlamParams& params);

/// The effective nodelet parameters (not the mapper's), one line, for logging at start.
std::string describe(const SlamParams& params);

}  // namespace sparse_nav::ros_params
