#include "slam_map_storage.hpp"

#include <ros/console.h>

#include <chrono>
#include <cstdio>
#include <exception>

#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/io/map_server_snapshot.hpp"
#include "sparse_nav/io/map_session.hpp"

namespace sparse_nav {

SlamMapWriter::Result SlamMapWriter::write(const std::string& path, const MapSaveCapture& capture) {
  std::lock_guard<std::mutex> writing(write_mutex_);
  {
    std::lock_guard<std::mutex> lock(state_mutex_);
    writing_ = true;
  }
  const auto start = std::chrono::steady_clock::now();
  Result r;
  std::size_t scans = 0;
  try {
    const core::BatchPass* record = capture.record ? &*capture.record : nullptr;
    const io::MapFile file = io::mapFileOf(capture.map, capture.pose, record, capture.loops);
    scans = file.scans.size();
    io::saveMapFile(path, file);  // atomic: the old file stays whole if this fails
    r.ok = true;
  } catch (const std::exception& e) {  // core::InputError (I/O), std::invalid_argument
    r.message = e.what();
  }
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::lock_guard<std::mutex> lock(state_mutex_);
  writing_ = false;
  if (!r.ok) return r;
  saved_version_ = capture.map_version;
  char text[160];
  std::snprintf(text, sizeof(text), "saved %zu points, %zu keyframes, %zu recorded scans to ",
                capture.map.points.size(), capture.map.keyframes.size(), scans);
  char timing[48];
  std::snprintf(timing, sizeof(timing), " (%.1f ms)", ms);
  r.message = text + path + timing;
  return r;
}

bool SlamMapWriter::autosaveDue(std::uint64_t map_version) {
  std::lock_guard<std::mutex> lock(state_mutex_);
  return !writing_ && (!saved_version_ || *saved_version_ != map_version);
}

void SlamMapWriter::startAutosave(ros::NodeHandle& nh, ros_guard::CallbackGuard& guard,
                                  double period, const std::string& path, Capture capture) {
  if (!(period > 0.0) || path.empty()) return;
  timer_ = nh.createWallTimer(
      ros::WallDuration(period),
      [this, &guard, path, capture = std::move(capture)](const ros::WallTimerEvent&) {
        guard.run("autosave timer", [&] { autosave(path, capture); });
      });
}

void SlamMapWriter::autosave(const std::string& path, const Capture& capture) {
  MapSaveCapture c = capture();
  if (!autosaveDue(c.map_version)) return;  // unchanged since the last save, or one running
  const Result r = write(path, c);
  if (r.ok)
    ROS_DEBUG("Slam: autosave: %s", r.message.c_str());
  else
    ROS_WARN_THROTTLE(60.0, "Slam: autosave failed (retried at the next period): %s",
                      r.message.c_str());
}

void SlamMapWriter::saveOnShutdown(const std::string& path, const Capture& capture) {
  if (path.empty()) return;
  const MapSaveCapture c = capture();
  if (c.map.points.empty()) return;
  const Result r = write(path, c);
  if (r.ok)
    ROS_INFO("Slam: on shutdown: %s", r.message.c_str());
  else
    ROS_ERROR("Slam: the save on shutdown failed: %s", r.message.c_str());
}

io::MapFile readSlamMap(const std::string& path, double eps_d, double free_resolution) {
  if (io::isMapFile(path)) return io::loadMapFile(path);
  io::MapFile file;
  file.map = io::loadLocalizationMap(path, eps_d, free_resolution);  // map_server YAML
  return file;
}

std::string loadIntoSlam(const io::MapFile& file, const std::string& path, bool mapping,
                         const std::optional<core::Pose2>& initial_pose, core::Mapper& mapper,
                         core::BatchPass& record) {
  if (!mapping) {
    mapper.loadSnapshot(file.map);
    if (initial_pose) mapper.setPose(*initial_pose);
    record.clear();
    return "";
  }
  const io::SessionStart start = io::continueMapping(file, initial_pose, mapper, record);
  char text[160];
  std::snprintf(text, sizeof(text),
                "' (format %u, %zu points, %zu recorded scans); start: ", file.version,
                file.map.points.size(), file.scans.size());
  return "continuing map file '" + path + text + start.source;
}

}  // namespace sparse_nav
