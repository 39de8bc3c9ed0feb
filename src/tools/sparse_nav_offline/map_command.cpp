// sparse_nav_offline map: runs the SLAM over a whole log and writes the result files of
// docs/DESIGN.md ("Offline tool"). The log's pose fields are the reference trajectory and are
// never given to the mapper; only its odometry is, and not even that with --odometry none.
// A rosbag (recognised by its magic) goes through the nodelet pipeline's own conversions and
// core entry point (bag_scans.hpp, cloud_registration.hpp), so that `map` on a bag gives the
// trajectory the LaserBridge + Slam nodelets give when the bag is replayed.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "args.hpp"
#include "bag_scans.hpp"
#include "cloud_registration.hpp"
#include "commands.hpp"
#include "laser_mount.hpp"
#include "map_options.hpp"
#include "map_picture.hpp"
#include "output_dir.hpp"
#include "peak_rss.hpp"
#include "progress_bar.hpp"
#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/core/slam/backend/batch_pass.hpp"
#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/core/slam/occupancy_render.hpp"
#include "sparse_nav/io/image.hpp"
#include "sparse_nav/io/json_writer.hpp"
#include "sparse_nav/io/log_reader.hpp"
#include "sparse_nav/io/map_file.hpp"
#include "sparse_nav/io/map_server_map.hpp"
#include "sparse_nav/io/map_session.hpp"
#include "sparse_nav/io/pcd.hpp"
#include "sparse_nav/io/tum.hpp"
#include "timing_summary.hpp"

namespace sparse_nav::offline {
namespace {

constexpr double kOccupancyResolution = 0.05;  ///< map.pgm cell edge (m)
using Clock = std::chrono::steady_clock;

/// Scans in the log, for the progress bar's total: a second parse, done only for a terminal.
std::size_t countScans(const std::string& log) {
  auto reader = io::openLog(log);
  io::LogRecord record;
  std::size_t n = 0;
  while (reader->next(record)) ++n;
  return n;
}

struct RunResult {
  std::vector<double> stamps;
  /// --batch-loops on: the run recorded for the batch pass.
  core::BatchPass batch;
  /// Bag input only: per scan, its entry in mapper.trajectory(), or none for a scan the nodelet
  /// pipeline would have skipped (held_pose then holds the pose at that moment).
  std::vector<std::optional<std::size_t>> mapper_index;
  std::vector<core::Pose2> held_pose;
  std::size_t bad_scans = 0, no_laser_tf = 0, no_odometry = 0;
  std::string odometry_source;
  core::ScanFilterStats bridge_filtered;
  std::vector<double> scan_ms;
  std::size_t beams = 0;  ///< largest beam count of a scan
  std::size_t odometry_scans = 0;
  std::string format;
  double wall_s = 0.0;
};

/// `mount`: the laser mounting every scan gets instead of the log's; `evidence`: filled with
/// what the mounting fit needs; `record_batch` false for a calibration pass.
RunResult runMapper(const MapOptions& o, core::Mapper& mapper,
                    const std::optional<core::Pose2>& mount, MountEvidence* evidence,
                    bool record_batch) {
  RunResult r;
  r.batch = core::BatchPass(o.batch_config);
  // The counting pass stays outside the wall time, so wall_s does not depend on the terminal.
  const bool show_progress = !o.quiet && ProgressBar::stderrIsTerminal();
  const std::size_t total = show_progress ? countScans(o.log) : 0;
  const auto wall_start = Clock::now();
  auto reader = io::openLog(o.log);
  r.format = reader->formatName();
  ProgressBar progress(total, show_progress);

  io::LogRecord record;
  while (reader->next(record)) {
    std::optional<core::Pose2> odometry;
    if (o.odometry == "log" && record.has_odometry) {
      odometry = record.odometry;
      ++r.odometry_scans;
    }
    if (mount) record.scan.laser_in_base = *mount;
    // record.logged_pose is the reference: deliberately not used here.
    const auto t0 = Clock::now();
    const core::ScanUpdate up = mapper.processScan(record.scan, odometry);
    const auto t1 = Clock::now();
    r.scan_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    if (o.batch == "on" && record_batch) r.batch.record(record.scan, up, odometry, mapper);
    if (evidence && odometry) {
      if (!evidence->mount) evidence->mount = record.scan.laser_in_base;
      evidence->odometry.push_back(*odometry);
      evidence->poses.push_back(up.pose);
      evidence->registered.push_back(up.status == core::ScanUpdate::Status::kFirst ||
                                     up.status == core::ScanUpdate::Status::kRegistered);
    }
    r.stamps.push_back(record.scan.stamp);
    r.beams = std::max(r.beams, record.scan.ranges.size());
    progress.update(r.stamps.size());
  }
  progress.finish();
  if (r.stamps.empty()) throw core::InputError(o.log + ": the log holds no scans");
  r.wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  return r;
}

void printNewNotes(const BagScanSource& source, std::size_t& printed) {
  for (; printed < source.notes().size(); ++printed)
    std::cerr << kProgram << ": note: " << source.notes()[printed] << std::endl;
}

RunResult runBagMapper(const MapOptions& o, core::Mapper& mapper) {
  RunResult r;
  r.batch = core::BatchPass(o.batch_config);
  const auto wall_start = Clock::now();
  BagScanSource source(o.log, o.bag_options);
  r.format = "rosbag sensor_msgs/LaserScan";
  r.odometry_source = source.odometrySource();
  std::size_t notes_printed = 0;
  printNewNotes(source, notes_printed);
  ProgressBar progress(source.scanCount(), !o.quiet && ProgressBar::stderrIsTerminal());

  BagScan scan;
  while (source.next(scan)) {
    printNewNotes(source, notes_printed);
    r.stamps.push_back(scan.stamp);
    r.beams = std::max(r.beams, scan.beams);
    if (scan.status == BagScan::Status::kOk) {
      if (scan.odometry) ++r.odometry_scans;
      const auto t0 = Clock::now();
      const core::ScanUpdate up =
          registerCloud(mapper, scan.points, scan.sensor_origin, scan.stamp, scan.odometry);
      const auto t1 = Clock::now();
      r.scan_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      // As the Slam nodelet records it for ~optimize (one laser, returns only).
      if (o.batch == "on")
        r.batch.record({core::SensorPoints{scan.points, scan.sensor_origin, {}}}, scan.stamp, up,
                       scan.odometry, mapper);
      r.mapper_index.emplace_back(mapper.trajectory().size() - 1);
      r.held_pose.emplace_back();
    } else {
      // The nodelets would skip this scan (no pose for it); it still gets its line.
      std::size_t& count = scan.status == BagScan::Status::kBadScan     ? r.bad_scans
                           : scan.status == BagScan::Status::kNoLaserTf ? r.no_laser_tf
                                                                        : r.no_odometry;
      if (++count == 1)
        std::cerr << kProgram << ": note: scan at " << scan.stamp << " s skipped as the "
                  << "nodelets would skip it (" << scan.problem << "); further ones counted in "
                  << "stats.json" << std::endl;
      r.mapper_index.emplace_back();
      r.held_pose.push_back(mapper.pose());
    }
    progress.update(r.stamps.size());
  }
  progress.finish();
  r.bridge_filtered = source.filtered();
  r.wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  return r;
}

/// One pose per input scan, in input order.
std::vector<core::Pose2> scanTrajectory(const RunResult& r, const core::Mapper& mapper) {
  if (r.mapper_index.empty()) return mapper.trajectory();
  std::vector<core::Pose2> out;
  out.reserve(r.mapper_index.size());
  for (std::size_t i = 0; i < r.mapper_index.size(); ++i)
    out.push_back(r.mapper_index[i] ? mapper.trajectory().at(*r.mapper_index[i]) : r.held_pose[i]);
  return out;
}

void writeTrajectory(const std::string& path, const RunResult& r,
                     const std::vector<core::Pose2>& trajectory) {
  // One line per input scan, or evaluation by order would silently compare the wrong poses.
  if (trajectory.size() != r.stamps.size())
    throw std::logic_error("mapper returned " + std::to_string(trajectory.size()) + " poses for " +
                           std::to_string(r.stamps.size()) + " scans");
  std::vector<io::StampedPose> poses(trajectory.size());
  for (std::size_t i = 0; i < poses.size(); ++i) poses[i] = {r.stamps[i], trajectory[i]};
  io::writeTum(path, poses);
}

/// map.pgm / map.yaml rendered and written a row at a time (the campus log's dense grid and
/// image at 0.05 m were 27 MB each).
void writeOccupancy(const std::string& dir, const core::Mapper& mapper) {
  const core::OccupancyRowRenderer rows(mapper.map(), mapper.freeSpace(), kOccupancyResolution);
  if (rows.width() == 0) {  // nothing observed at all: still a valid (unknown) map_server map
    io::writeMapServerMap(dir + "/map.pgm", dir + "/map.yaml", {core::kOccupancyUnknown}, 1, 1,
                          kOccupancyResolution, 0.0, 0.0);
    return;
  }
  io::writeMapServerMapRows(dir + "/map.pgm", dir + "/map.yaml", rows.width(), rows.height(),
                            rows.resolution(), rows.originX(), rows.originY(),
                            [&rows](int y, std::int8_t* out) { rows.renderRow(y, out); });
}

/// The front end's tracking record, kept past the front end's lifetime (the batch pass frees it).
struct TrackingReport {
  core::TrackingState state = core::TrackingState::kTracking;
  std::vector<core::LostEpisode> episodes;
  core::OdometryNoiseAlphas noise, batch_noise;
  long noise_samples = 0;
  bool ends_registered = false;  ///< the last scan was registered (and tracking)
};

io::Json trackingJson(const core::MapperCounters& c, const TrackingReport& t) {
  io::Json j = io::Json::object();
  j["state_at_end"] = core::toString(t.state);
  j["ends_registered"] = t.ends_registered;
  j["lost_episodes"] = c.lost_episodes;
  j["lost_scans"] = c.lost_scans;
  j["recoveries"] = c.recoveries;
  j["relocalization_searches"] = c.relocalization_searches;
  j["relocalizations"] = c.relocalizations;
  j["relocalization_ms_max"] = c.relocalization_ms_max;
  j["relocalization_ms_mean"] =
      c.relocalization_searches ? c.relocalization_ms_total / c.relocalization_searches : 0.0;
  io::Json episodes = io::Json::array();
  for (const core::LostEpisode& e : t.episodes) {
    io::Json k = io::Json::object();
    k["first_rejected_scan"] = e.first_rejected_scan;
    k["first_rejected_stamp"] = e.first_rejected_stamp;
    k["lost_at_scan"] = e.lost_at_scan;
    k["lost_at_stamp"] = e.lost_at_stamp;
    k["recovered"] = e.recovered_at_scan.has_value();
    if (e.recovered_at_scan) {
      k["recovered_at_scan"] = *e.recovered_at_scan;
      k["recovered_at_stamp"] = e.recovered_at_stamp;
    }
    k["scans"] = e.scans;
    episodes.push_back(k);
  }
  j["episodes"] = episodes;
  j["odometry_noise"]["alpha1"] = t.noise.alpha1;
  j["odometry_noise"]["alpha2"] = t.noise.alpha2;
  j["odometry_noise"]["alpha3"] = t.noise.alpha3;
  j["odometry_noise"]["alpha4"] = t.noise.alpha4;
  j["odometry_noise"]["samples"] = t.noise_samples;
  j["odometry_noise_batch"]["alpha1"] = t.batch_noise.alpha1;
  j["odometry_noise_batch"]["alpha2"] = t.batch_noise.alpha2;
  j["odometry_noise_batch"]["alpha3"] = t.batch_noise.alpha3;
  j["odometry_noise_batch"]["alpha4"] = t.batch_noise.alpha4;
  return j;
}

/// Gives the pages of freed heap memory back to the system (glibc keeps them otherwise: the
/// front end's map, freed before the batch pass, stayed resident under the rebuilt map; the
/// campus log's peak RSS 105 -> 96 MiB with the two calls in runMap). Elsewhere: nothing.
void returnFreedMemory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

/// What stats.json and the summary say of the written map, taken before the map is freed (the
/// map file is written from its snapshot, without the map: see runMap).
struct WrittenMap {
  std::size_t points = 0;
  std::size_t memory_bytes = 0;  ///< the map's memory (Mapper::memoryBytes)
  bool batched = false;          ///< the batch pass rebuilt it
};

io::Json statsJson(const MapOptions& o, const RunResult& r, const core::MapperCounters& c,
                   const WrittenMap& mapper, const core::BatchPassResult& batch,
                   const TrackingReport& tracking) {
  const TimingSummary t = summarizeTimes(r.scan_ms);
  io::Json s = io::Json::object();
  s["log"] = o.log;
  s["format"] = r.format;
  s["scans"] = r.stamps.size();
  s["registered"] = c.registered;
  s["rejected"] = c.rejected;
  s["too_few_points"] = c.too_few_points;
  s["odometry_scans"] = r.odometry_scans;
  s["map_points"] = mapper.points;
  s["per_scan_ms"]["median"] = t.median;
  s["per_scan_ms"]["p90"] = t.p90;
  s["per_scan_ms"]["p99"] = t.p99;
  s["per_scan_ms"]["max"] = t.max;
  s["per_scan_ms"]["mean"] = t.mean;
  s["wall_s"] = r.wall_s + (batch.ms + batch.rebuild_ms) / 1000.0;
  s["peak_rss_mib"] = peakRssMib();
  s["map_memory_mib"] = static_cast<double>(mapper.memory_bytes) / (1024.0 * 1024.0);
  s["beams"] = r.beams;
  s["filtered"]["valid"] = c.filter.valid;
  s["filtered"]["nan_or_inf"] = c.filter.nan_or_inf;
  s["filtered"]["below_min"] = c.filter.below_min;
  s["filtered"]["max_range"] = c.filter.max_range;
  s["config"]["eps_d"] = o.config.map.eps_d;
  s["config"]["odometry"] = o.odometry;
  s["config"]["init"] = o.init;
  s["config"]["icp"] = o.icp;
  s["tracking"] = trackingJson(c, tracking);
  s["config"]["batch_loops"] = o.batch;
  if (mapper.batched) {
    s["batch"]["candidates"] = batch.result.candidates;
    s["batch"]["matched"] = batch.result.matched;
    s["batch"]["loops"] = batch.result.kept;
    s["batch"]["keyframes"] = batch.result.keyframes;
    s["batch"]["applied"] = batch.result.applied;
    s["batch"]["front_loop_chi_max"] = batch.result.front_loop_chi_max;
    s["batch"]["rounds"] = batch.result.rounds;
    s["batch"]["ms"] = batch.ms;
    s["batch"]["rebuild_ms"] = batch.rebuild_ms;
    s["batch"]["sequential_fallbacks"] = batch.result.sequential_fallbacks;
  }
  if (o.bag) {
    s["bag"]["scan_topic"] = o.bag_options.scan_topic;
    s["bag"]["odometry_source"] = r.odometry_source;
    s["bag"]["skipped_bad_scan"] = r.bad_scans;
    s["bag"]["skipped_no_laser_tf"] = r.no_laser_tf;
    s["bag"]["skipped_no_odometry"] = r.no_odometry;
    // The bridge's filter (the mapper's "filtered" counts the synthetic scan of the cloud).
    s["bag"]["bridge_filtered"]["valid"] = r.bridge_filtered.valid;
    s["bag"]["bridge_filtered"]["nan_or_inf"] = r.bridge_filtered.nan_or_inf;
    s["bag"]["bridge_filtered"]["below_min"] = r.bridge_filtered.below_min;
    s["bag"]["bridge_filtered"]["max_range"] = r.bridge_filtered.max_range;
  }
  return s;
}

void printSummary(const MapOptions& o, const RunResult& r, const core::MapperCounters& c,
                  const WrittenMap& mapper, const core::BatchPassResult& batch) {
  const TimingSummary t = summarizeTimes(r.scan_ms);
  std::printf("%s (%s): %zu scans, %zu registered, %zu rejected, %zu too few points\n",
              o.log.c_str(), r.format.c_str(), r.stamps.size(), c.registered, c.rejected,
              c.too_few_points);
  if (c.lost_episodes > 0)
    std::printf(
        "lost %zu times (%zu scans), recovered %zu times; %zu relocalization searches, "
        "max %.0f ms\n",
        c.lost_episodes, c.lost_scans, c.recoveries, c.relocalization_searches,
        c.relocalization_ms_max);
  std::printf("map: %zu points; per scan median %.2f ms, p99 %.2f ms (%zu beams); wall %.2f s\n",
              mapper.points, t.median, t.p99, r.beams,
              r.wall_s + (batch.ms + batch.rebuild_ms) / 1000.0);
  if (mapper.batched)
    std::printf("batch loop closure: %d loops over %d keyframes, %.0f ms + %.0f ms map rebuild%s\n",
                batch.result.kept, batch.result.keyframes, batch.ms, batch.rebuild_ms,
                batch.result.applied ? "" : " (no loop, or all agree: front-end poses kept)");
  std::printf("wrote %s/{trajectory.tum,map.pcd,map.png,map.pgm,map.yaml,map,stats.json}\n",
              o.out.c_str());
}

/// The mounting the run uses instead of the log's (none: the log's), and the fit behind it.
struct MountChoice {
  std::optional<core::Pose2> mount;
  std::optional<core::LaserMountFit> fit;
};

/// --laser-mount estimate: a first front-end pass with the log's mounting, the fit over its
/// registrations; its mounting when the fit is possible (enough registered turning), else the
/// log's (with a note).
MountChoice chooseMount(const MapOptions& o) {
  MountChoice c;
  if (o.mount.mode == LaserMountOption::Mode::kGiven) c.mount = o.mount.given;
  if (o.mount.mode != LaserMountOption::Mode::kEstimate) return c;
  core::Mapper calibration(o.config);
  MountEvidence evidence;
  runMapper(o, calibration, std::nullopt, &evidence, false);
  c.fit = evidence.fit();
  if (c.fit->ok) {
    c.mount = c.fit->mount;
    if (!o.quiet)
      std::printf(
          "laser mount estimated: (%.3f, %.3f) m, %.3f rad (step residual %.4f m, %.4f m "
          "with the log's)\n",
          c.fit->mount.x, c.fit->mount.y, c.fit->mount.yaw, c.fit->residual_m,
          c.fit->residual_assumed_m);
  } else {
    std::cerr << kProgram << ": note: --laser-mount estimate: " << c.fit->reason
              << "; the log's mounting is kept" << std::endl;
  }
  return c;
}

}  // namespace

int runMap(const std::vector<std::string>& argv) {
  bool help = false;
  const MapOptions o = parseMapOptions(argv, help);
  if (help) {
    printCommandHelp("map");
    return 0;
  }
  // Before the run: a bad --out should not cost a whole SLAM run first.
  makeOutputDirectory(o.out);
  const MountChoice mount = chooseMount(o);
  auto front = std::make_unique<core::Mapper>(o.config);
  MountEvidence evidence;
  const RunResult r =
      o.bag ? runBagMapper(o, *front) : runMapper(o, *front, mount.mount, &evidence, true);
  std::optional<core::LaserMountFit> fit = mount.fit;
  if (!o.bag && o.mount.mode == LaserMountOption::Mode::kLog && o.odometry == "log") {
    // The log's mounting is checked against this run's registrations: a clearly better fit is
    // worth a note (the user decides; the run itself is not changed).
    fit = evidence.fit();
    if (evidence.mount && mountLooksWrong(*fit, *evidence.mount))
      std::cerr << kProgram << ": note: the registrations put the laser at (" << fit->mount.x
                << ", " << fit->mount.y << ") m, " << fit->mount.yaw << " rad on the odometry's "
                << "reference point, not where the log says (" << evidence.mount->x << ", "
                << evidence.mount->y << ", " << evidence.mount->yaw << "); its odometry is a "
                << "poor prior in turns: try --laser-mount estimate" << std::endl;
  }
  const io::Json mount_json =
      laserMountJson(o.mount_mode, mount.mount ? mount.mount : evidence.mount, fit);
  const core::MapperCounters counters = front->counters();  // the front end's registrations
  TrackingReport tracking;
  tracking.state = front->trackingState();
  tracking.episodes = front->lostEpisodes();
  tracking.noise = front->odometryNoise().alphas();
  // The batch pass's odometry edges: the estimate without the registrations' own error (the
  // registration model's floor, MapperConfig::info_floor_*).
  tracking.batch_noise =
      front->odometryNoise().odometryOnly(o.config.info_floor_xy, o.config.info_floor_yaw);
  tracking.noise_samples = front->odometryNoise().samples();
  tracking.ends_registered = front->consecutiveRejections() == 0 &&
                             front->trackingState() == core::TrackingState::kTracking;
  core::BatchPassResult batch;
  if (o.batch == "on") {
    front.reset();  // its map is rebuilt anyway: peak memory is one map, not two
    returnFreedMemory();
    // The rebuilt map is only written out (its points and free space), never matched against:
    // it needs no nearest-point field (the eps_D insertion rule is the point map's hash grid;
    // the campus log's field: 27 MB of nearest indices, 18 MB of score grids). The same points,
    // free space and files.
    core::MapperConfig rebuild = o.config;
    rebuild.field.with_scores = false;
    rebuild.field.with_nearest = false;
    batch = r.batch.closeLoops(&tracking.batch_noise);  // the front end's noise estimate
    // The loop closure's heap (its submaps and scans, ~35 MB on the campus log) is free now but
    // resident; the rebuilt map would otherwise sit on top of it.
    returnFreedMemory();
    core::BatchPassResult rebuilt = r.batch.rebuild(rebuild, std::move(batch.result.poses));
    batch.result.poses = std::move(rebuilt.result.poses);
    batch.map = std::move(rebuilt.map);
    batch.rebuild_ms = rebuilt.rebuild_ms;
  }
  const core::Mapper& mapper = batch.map ? *batch.map : *front;
  const WrittenMap written{mapper.map().size(), mapper.memoryBytes(), batch.map != nullptr};
  // From here on the map is only written out (trajectory, point cloud, pictures, map file):
  // its nearest-point field goes first (the front end's, without the batch pass; the rebuilt
  // map has none).
  (batch.map ? *batch.map : *front).releaseField();
  returnFreedMemory();
  const std::vector<core::Pose2> trajectory = scanTrajectory(r, mapper);

  const std::string& dir = o.out;
  writeTrajectory(dir + "/trajectory.tum", r, trajectory);
  std::vector<Eigen::Vector3f> cloud;
  cloud.reserve(mapper.map().size());
  for (const auto& p : mapper.map().points())
    cloud.emplace_back(static_cast<float>(p.position.x()), static_cast<float>(p.position.y()),
                       0.0f);
  io::writePcd(dir + "/map.pcd", cloud);
  io::writePng(dir + "/map.png", renderMapPicture(mapper.map(), mapper.freeSpace(), trajectory));
  writeOccupancy(dir, mapper);
  {
    // With the batch pass, the map file holds its record at the corrected poses, so that a
    // later session (the Slam's map_file in mapping mode) continues map and graph.
    // Written as it is encoded, the record read in place: neither a copy of the record nor the
    // file's bytes are held whole (the campus log's were 18 + 30 MB).
    // The file needs the snapshot only: the map (`mapper`, not used from here on) is freed
    // before the file is written (the campus log's rebuilt map: points 19 MB besides the
    // snapshot's 12 MB).
    const core::MapSnapshot snapshot = mapper.snapshot();
    const core::Pose2 pose = mapper.pose();
    batch.map.reset();
    front.reset();
    io::MapFileView file =
        io::mapFileViewOf(snapshot, pose, o.batch == "on" ? &r.batch : nullptr, batch.result.loops);
    const core::BatchPass& record = r.batch;
    const std::vector<core::Pose2>& corrected = batch.result.poses;
    file.pose_of = [&record, &corrected](std::size_t k) {
      return k < corrected.size() ? corrected[k] : record.poses()[k];
    };
    io::saveMapFile(dir + "/map", file);
  }
  // stats.json last: its presence says the other files are complete.
  io::Json stats = statsJson(o, r, counters, written, batch, tracking);
  if (!o.bag) stats["laser_mount"] = mount_json;
  io::writeJson(dir + "/stats.json", stats);
  if (!o.quiet) printSummary(o, r, counters, written, batch);
  return 0;
}

}  // namespace sparse_nav::offline
