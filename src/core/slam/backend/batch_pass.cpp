#include "sparse_nav/core/slam/backend/batch_pass.hpp"

#include <chrono>
#include <stdexcept>
#include <utility>

#include "sparse_nav/core/common/scan_points.hpp"

namespace sparse_nav::core {

void BatchPass::record(const LaserScan& scan, const ScanUpdate& update,
                       const std::optional<Pose2>& odometry, const Mapper& mapper) {
  // The points as the front end's ICP uses them (subsampled), normals from the full scan: not
  // stored but derived from the scan when read (recordedScan), with the settings of now. They were
  // most of the record (the campus log's: 14.7 of 18 MB), and the record is held all run.
  Entry e;
  e.scan = scan;
  e.stamp = scan.stamp;
  const MapperConfig& c = mapper.config();
  add(std::move(e), update, odometry, mapper, {});
  derive_.back() = Derivation{c.scan, c.normal_radius, c.icp_subsample};
}

void BatchPass::record(const std::vector<SensorPoints>& sensors, double stamp,
                       const ScanUpdate& update, const std::optional<Pose2>& odometry,
                       const Mapper& mapper) {
  Entry e;
  e.sensors = sensors;
  e.stamp = stamp;
  std::vector<ScanPoints> parts;
  parts.reserve(sensors.size());
  for (const SensorPoints& s : sensors) parts.push_back(mapper.filterPoints(s));
  add(std::move(e), update, odometry, mapper, parts);
}

void BatchPass::add(Entry e, const ScanUpdate& update, const std::optional<Pose2>& odometry,
                    const Mapper& mapper, const std::vector<ScanPoints>& parts) {
  const MapperConfig& config = mapper.config();
  BatchScan& b = e.batch;
  b.registered = update.status == ScanUpdate::Status::kRegistered ||
                 update.status == ScanUpdate::Status::kFirst;
  if (update.status == ScanUpdate::Status::kRegistered)
    b.information = mapper.registrationInformation(update.icp);
  b.odometry = odometry;
  b.odometry_restart = restart_odometry_;
  restart_odometry_ = false;
  keptPoints(parts, config.normal_radius, config.icp_subsample, b);
  entries_.push_back(std::make_shared<const Entry>(std::move(e)));
  poses_.push_back(update.pose);
  derive_.emplace_back();
}

void BatchPass::keptPoints(const std::vector<ScanPoints>& parts, double normal_radius,
                           double icp_subsample, BatchScan& b) {
  // Each laser's normals from its own points and origin, as the front end estimates them.
  // The kept points are counted first: the record holds them to the end of the run, and
  // push_back's doubling left a third of the campus log's 22 MB of them unused capacity.
  std::vector<std::vector<int>> kept;
  kept.reserve(parts.size());
  std::size_t count = 0;
  for (const ScanPoints& sp : parts) {
    kept.push_back(voxelSubsample(sp.points, icp_subsample));
    count += kept.back().size();
  }
  b.points.reserve(count);
  b.normals.reserve(count);
  std::vector<Eigen::Vector2d> normals;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const ScanPoints& sp = parts[k];
    estimateScanNormals(sp.points, sp.sensor_origin, normal_radius, 6, normals);
    for (const int i : kept[k]) {
      b.points.push_back(sp.points[static_cast<std::size_t>(i)]);
      b.normals.push_back(normals[static_cast<std::size_t>(i)]);
    }
  }
}

RecordedScan BatchPass::recordedScan(std::size_t k) const {
  RecordedScan out = *entries_[k];
  if (const std::optional<Derivation>& d = derive_[k]; d && out.scan)
    keptPoints({scanToPoints(*out.scan, d->scan)}, d->normal_radius, d->icp_subsample, out.batch);
  return out;
}

void BatchPass::clear() {
  entries_.clear();
  poses_.clear();
  derive_.clear();
  restart_odometry_ = false;
}

std::vector<RecordedScan> BatchPass::recordedScans() const {
  std::vector<RecordedScan> out;
  out.reserve(entries_.size());
  for (std::size_t k = 0; k < entries_.size(); ++k) {
    out.push_back(recordedScan(k));
    out.back().batch.pose = poses_[k];
  }
  return out;
}

void BatchPass::restore(std::vector<RecordedScan> scans) {
  entries_.reserve(entries_.size() + scans.size());
  poses_.reserve(poses_.size() + scans.size());
  for (RecordedScan& s : scans) {
    poses_.push_back(s.batch.pose);
    entries_.push_back(std::make_shared<const Entry>(std::move(s)));
    derive_.emplace_back();  // a saved map's scans keep the points the file holds
  }
}

std::size_t BatchPass::memoryBytes() const {
  std::size_t bytes = poses_.capacity() * sizeof(Pose2) +
                      entries_.capacity() * sizeof(std::shared_ptr<const Entry>) +
                      derive_.capacity() * sizeof(std::optional<Derivation>);
  for (const auto& e : entries_) {
    bytes += sizeof(Entry) +
             (e->batch.points.capacity() + e->batch.normals.capacity()) * sizeof(Eigen::Vector2d);
    if (e->scan) bytes += e->scan->ranges.capacity() * sizeof(e->scan->ranges[0]);
    for (const SensorPoints& s : e->sensors)
      bytes += (s.points.capacity() + s.no_return_ends.capacity()) * sizeof(Eigen::Vector2d);
  }
  return bytes;
}

void BatchPass::insert(const Entry& e, const Pose2& pose, Mapper& mapper) {
  // Scans the front end rejected keep their (corrected) pose but stay out of the map, as they
  // did in the front end's.
  if (e.scan)
    mapper.processScanAt(*e.scan, pose, e.batch.registered);
  else
    mapper.processPointsAt(e.sensors, e.stamp, pose, e.batch.registered);
}

BatchPassResult BatchPass::closeLoops(const OdometryNoiseAlphas* noise,
                                      std::optional<std::size_t> count) const {
  using Clock = std::chrono::steady_clock;
  const std::size_t n = std::min(count.value_or(entries_.size()), entries_.size());
  BatchPassResult b;
  b.scans = n;
  BatchLoopClosureConfig batch_config = config_;
  if (noise) {
    batch_config.odom_alpha1 = noise->alpha1;
    batch_config.odom_alpha2 = noise->alpha2;
    batch_config.odom_alpha3 = noise->alpha3;
    batch_config.odom_alpha4 = noise->alpha4;
  }
  const auto t0 = Clock::now();
  std::vector<BatchScan> scans;
  scans.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    scans.push_back(recordedScan(k).batch);
    scans.back().pose = poses_[k];
  }
  b.result = closeLoopsBatch(scans, batch_config);
  b.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return b;
}

BatchPassResult BatchPass::run(const MapperConfig& config, const OdometryNoiseAlphas* noise,
                               std::optional<std::size_t> count) const {
  BatchPassResult b = closeLoops(noise, count);
  BatchPassResult rebuilt = rebuild(config, std::move(b.result.poses));
  b.result.poses = std::move(rebuilt.result.poses);
  b.map = std::move(rebuilt.map);
  b.rebuild_ms = rebuilt.rebuild_ms;
  return b;
}

BatchPassResult BatchPass::rebuild(const MapperConfig& config, std::vector<Pose2> poses) const {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const std::size_t n = std::min(poses.size(), entries_.size());
  poses.resize(n);
  BatchPassResult b;
  b.scans = n;
  b.result.poses = std::move(poses);
  b.map = std::make_unique<Mapper>(config);
  for (std::size_t k = 0; k < n; ++k) insert(*entries_[k], b.result.poses[k], *b.map);
  b.rebuild_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return b;
}

BatchScan BatchPass::scan(std::size_t k) const {
  if (k >= entries_.size()) throw std::out_of_range("BatchPass::scan: no such scan");
  BatchScan s = recordedScan(k).batch;
  s.pose = poses_[k];
  return s;
}

void BatchPass::catchUp(BatchPassResult& result, std::size_t count) const {
  const std::size_t n = std::min(result.scans, entries_.size());
  count = std::min(count, entries_.size());
  if (n == 0 || !result.map || count <= n || result.result.poses.size() != n) return;
  const Pose2 correction = result.result.poses[n - 1] * poses_[n - 1].inverse();
  for (std::size_t k = n; k < count; ++k) {
    result.result.poses.push_back(correction * poses_[k]);
    insert(*entries_[k], result.result.poses.back(), *result.map);
  }
  result.scans = count;
}

Pose2 BatchPass::adopt(BatchPassResult& result, const Mapper& front) {
  const std::size_t n = std::min(result.scans, entries_.size());
  if (n == 0 || !result.map) return Pose2();
  // The correction of the last corrected scan carries the scans the front end placed after it.
  const Pose2 correction = result.result.poses[n - 1] * poses_[n - 1].inverse();
  for (std::size_t k = 0; k < n; ++k) poses_[k] = result.result.poses[k];
  for (std::size_t k = n; k < entries_.size(); ++k) {
    poses_[k] = correction * poses_[k];
    insert(*entries_[k], poses_[k], *result.map);
  }
  result.scans = entries_.size();
  // The odometry of the newest scan, whose pose front.pose() is.
  result.map->setPose(correction * front.pose(), entries_.back()->batch.odometry);
  result.map->setOdometryNoise(front.odometryNoise());
  return correction;
}

}  // namespace sparse_nav::core
