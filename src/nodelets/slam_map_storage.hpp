#pragma once
// The Slam nodelet's map files (nodelets/slam.cpp): what ~save_map, the autosave and the save
// on shutdown write, and what a map_file loaded at start gives. The rules of a continued
// session (its start pose, the odometry restart) are io/map_session.hpp's.
//
// A save copies under the Slam's lock only what is cheap to copy (the map snapshot, the pose,
// the BatchPass, whose scans are shared and immutable) and converts, serialises and writes
// outside it (io/atomic_file: a crash mid-write leaves the previous file whole), so a save of a
// large record never delays a scan.

#include <ros/node_handle.h>
#include <ros/wall_timer.h>

#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/slam/backend/batch_pass.hpp"
#include "sparse_nav/core/slam/map_snapshot.hpp"
#include "sparse_nav/io/map_file.hpp"
#include "sparse_nav/ros/callback_guard.hpp"

namespace sparse_nav {

/// What a save needs, copied under the Slam's lock.
struct MapSaveCapture {
  core::MapSnapshot map;
  core::Pose2 pose;
  /// The record of scans, when it covers the map (the map file then continues with its graph).
  std::optional<core::BatchPass> record;
  std::vector<core::BatchLoop> loops;  ///< of the last ~optimize, indices into the record
  std::uint64_t map_version = 0;       ///< the Slam's map_version_ at the copy
};

/// Writes map files, one at a time (~save_map, the autosave timer and the shutdown may meet).
class SlamMapWriter {
 public:
  struct Result {
    bool ok = false;
    std::string message;  ///< what was saved and where, or why not
  };
  using Capture = std::function<MapSaveCapture()>;
  /// Converts, serialises and writes `capture` to `path` atomically.
  Result write(const std::string& path, const MapSaveCapture& capture);
  /// Every `period` s (wall; 0: never) on `nh`'s queue (the multi-threaded one: never the
  /// scans' thread), through `guard`: a save of capture() to `path` when the map changed since
  /// the last save of any kind and no save is running. A failure is logged (throttled) and
  /// retried at the next tick.
  void startAutosave(ros::NodeHandle& nh, ros_guard::CallbackGuard& guard, double period,
                     const std::string& path, Capture capture);
  void stopAutosave() { timer_.stop(); }
  /// The last save, when the nodelet is unloaded (the manager's shutdown, e.g. roslaunch's
  /// SIGINT): to `path` ("" = none), unless the map is empty (an older file is then kept).
  void saveOnShutdown(const std::string& path, const Capture& capture);

 private:
  bool autosaveDue(std::uint64_t map_version);
  void autosave(const std::string& path, const Capture& capture);

  std::mutex write_mutex_;  ///< held while a file is written
  std::mutex state_mutex_;  ///< guards saved_version_ (never held while writing)
  std::optional<std::uint64_t> saved_version_;
  bool writing_ = false;
  ros::WallTimer timer_;
};

/// A map to continue or localize on: the Slam's own map file (any version, with its graph when
/// it has one), or a map_server YAML converted to a snapshot (no graph). Throws
/// core::InputError / std::exception naming the file.
io::MapFile readSlamMap(const std::string& path, double eps_d, double free_resolution);

/// Puts a read map file (from `path`) into the Slam's mapper and record; throws
/// std::invalid_argument with nothing changed when the map does not fit the mapper. Mapping
/// continues it (io::continueMapping: its record restored, empty when the file has none);
/// localization loads the map alone (tracking from `initial_pose` if set) and empties the
/// record. Returns the log line of a continued map ("" in localization).
std::string loadIntoSlam(const io::MapFile& file, const std::string& path, bool mapping,
                         const std::optional<core::Pose2>& initial_pose, core::Mapper& mapper,
                         core::BatchPass& record);

}  // namespace sparse_nav
