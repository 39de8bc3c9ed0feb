#include "sparse_nav/core/mapper.hpp"
#include "sparse_nav/core/odometry_motion_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "sparse_nav/core/icp_targets.hpp"

namespace sparse_nav::core {

const char* toString(ScanUpdate::Status s) {
  switch (s) {
    case ScanUpdate::Status::kFirst:
      return "first";
    case ScanUpdate::Status::kRegistered:
      return "registered";
    case ScanUpdate::Status::kRejected:
      return "rejected";
    case ScanUpdate::Status::kTooFewPoints:
      return "too_few_points";
  }
  return "unknown";
}

std::string MapperConfig::validate() const {
  for (const std::string& e : {map.validate(), field.validate(), free_space.validate(),
                               scan.validate(), icp.validate(), search.validate()})
    if (!e.empty()) return e;
  if (field.radius < icp.max_correspondence_distance)
    return "field radius (" + std::to_string(field.radius) +
           ") must be >= icp max_correspondence_distance (" +
           std::to_string(icp.max_correspondence_distance) + ")";
  if (min_points < 3) return "min_points must be >= 3";
  if (!(icp_subsample >= 0.0)) return "icp_subsample must be >= 0 (0: no subsampling)";
  if (!(search_subsample > 0.0)) return "search_subsample must be > 0";
  if (loop_min_gap < 1) return "loop_min_gap must be >= 1";
  if (!(loop_min_old_fraction >= 0.0 && loop_min_old_fraction <= 1.0))
    return "loop_min_old_fraction must be in [0, 1]";
  if (loop_min_old_points < 3) return "loop_min_old_points must be >= 3";
  if (!(loop_min_inlier_ratio >= 0.0 && loop_min_inlier_ratio <= 1.0))
    return "loop_min_inlier_ratio must be in [0, 1]";
  if (!(loop_max_rms > 0.0)) return "loop_max_rms must be > 0";
  if (!(loop_trigger_xy >= 0.0)) return "loop_trigger_xy must be >= 0";
  if (!(loop_trigger_yaw >= 0.0)) return "loop_trigger_yaw must be >= 0";
  if (loop_min_scans_between_optimizations < 0)
    return "loop_min_scans_between_optimizations must be >= 0";
  if (!(loop_huber >= 0.0)) return "loop_huber must be >= 0";
  if (loop_search_interval < 1) return "loop_search_interval must be >= 1";
  const std::pair<const char*, double> loop_positive[] = {
      {"loop_search_radius", loop_search_radius},
      {"loop_points_radius", loop_points_radius},
      {"loop_window_xy", loop_window_xy},
      {"loop_window_yaw", loop_window_yaw}};
  for (const auto& [name, v] : loop_positive)
    if (!(v > 0.0) || !std::isfinite(v))
      return std::string(name) + " must be a finite value > 0, got " + std::to_string(v);
  if (!(loop_min_score >= 0.0 && loop_min_score <= 1.0)) return "loop_min_score must be in [0, 1]";
  if (!(loop_wide_min_inlier_ratio >= 0.0 && loop_wide_min_inlier_ratio <= 1.0))
    return "loop_wide_min_inlier_ratio must be in [0, 1]";
  if (!(loop_min_degeneracy >= 0.0 && loop_min_degeneracy <= 1.0))
    return "loop_min_degeneracy must be in [0, 1]";
  if (!(info_effective_points > 0.0)) return "info_effective_points must be > 0";
  if (!(info_sigma_min > 0.0)) return "info_sigma_min must be > 0";
  if (!(info_floor_xy >= 0.0)) return "info_floor_xy must be >= 0";
  if (!(info_floor_yaw >= 0.0)) return "info_floor_yaw must be >= 0";
  if (!(normal_radius > 0.0)) return "normal_radius must be > 0";
  if (!(degenerate_prior >= 0.0 && degenerate_prior <= 1.0))
    return "degenerate_prior must be in [0, 1]";
  const std::pair<const char*, double> windows[] = {
      {"odom_alpha1", odom_alpha1},
      {"odom_alpha2", odom_alpha2},
      {"odom_alpha3", odom_alpha3},
      {"odom_alpha4", odom_alpha4},
      {"window_sigmas", window_sigmas},
      {"window_xy_base", window_xy_base},
      {"window_yaw_base", window_yaw_base},
      {"window_xy_max", window_xy_max},
      {"window_yaw_max", window_yaw_max},
      {"window_xy_no_odometry", window_xy_no_odometry},
      {"window_yaw_no_odometry", window_yaw_no_odometry}};
  for (const auto& [name, v] : windows)
    if (!(v >= 0.0) || !std::isfinite(v))
      return std::string(name) + " must be a finite value >= 0, got " + std::to_string(v);
  if (!(min_inlier_ratio >= 0.0 && min_inlier_ratio <= 1.0))
    return "min_inlier_ratio must be in [0, 1]";
  if (!(max_rms_residual > 0.0)) return "max_rms_residual must be > 0";
  if (!(max_correction_xy > 0.0) || !(max_correction_yaw > 0.0))
    return "max_correction_xy and max_correction_yaw must be > 0";
  return {};
}

Mapper::Mapper(const MapperConfig& config)
    : config_(config), map_(config.map), field_(config.field), free_(config.free_space) {
  const std::string error = config.validate();
  if (!error.empty()) throw std::invalid_argument(error);
}

SearchWindow Mapper::windowFor(const std::optional<Pose2>& inc) const {
  SearchWindow w;
  if (!inc) {
    w.xy = config_.window_xy_no_odometry;
    w.yaw = config_.window_yaw_no_odometry;
    return w;
  }
  // The motion model's sigmas of the increment: turn rot1, drive trans, turn rot2.
  const OdometryMotionNoise m = odometryMotionNoise(*inc, config_.odom_alpha1, config_.odom_alpha2,
                                                    config_.odom_alpha3, config_.odom_alpha4);
  const double k = config_.window_sigmas;
  w.xy = std::min(config_.window_xy_max,
                  config_.window_xy_base + k * (m.s_trans + m.trans * m.s_rot1));
  w.yaw = std::min(config_.window_yaw_max, config_.window_yaw_base + k * (m.s_rot1 + m.s_rot2));
  return w;
}

ScanUpdate Mapper::processScan(const LaserScan& scan, const std::optional<Pose2>& odometry) {
  std::vector<ScanPoints> parts(1);
  parts[0] = scanToPoints(scan, config_.scan);
  return registerPoints(std::move(parts), scan.stamp, odometry);
}

ScanUpdate Mapper::processScanAt(const LaserScan& scan, const Pose2& pose, bool insert) {
  std::vector<ScanPoints> parts(1);
  parts[0] = scanToPoints(scan, config_.scan);
  return registerPoints(std::move(parts), scan.stamp, std::nullopt, pose, insert);
}

ScanUpdate Mapper::processPointsAt(const std::vector<SensorPoints>& sensors, double stamp,
                                   const Pose2& pose) {
  std::vector<ScanPoints> parts;
  parts.reserve(sensors.size());
  for (const SensorPoints& s : sensors) parts.push_back(filterPoints(s));
  return registerPoints(std::move(parts), stamp, std::nullopt, pose, true);
}

ScanUpdate Mapper::processPoints(const std::vector<SensorPoints>& sensors, double stamp,
                                 const std::optional<Pose2>& odometry) {
  std::vector<ScanPoints> parts;
  parts.reserve(sensors.size());
  for (const SensorPoints& s : sensors) parts.push_back(filterPoints(s));
  return registerPoints(std::move(parts), stamp, odometry);
}

ScanUpdate Mapper::processPoints(const std::vector<Eigen::Vector2d>& points,
                                 const Eigen::Vector2d& sensor_origin, double stamp,
                                 const std::optional<Pose2>& odometry,
                                 const std::vector<Eigen::Vector2d>& no_return_ends) {
  return processPoints({SensorPoints{points, sensor_origin, no_return_ends}}, stamp, odometry);
}

ScanPoints Mapper::filterPoints(const SensorPoints& sensor) const {
  const std::vector<Eigen::Vector2d>& points = sensor.points;
  const Eigen::Vector2d& sensor_origin = sensor.sensor_origin;
  const std::vector<Eigen::Vector2d>& no_return_ends = sensor.no_return_ends;
  ScanPoints sp;
  sp.sensor_origin = sensor_origin.allFinite() ? sensor_origin : Eigen::Vector2d::Zero();
  sp.points.reserve(points.size());
  // The same range window as scanToPoints, measured from the sensor. The slack keeps points
  // that scanToPoints itself produced at exactly min_range / max_range (rounding of cos/sin).
  const double lo = config_.scan.min_range * (1.0 - 1e-9);
  const double hi = config_.scan.max_range * (1.0 + 1e-9);
  for (const Eigen::Vector2d& p : points) {
    if (!p.allFinite()) {
      ++sp.stats.nan_or_inf;
      continue;
    }
    const double r = (p - sp.sensor_origin).norm();
    if (r < lo) {
      ++sp.stats.below_min;
    } else if (r > hi) {
      ++sp.stats.max_range;
    } else {
      ++sp.stats.valid;
      sp.points.push_back(p);
    }
  }
  for (const Eigen::Vector2d& p : no_return_ends)
    if (p.allFinite()) sp.no_return_ends.push_back(p);
  return sp;
}

ScanUpdate Mapper::registerPoints(std::vector<ScanPoints> parts, double stamp,
                                  const std::optional<Pose2>& odometry,
                                  const std::optional<Pose2>& known_pose, bool insert_known) {
  ScanUpdate up;
  ++counters_.scans;
  const std::optional<Pose2> odom =
      (odometry && odometry->isFinite()) ? odometry : std::optional<Pose2>();

  // 1. The prior.
  std::optional<Pose2> increment;
  if (!initialized_) {
    up.prior = odom ? *odom : Pose2();
  } else if (odom && last_odometry_) {
    increment = Pose2::between(*last_odometry_, *odom);
    up.prior = pose_ * *increment;
  } else {
    // Constant velocity: the last scan-to-scan motion again (per scan, not per second).
    up.prior = pose_ * last_delta_;
  }
  up.pose = up.prior;

  // Registration uses the points of all parts (lasers) together; one part is used as it is.
  std::vector<Eigen::Vector2d> merged;
  for (const ScanPoints& part : parts) {
    up.filter.add(part.stats);
    if (parts.size() > 1) merged.insert(merged.end(), part.points.begin(), part.points.end());
  }
  const std::vector<Eigen::Vector2d>& points = parts.size() == 1 ? parts[0].points : merged;
  counters_.filter.add(up.filter);
  up.valid_points = static_cast<int>(points.size());
  const std::uint32_t keyframe = next_keyframe_++;

  const int node = static_cast<int>(trajectory_.size());
  bool insert = false;
  std::vector<Eigen::Vector2d> icp_pts;
  if (known_pose) up.prior = up.pose = *known_pose;
  if (static_cast<int>(points.size()) < config_.min_points) {
    up.status = ScanUpdate::Status::kTooFewPoints;
    ++counters_.too_few_points;
  } else if (known_pose && !insert_known) {
    up.status = ScanUpdate::Status::kRejected;
    ++counters_.rejected;
  } else if (known_pose) {
    // Mapping with known poses: no registration, the pose is taken as it is.
    up.status = map_.empty() ? ScanUpdate::Status::kFirst : ScanUpdate::Status::kRegistered;
    if (!map_.empty()) ++counters_.registered;
    insert = true;
  } else if (map_.empty()) {
    up.status = ScanUpdate::Status::kFirst;
    insert = true;
  } else {
    // 2. Coarse search around the prior.
    Pose2 start = up.prior;
    if (config_.init == MapperConfig::Init::kCorrelative) {
      const auto coarse_pts = pick(points, voxelSubsample(points, 2.0 * config_.search_subsample));
      const auto fine_pts = pick(points, voxelSubsample(points, config_.search_subsample));
      const CorrelativeResult cr = correlativeSearch(coarse_pts, fine_pts, field_, up.prior,
                                                     windowFor(increment), config_.search);
      start = cr.pose;
      up.search_score = cr.score;
    }
    // 3. ICP against the map.
    icp_pts = config_.icp_subsample > 0.0
                  ? pick(points, voxelSubsample(points, config_.icp_subsample))
                  : points;
    const Eigen::Vector2d viewpoint(start.x, start.y);
    up.icp = alignIcp<2>(
        icp_pts, FieldIcpTarget{field_, map_, config_.reject_back_faces ? &viewpoint : nullptr},
        start.toIsometry(), config_.icp);
    const Pose2 result = Pose2::fromIsometry(up.icp.transform);
    // 4. Accept or reject. The plain loop (init kNone) is the poster's: every ICP result is
    // taken as it is, so that the comparison shows what the robust front end adds.
    const bool plain = config_.init == MapperConfig::Init::kNone;
    const bool ok =
        result.isFinite() && up.icp.inliers >= 3 &&
        (plain ||
         (up.icp.inlier_ratio >= config_.min_inlier_ratio &&
          up.icp.rms_residual <= config_.max_rms_residual &&
          std::hypot(result.x - start.x, result.y - start.y) <= config_.max_correction_xy &&
          std::abs(normalizeAngle(result.yaw - start.yaw)) <= config_.max_correction_yaw));
    if (ok) {
      up.status = ScanUpdate::Status::kRegistered;
      up.pose = result;
      if (increment) up.pose = blendDegenerate(result, up.prior, up.icp);
      ++counters_.registered;
      insert = true;
    } else {
      up.status = ScanUpdate::Status::kRejected;
      ++counters_.rejected;
    }
  }

  // Back-end: pose graph node and edges; a loop correction may move this pose and the map.
  if (graph_enabled_ && config_.loop_closure && !config_.localization_only && !known_pose) {
    graph_.addNode(up.pose);
    if (node > 0) updateGraph(node, icp_pts, increment, up);
  }

  // 5. Insert.
  if (insert && !config_.localization_only) insertScan(up.pose, parts, stamp, keyframe, up);

  if (initialized_) last_delta_ = Pose2::between(pose_, up.pose);
  pose_ = up.pose;
  trajectory_.push_back(up.pose);
  initialized_ = true;
  // A scan without odometry breaks the odometry chain: the next increment must not span it
  // (its motion was already extrapolated at constant velocity).
  last_odometry_ = odom;
  return up;
}

Pose2 Mapper::blendDegenerate(const Pose2& result, const Pose2& reference,
                              const IcpResult<2>& icp) const {
  if (!(icp.degeneracy < config_.degenerate_prior)) return result;
  // The weakest translational direction of the match (target axes = map axes).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(icp.hessian.topLeftCorner<2, 2>());
  const Eigen::Vector2d weak = es.eigenvectors().col(0);
  const double keep = icp.degeneracy / config_.degenerate_prior;  // ICP's share along `weak`
  const Eigen::Vector2d moved(result.x - reference.x, result.y - reference.y);
  const Eigen::Vector2d fixed = moved - (1.0 - keep) * weak.dot(moved) * weak;
  Pose2 out = result;
  out.x = reference.x + fixed.x();
  out.y = reference.y + fixed.y();
  return out;
}

void Mapper::insertScan(const Pose2& pose, const std::vector<ScanPoints>& parts, double stamp,
                        std::uint32_t keyframe, ScanUpdate& up) {
  const Eigen::Matrix2d rot = pose.rotation();
  int inserted = 0;
  for (const ScanPoints& sp : parts) {
    // Normals from each laser's own beam neighbours, facing that laser.
    std::vector<Eigen::Vector2d> normals;
    estimateScanNormals(sp.points, sp.sensor_origin, config_.normal_radius, 6, normals);
    for (std::size_t i = 0; i < sp.points.size(); ++i) {
      const Eigen::Vector2d w = pose.transform(sp.points[i]);
      const Eigen::Vector2d normal = rot * normals[i];
      const auto index = map_.insert(w, sp.points[i], normal, keyframe);
      if (!index) continue;
      field_.addPoint(
          w, static_cast<std::int32_t>(*index),
          [this](std::int32_t j) { return map_.point(static_cast<std::uint32_t>(j)).position; },
          normal);
      ++inserted;
    }
  }
  if (inserted > 0) keyframes_.push_back({keyframe, stamp, pose});
  up.inserted = inserted;

  StoredScan stored;
  std::vector<Eigen::Vector2d> base_ends;
  for (const ScanPoints& sp : parts) {
    std::vector<Eigen::Vector2d> ends;
    ends.reserve(sp.points.size() + sp.no_return_ends.size());
    for (const auto& p : sp.points) ends.push_back(pose.transform(p));
    // No-return beams clear free space up to the configured ray length, but are no obstacles.
    for (const auto& p : sp.no_return_ends) ends.push_back(pose.transform(p));
    // While stale (after a loop correction) the grid is rebuilt from scan_store_ when next read.
    if (!free_stale_) free_.addScan(pose.transform(sp.sensor_origin), ends);
    if (graph_enabled_ && config_.loop_closure) {
      base_ends.insert(base_ends.end(), sp.points.begin(), sp.points.end());
      base_ends.insert(base_ends.end(), sp.no_return_ends.begin(), sp.no_return_ends.end());
    }
  }
  if (graph_enabled_ && config_.loop_closure) {
    // Keep the rays in the base frame (decimated) to re-ray-cast after a loop correction. With
    // several lasers they are stored from the first one's origin (an approximation of the
    // experimental back end: free space behind the robot is cleared from the front laser).
    stored.origin = parts.empty() ? Eigen::Vector2f(Eigen::Vector2f::Zero())
                                  : Eigen::Vector2f(parts[0].sensor_origin.cast<float>());
    for (int i : voxelSubsample(base_ends, 0.5 * config_.free_space.resolution))
      stored.ends.push_back(base_ends[i].cast<float>());
    scan_store_.resize(keyframe + 1);
    scan_store_[keyframe] = std::move(stored);
  }
}

MapSnapshot Mapper::snapshot() const {
  MapSnapshot s;
  s.eps_d = config_.map.eps_d;
  s.keyframes = keyframes_;
  s.points.reserve(map_.size());
  for (const auto& p : map_.points()) {
    MapSnapshot::Point q;
    q.x = p.position.x();
    q.y = p.position.y();
    q.local_x = p.local.x();
    q.local_y = p.local.y();
    q.normal_x = static_cast<float>(p.normal.x());
    q.normal_y = static_cast<float>(p.normal.y());
    q.keyframe = p.keyframe;
    s.points.push_back(q);
  }
  freeSpace().toSnapshot(s);
  return s;
}

void Mapper::loadSnapshot(const MapSnapshot& s) {
  // Validate everything before touching the live map.
  SparsePointMap2::Config map_config = config_.map;
  map_config.eps_d = s.eps_d;
  if (const std::string e = map_config.validate(); !e.empty()) throw std::invalid_argument(e);
  FreeSpaceGrid free(config_.free_space);
  free.fromSnapshot(s);  // throws on an inconsistent grid
  SparsePointMap2 map(map_config);
  NearestPointField field(config_.field);
  for (const auto& p : s.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
      throw std::invalid_argument("map point with non-finite coordinates");
    const auto i = map.insertUnchecked({p.x, p.y}, {p.local_x, p.local_y}, {p.normal_x, p.normal_y},
                                       p.keyframe);
    field.addPoint(
        {p.x, p.y}, static_cast<std::int32_t>(i),
        [&map](std::int32_t j) { return map.point(static_cast<std::uint32_t>(j)).position; },
        {p.normal_x, p.normal_y});
  }
  std::uint32_t max_kf = 0;
  for (const auto& k : s.keyframes) max_kf = std::max(max_kf, k.id + 1);
  config_.map = map_config;
  map_ = std::move(map);
  field_ = std::move(field);
  free_ = std::move(free);
  keyframes_ = s.keyframes;
  next_keyframe_ = max_kf;
  // Loaded keyframes have no pose-graph nodes: loop closure stays off until reset().
  graph_.clear();
  graph_enabled_ = false;
  scan_store_.clear();
  free_stale_ = false;
  trajectory_.clear();
  initialized_ = false;
  last_odometry_.reset();
  last_delta_ = Pose2();
}

void Mapper::reset() {
  map_.clear();
  field_.clear();
  free_.clear();
  keyframes_.clear();
  trajectory_.clear();
  graph_.clear();
  graph_enabled_ = true;
  scan_store_.clear();
  free_stale_ = false;
  last_optimization_ = -1000000;
  last_wide_search_ = -1000000;
  counters_ = MapperCounters();
  initialized_ = false;
  pose_ = Pose2();
  last_delta_ = Pose2();
  last_odometry_.reset();
  next_keyframe_ = 0;
}

void Mapper::setPose(const Pose2& pose, const std::optional<Pose2>& odometry) {
  pose_ = pose;
  initialized_ = true;
  last_delta_ = Pose2();
  last_odometry_ = (odometry && odometry->isFinite()) ? odometry : std::nullopt;
}

std::size_t Mapper::memoryBytes() const {
  return map_.size() * sizeof(SparsePointMap2::Point) + field_.memoryBytes() +
         free_.grid().memoryBytes() + keyframes_.size() * sizeof(MapSnapshot::Keyframe);
}

}  // namespace sparse_nav::core
