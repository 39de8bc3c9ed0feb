// The Slam nodelet's services (~reset, ~save_map, ~load_map, ~optimize, ~relocalize) and the
// start of its online back end (slam_nodelet.hpp, slam.cpp).
#include "slam_nodelet.hpp"

namespace sparse_nav {

namespace conv = ros_conversions;

bool SlamNodelet::resetService(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (params_.mode == SlamParams::Mode::kLocalization) {
    res.success = false;
    res.message = "localization mode: the loaded map is kept (use ~load_map to replace it)";
    return true;
  }
  resetMap();
  last_stamp_ = ros::Time();
  res.success = true;
  res.message = "map and trajectory reset";
  NODELET_INFO("Slam: reset by service");
  return true;
}

bool SlamNodelet::saveMapService(SaveMap::Request& req, SaveMap::Response& res) {
  const std::string& default_path =
      params_.map_file_out.empty() ? params_.map_file : params_.map_file_out;
  const std::string path = req.path.empty() ? default_path : req.path;
  if (path.empty()) {
    res.success = false;
    res.message = "no path given and parameters map_file_out and map_file are empty";
    return true;
  }
  const SlamMapWriter::Result r = map_writer_.write(path, captureForSave());
  res.success = r.ok;
  res.message = r.message;
  if (r.ok)
    NODELET_INFO("Slam: %s", r.message.c_str());
  else
    NODELET_WARN("Slam: save_map failed: %s", r.message.c_str());
  return true;
}

std::string SlamNodelet::loadMapFile(const std::string& path) {
  io::MapFile file;
  try {
    // Reads and validates everything, unlocked: the Slam's own map file (any version), or a
    // map_server map (gmapping, slam_toolbox, a floor plan) converted to map points and free
    // space.
    file = readSlamMap(path, params_.mapper.map.eps_d, params_.mapper.free_space.resolution);
  } catch (const std::exception& e) {
    return e.what();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  std::string loaded;
  try {  // validates first; throws before replacing anything
    loaded = loadIntoSlam(file, path, params_.mode == SlamParams::Mode::kMapping,
                          params_.initial_pose, *mapper_, record_);
  } catch (const std::exception& e) {
    return std::string("map not loaded: ") + e.what();
  }
  stamps_.clear();
  ++map_generation_;
  record_covers_map_ = !record_.empty();  // a continued map's record goes on
  record_loaded_ = record_.size();
  last_loops_ = file.loops;
  have_map_ = true;
  health_.restart();
  ++map_version_;
  ++trajectory_version_;
  if (!loaded.empty()) NODELET_INFO("Slam: %s", loaded.c_str());
  return {};
}

bool SlamNodelet::loadMapService(LoadMap::Request& req, LoadMap::Response& res) {
  const std::string path = req.path.empty() ? params_.map_file : req.path;
  if (path.empty()) {
    res.success = false;
    res.message = "no path given and parameter map_file is empty";
    return true;
  }
  if (const std::string error = loadMapFile(path); !error.empty()) {
    res.success = false;
    res.message = error;
    NODELET_WARN("Slam: load_map failed, live map kept: %s", error.c_str());
    return true;
  }
  std::size_t points = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    points = mapper_->map().size();
  }
  res.success = true;
  res.message = "loaded " + std::to_string(points) + " points from " + path;
  NODELET_INFO("Slam: %s", res.message.c_str());
  return true;
}

void SlamNodelet::resetMap() {
  mapper_->reset();
  stamps_.clear();
  callback_ms_.clear();
  restartRecord(true);
  health_.restart();
  ++map_version_;
  ++trajectory_version_;
}

void SlamNodelet::restartRecord(bool covers_map) {
  record_.clear();
  record_covers_map_ = covers_map;
  record_loaded_ = 0;
  last_loops_.clear();
  ++map_generation_;
}

MapSaveCapture SlamNodelet::captureForSave() {
  MapSaveCapture c;
  std::lock_guard<std::mutex> lock(mutex_);
  c.map = mapper_->snapshot();  // copies; converting and writing happen unlocked
  c.pose = mapper_->pose();
  if (params_.mode == SlamParams::Mode::kMapping && record_covers_map_ && !record_.empty() &&
      record_.size() == record_loaded_ + mapper_->trajectory().size()) {
    c.record = record_;  // shares the recorded scans
    c.loops = last_loops_;
  }
  c.map_version = map_version_;
  return c;
}

bool SlamNodelet::optimizeService(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  // With the online back end its worker holds the mutex for one iteration at a time: wait for it.
  std::unique_lock<std::mutex> running(optimize_mutex_, std::defer_lock);
  if (back_end_)
    running.lock();
  else
    running.try_lock();
  res.success = false;
  if (!running) {
    res.message = "an optimisation is already running";
    return true;
  }
  core::BatchPass record;
  core::OdometryNoiseAlphas noise;
  std::uint64_t generation = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (params_.mode != SlamParams::Mode::kMapping)
      res.message = "localization mode: the loaded map is not optimised";
    else if (!params_.record_scans)
      res.message = "record_scans is false: no scans recorded";
    else if (!record_covers_map_)
      res.message =
          "the map was loaded from a file without a record of scans (format 1, a map_server map "
          "or saved without record_scans): its scans cannot be corrected (~reset first)";
    else if (record_.size() < 2 || record_.size() != record_loaded_ + mapper_->trajectory().size())
      res.message = "nothing to optimise yet (" + std::to_string(record_.size()) + " scans)";
    if (!res.message.empty()) return true;
    record = record_;  // shares the recorded scans
    // The odometry edges take the front end's noise estimate without the registrations' own
    // error, as sparse_nav_offline's batch pass does.
    noise = mapper_->odometryNoise().odometryOnly(params_.mapper.info_floor_xy,
                                                  params_.mapper.info_floor_yaw);
    generation = map_generation_;
  }
  core::BatchPassResult result = record.run(params_.mapper, &noise);
  const std::size_t corrected = result.scans;
  // As the online back end's hand-over: the scans of the meantime outside the lock, mostly.
  for (int round = 0; round < 3; ++round) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (generation != map_generation_ || record_.size() <= result.scans + 2) break;
      record = record_;
    }
    record.catchUp(result, record.size());
  }
  core::Pose2 correction;
  std::size_t points = 0;
  std::string latency;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (generation != map_generation_) {
      res.message = "the map was reset or replaced during the optimisation: result dropped";
      return true;
    }
    const core::Pose2 base_before = mapper_->pose();
    correction = record_.adopt(result, *mapper_);  // the scans of the meantime, and tracking
    mapper_ = std::move(result.map);
    if (record_loaded_ > 0) {  // the loaded sessions' scans are in the trajectory now
      stamps_.clear();
      for (std::size_t k = 0; k < record_.size(); ++k) stamps_.emplace_back(record_.stamp(k));
      record_loaded_ = 0;
    }
    last_loops_ = result.result.loops;
    points = mapper_->map().size();
    smoother_->correct(correction, base_before);
    if (back_end_) back_end_->rebase(record_.poses(), generation);
    latency = callbackLatency();
    ++map_version_;
    ++trajectory_version_;
  }
  publishTrajectory();  // at once: a caller (bag_player) reads the corrected one next
  char text[480];
  std::snprintf(text, sizeof(text),
                "%zu scans, %d loops over %d keyframes%s; %.0f ms + %.0f ms map rebuild, %zu map "
                "points; pose moved by (%.3f m, %.3f m, %.4f rad); scan callback %s",
                corrected, result.result.kept, result.result.keyframes,
                result.result.applied ? "" : " (no loop, or all agree: poses kept)", result.ms,
                result.rebuild_ms, points, correction.x, correction.y, correction.yaw,
                latency.c_str());
  res.success = true;
  res.message = text;
  NODELET_INFO("Slam: ~optimize: %s", text);
  if (back_end_)
    NODELET_INFO("Slam: online back end at ~optimize: %s", back_end_->summary().c_str());
  return true;
}

void SlamNodelet::startBackEnd() {
  SlamBackEnd::Hooks hooks;
  hooks.snapshot = [this] {
    SlamBackEnd::Snapshot snap;
    std::lock_guard<std::mutex> lock(mutex_);
    snap.generation = map_generation_;
    snap.usable = params_.record_scans && record_covers_map_ &&
                  record_.size() == mapper_->trajectory().size();
    if (!snap.usable) return snap;
    snap.record = record_;  // shares the recorded scans
    snap.noise = mapper_->odometryNoise().odometryOnly(params_.mapper.info_floor_xy,
                                                       params_.mapper.info_floor_yaw);
    return snap;
  };
  hooks.apply = [this](core::BatchPassResult& rebuilt,
                       std::uint64_t generation) -> std::optional<SlamBackEnd::Applied> {
    // The scans recorded since the worker's snapshot go into the rebuilt map outside the lock
    // (a worker that fell behind would otherwise hold it, and the scan callback, for hundreds
    // of insertions); adopt() under it then has the last few left.
    for (int round = 0; round < 3; ++round) {
      core::BatchPass copy;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (generation != map_generation_) return std::nullopt;
        if (record_.size() <= rebuilt.scans + 2) break;
        copy = record_;  // shares the recorded scans
      }
      copy.catchUp(rebuilt, copy.size());
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (generation != map_generation_) return std::nullopt;  // reset or replaced meanwhile
    SlamBackEnd::Applied applied;
    applied.base_before = mapper_->pose();
    applied.correction = record_.adopt(rebuilt, *mapper_);  // the scans of the meantime
    mapper_ = std::move(rebuilt.map);
    applied.map_points = mapper_->map().size();
    smoother_->correct(applied.correction, applied.base_before);
    ++map_version_;
    ++trajectory_version_;
    return applied;
  };
  back_end_ =
      std::make_unique<SlamBackEnd>(params_.back_end, params_.mapper, params_.map_frame,
                                    getMTPrivateNodeHandle(), optimize_mutex_, std::move(hooks));
}

std::string SlamNodelet::callbackLatency() const {
  if (callback_ms_.count() == 0) return "latency: no scans";
  char text[160];
  std::snprintf(text, sizeof(text), "latency p50 %.3f ms, p99 %.3f ms, max %.3f ms over %llu scans",
                callback_ms_.quantile(0.5), callback_ms_.quantile(0.99), callback_ms_.max(),
                static_cast<unsigned long long>(callback_ms_.count()));
  return text;
}

bool SlamNodelet::relocalizeService(Relocalize::Request& req, Relocalize::Response& res) {
  std::optional<core::Pose2> hint;
  if (req.use_hint) hint = core::Pose2(req.x, req.y, req.yaw);
  std::lock_guard<std::mutex> lock(mutex_);
  if (const std::string error = mapper_->requestRelocalization(hint, req.radius, req.yaw_tolerance);
      !error.empty()) {
    res.success = false;
    res.message = error;
    return true;
  }
  char text[200];
  if (hint)
    std::snprintf(
        text, sizeof(text),
        "searching within %.2f m of (%.2f, %.2f) and %.2f rad of %.2f with the next scans",
        req.radius, req.x, req.y, std::min(req.yaw_tolerance, M_PI), req.yaw);
  else
    std::snprintf(text, sizeof(text), "searching the whole map (%zu points) with the next scans",
                  mapper_->map().size());
  res.success = true;
  res.message = text;
  NODELET_INFO("Slam: ~relocalize: %s", text);
  return true;
}

}  // namespace sparse_nav
