#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/core/slam/odometry_motion_model.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "sparse_nav/core/slam/icp_targets.hpp"

namespace sparse_nav::core {

Mapper::Mapper(const MapperConfig& config)
    : config_(config),
      map_(config.map),
      field_(config.field),
      free_(config.free_space),
      hold_balance_(config.free_space.resolution, 0, 64) {
  const std::string error = config.validate();
  if (!error.empty()) throw std::invalid_argument(error);
  OdometryNoiseEstimatorConfig nc = config.odometry_noise;
  nc.enabled = nc.enabled && config.adapt_odometry_noise;
  noise_ = OdometryNoiseEstimator(
      {config.odom_alpha1, config.odom_alpha2, config.odom_alpha3, config.odom_alpha4}, nc);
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
                                   const Pose2& pose, bool insert) {
  std::vector<ScanPoints> parts;
  parts.reserve(sensors.size());
  for (const SensorPoints& s : sensors) parts.push_back(filterPoints(s));
  return registerPoints(std::move(parts), stamp, std::nullopt, pose, insert);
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

Pose2 Mapper::priorFor(const std::optional<Pose2>& odom, std::optional<Pose2>& increment) const {
  if (!initialized_) return odom ? *odom : Pose2();
  if (odom && last_odometry_) {
    increment = Pose2::between(*last_odometry_, *odom);
    return pose_ * *increment;
  }
  // Constant velocity: the last scan-to-scan motion again (per scan, not per second).
  return pose_ * last_delta_;
}

ScanUpdate Mapper::registerPoints(std::vector<ScanPoints> parts, double stamp,
                                  const std::optional<Pose2>& odometry,
                                  const std::optional<Pose2>& known_pose, bool insert_known) {
  if (field_released_) throw std::logic_error("Mapper: a scan after releaseField()");
  // Without a field a scan can only be placed at a known pose (field.with_nearest).
  if (!known_pose && !config_.field.with_nearest)
    throw std::logic_error("Mapper: a scan to register without a nearest-point field");
  ScanUpdate up;
  ++counters_.scans;
  const std::optional<Pose2> odom =
      (odometry && odometry->isFinite()) ? odometry : std::optional<Pose2>();

  // 1. The prior.
  std::optional<Pose2> increment;
  up.prior = priorFor(odom, increment);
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
    insert = trackScan(points, parts, stamp, increment, up, icp_pts);
  }
  up.tracking = state_;
  up.dead_reckoning_covariance = poseCovariance();

  // 5. Insert.
  const bool cast = insert && !config_.localization_only;
  if (cast) insertScan(up.pose, parts, stamp, keyframe, up);

  // After a relocalization the jump is a correction, not a motion.
  if (initialized_) last_delta_ = Pose2::between(pose_, up.relocalized ? up.prior : up.pose);
  pose_ = up.pose;
  trajectory_.push_back(up.pose);
  cast_.push_back(cast);
  initialized_ = true;
  // A scan without odometry breaks the odometry chain: the next increment must not span it
  // (its motion was already extrapolated at constant velocity).
  last_odometry_ = odom;
  return up;
}

void Mapper::declareLost(std::size_t scan_index, double stamp, ScanUpdate& up) {
  state_ = TrackingState::kLost;
  ++counters_.lost_episodes;
  LostEpisode e;
  e.first_rejected_scan = first_rejected_scan_;
  e.first_rejected_stamp = first_rejected_stamp_;
  e.lost_at_scan = scan_index;
  e.lost_at_stamp = stamp;
  episodes_.push_back(e);
  lost_scans_in_episode_ = 0;
  up.became_lost = true;
}

bool Mapper::trackScan(const std::vector<Eigen::Vector2d>& points,
                       const std::vector<ScanPoints>& parts, double stamp,
                       const std::optional<Pose2>& increment, ScanUpdate& up,
                       std::vector<Eigen::Vector2d>& icp_pts) {
  // The pose's uncertainty since the last registered scan, grown by this step.
  propagateCovariance(cov_, pose_, increment);
  const SearchWindow raw = windowOf(cov_);
  up.window.xy = std::min(raw.xy, config_.window_xy_max);
  up.window.yaw = std::min(raw.yaw, config_.window_yaw_max);
  const bool past_bound = consecutive_rejections_ > 0 &&
                          (raw.xy > config_.window_xy_max || raw.yaw > config_.window_yaw_max);
  const bool can_relocalize = config_.relocalize && !plainLoop();
  const std::size_t scan_index = counters_.scans - 1;

  // 2-4. Correlative search, ICP, acceptance around the prior, in every state: while lost it
  // is the first relocalization candidate (the dead-reckoned pose may still be close).
  Pose2 result;
  bool ok = false, relocalized = false;
  // A requested episode starts at this scan: its stamp.
  if (requested_ && !episodes_.empty() && episodes_.back().scans == 0)
    episodes_.back().first_rejected_stamp = episodes_.back().lost_at_stamp = stamp;
  // A requested relocalization does not trust the prior at all (the robot may have been
  // carried away: a registration there could match a look-alike place).
  if (!requested_)
    ok = registerAt(points, up.prior, up.window, up, icp_pts, result, config_.min_inlier_ratio,
                    config_.max_rms_residual);
  // While lost the dead-reckoned prior may be anywhere: a match must also not put scan points
  // where the map has seen free space (a wrong place does; unmapped space does not).
  // Nor may its beams pass through map points (a confirmation of a relocalization at a
  // look-alike place fails here).
  if (ok && state_ != TrackingState::kTracking && !plainLoop() &&
      (freeSpaceConflict(icp_pts, result) > config_.relocalize_max_free_conflict ||
       !viewConsistent(parts, result)))
    ok = false;
  // A registration around the prior passes the same test while lost as while tracking: it
  // re-anchors the pose and ends the episode at once (this is also how a robot that drove
  // into unmapped space, where little of the scan matches, picks up again: the map must be
  // able to grow there). Only a jump by the relocalization search waits for confirmation.
  const bool reanchored_while_lost = ok && state_ == TrackingState::kLost;
  if (!ok && state_ == TrackingState::kTracking && can_relocalize &&
      (consecutive_rejections_ + 1 >= config_.lost_after || past_bound)) {
    if (consecutive_rejections_ == 0) {
      first_rejected_scan_ = scan_index;
      first_rejected_stamp_ = stamp;
    }
    declareLost(scan_index, stamp, up);
  }
  if (ok) hypotheses_.clear();  // re-anchored around the prior
  if (state_ == TrackingState::kLost) {
    // Look-alike places kept by an earlier search: this scan may tell them apart. When it
    // drops or gives up on them, the search runs again.
    if (!ok && !hypotheses_.empty())
      ok = relocalized = trackHypotheses(points, parts, increment, up, icp_pts, result);
    if (!ok && hypotheses_.empty())
      ok = relocalized = relocalizeScan(points, parts, up.prior, raw, up, icp_pts, result);
    up.hypotheses = static_cast<int>(hypotheses_.size());
    ++lost_scans_in_episode_;
  }
  bool insert = false;
  if (ok)
    insert = acceptRegistration(result, relocalized, reanchored_while_lost, increment, scan_index,
                                stamp, up);
  else
    rejectScan(scan_index, stamp, up);
  countEpisodeScans(scan_index, up);
  return insert;
}

bool Mapper::acceptRegistration(const Pose2& result, bool relocalized, bool reanchored_while_lost,
                                const std::optional<Pose2>& increment, std::size_t scan_index,
                                double stamp, ScanUpdate& up) {
  up.status = ScanUpdate::Status::kRegistered;
  up.pose = result;
  // A registration after a gap re-anchors the pose: the drift accumulated since the last
  // registered scan is dropped with the covariance. Only one-step residuals (no gap) feed
  // the noise estimate, as the motion model is per step.
  if (increment && !relocalized) up.pose = blendDegenerate(result, up.prior, up.icp);
  if (increment && consecutive_rejections_ == 0 && state_ == TrackingState::kTracking)
    noise_.addResidual(*increment, Pose2::between(up.prior, result));
  ++counters_.registered;
  cov_.setZero();
  consecutive_rejections_ = 0;
  if (relocalized) {
    state_ = TrackingState::kRelocalizing;
    // Tracked look-alike hypotheses: the decided one's scans after the search confirmed it.
    confirmations_ = pending_confirmations_;
    pending_confirmations_ = 0;
    up.relocalized = true;
  } else if (state_ == TrackingState::kRelocalizing) {
    ++confirmations_;
  }
  if (reanchored_while_lost ||
      (state_ == TrackingState::kRelocalizing && confirmations_ >= config_.relocalize_confirm)) {
    state_ = TrackingState::kTracking;
    unconfirmed_request_.reset();
    ++counters_.recoveries;
    up.recovered = true;
    if (!episodes_.empty()) {
      episodes_.back().recovered_at_scan = scan_index;
      episodes_.back().recovered_at_stamp = stamp;
    }
    if (!config_.localization_only) pyramid_ = ScorePyramid();  // the map grows again
  }
  // The map grows only while tracking: never from a lost or unconfirmed pose.
  return state_ == TrackingState::kTracking;
}

void Mapper::rejectScan(std::size_t scan_index, double stamp, ScanUpdate& up) {
  up.status = ScanUpdate::Status::kRejected;
  ++counters_.rejected;
  if (consecutive_rejections_ == 0 && state_ == TrackingState::kTracking) {
    first_rejected_scan_ = scan_index;
    first_rejected_stamp_ = stamp;
  }
  ++consecutive_rejections_;
  // A relocalization the next scans do not confirm was wrong: lost again, and a request it
  // answered holds again.
  if (state_ == TrackingState::kRelocalizing) {
    state_ = TrackingState::kLost;
    if (unconfirmed_request_) requested_ = std::exchange(unconfirmed_request_, std::nullopt);
  }
}

void Mapper::countEpisodeScans(std::size_t scan_index, const ScanUpdate& up) {
  if (episodes_.empty() ||
      (episodes_.back().recovered_at_scan && *episodes_.back().recovered_at_scan != scan_index))
    return;
  LostEpisode& e = episodes_.back();
  const std::size_t n = (up.recovered ? scan_index : scan_index + 1) - e.first_rejected_scan;
  counters_.lost_scans += n - e.scans;
  e.scans = n;
}

bool Mapper::registerAt(const std::vector<Eigen::Vector2d>& points, const Pose2& prior,
                        const SearchWindow& window, ScanUpdate& up,
                        std::vector<Eigen::Vector2d>& icp_pts, Pose2& result,
                        double min_inlier_ratio, double max_rms) {
  // 2. Coarse search around the prior.
  Pose2 start = prior;
  if (config_.init == MapperConfig::Init::kCorrelative) {
    const auto coarse_pts = pick(points, voxelSubsample(points, 2.0 * config_.search_subsample));
    const auto fine_pts = pick(points, voxelSubsample(points, config_.search_subsample));
    const CorrelativeResult cr =
        correlativeSearch(coarse_pts, fine_pts, field_, prior, window, config_.search);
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
  result = Pose2::fromIsometry(up.icp.transform);
  // 4. Accept or reject. The plain loop (init kNone) is the poster's: every ICP result is
  // taken as it is, so that the comparison shows what the robust front end adds.
  return result.isFinite() && up.icp.inliers >= 3 &&
         (plainLoop() ||
          (up.icp.inlier_ratio >= min_inlier_ratio && up.icp.rms_residual <= max_rms &&
           std::hypot(result.x - start.x, result.y - start.y) <= config_.max_correction_xy &&
           std::abs(normalizeAngle(result.yaw - start.yaw)) <= config_.max_correction_yaw));
}

double Mapper::freeSpaceConflict(const std::vector<Eigen::Vector2d>& points,
                                 const Pose2& pose) const {
  if (points.empty()) return 0.0;
  const FreeSpaceGrid& free = freeSpace();
  std::size_t conflicts = 0;
  for (const Eigen::Vector2d& p : points) {
    const Eigen::Vector2d w = pose.transform(p);
    // Far from every map point (beyond the field's radius) and in space seen free twice.
    if (field_.nearestIndex(w) < 0 && free.freeCount(w) >= 2) ++conflicts;
  }
  return static_cast<double>(conflicts) / static_cast<double>(points.size());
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
  // Each laser's rays' ends in the map frame, its points first: the points to insert, the
  // returns to count and the free-space rays, transformed once.
  std::vector<std::vector<Eigen::Vector2d>> ends;
  ends.reserve(parts.size());
  for (const ScanPoints& sp : parts) ends.push_back(rayEnds(pose, sp));
  if (config_.hold_in_free_space) countReturns(pose, parts, ends);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const ScanPoints& sp = parts[k];
    // Normals from each laser's own beam neighbours, facing that laser.
    std::vector<Eigen::Vector2d> normals;
    estimateScanNormals(sp.points, sp.sensor_origin, config_.normal_radius, 6, normals);
    for (std::size_t i = 0; i < sp.points.size(); ++i) {
      const Eigen::Vector2d& w = ends[k][i];
      const Eigen::Vector2d normal = rot * normals[i];
      // Only a point the eps_D rule would take can be held (the test is cheap, the rule not).
      if (config_.hold_in_free_space && heldBack(w) && !map_.hasPointWithin(w, config_.map.eps_d)) {
        ++up.held;
        continue;
      }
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
  counters_.held += static_cast<std::size_t>(up.held);
  if (config_.forget_seen_through) {
    up.forgotten = forgetSeenThrough(pose, parts);
    counters_.forgotten += static_cast<std::size_t>(up.forgotten);
  }

  for (std::size_t k = 0; k < parts.size(); ++k)
    free_.addScan(pose.transform(parts[k].sensor_origin), ends[k]);
}

std::vector<Eigen::Vector2d> Mapper::rayEnds(const Pose2& pose, const ScanPoints& sp) {
  std::vector<Eigen::Vector2d> ends;
  ends.reserve(sp.points.size() + sp.no_return_ends.size());
  for (const auto& p : sp.points) ends.push_back(pose.transform(p));
  // No-return beams clear free space up to the configured ray length, but are no obstacles.
  for (const auto& p : sp.no_return_ends) ends.push_back(pose.transform(p));
  return ends;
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
  see_through_.clear();
  hold_balance_.clear();
  field_ = std::move(field);
  field_released_ = false;
  free_ = std::move(free);
  keyframes_ = s.keyframes;
  next_keyframe_ = max_kf;
  trajectory_.clear();
  cast_.clear();
  trimmed_ = false;
  initialized_ = false;
  last_odometry_.reset();
  last_delta_ = Pose2();
  resetTracking();
  // A localization map never changes: its relocalization pyramids are built now, once, not
  // at the first request.
  pyramid_ = ScorePyramid();
  if (config_.localization_only && config_.relocalize) ensurePyramid();
}

void Mapper::releaseField() {
  field_.clear();
  pyramid_ = ScorePyramid();
  field_released_ = true;
}

void Mapper::reset() {
  field_released_ = false;
  map_.clear();
  pyramid_ = ScorePyramid();
  see_through_.clear();
  field_.clear();
  free_.clear();
  hold_balance_.clear();
  keyframes_.clear();
  trajectory_.clear();
  cast_.clear();
  trimmed_ = false;
  counters_ = MapperCounters();
  initialized_ = false;
  pose_ = Pose2();
  last_delta_ = Pose2();
  last_odometry_.reset();
  next_keyframe_ = 0;
  resetTracking();
  episodes_.clear();
  noise_.reset();
}

void Mapper::resetTracking() {
  cov_.setZero();
  state_ = TrackingState::kTracking;
  consecutive_rejections_ = 0;
  confirmations_ = 0;
  lost_scans_in_episode_ = 0;
  hypotheses_.clear();
  pending_confirmations_ = 0;
  if (!config_.localization_only) pyramid_ = ScorePyramid();
  requested_.reset();
  unconfirmed_request_.reset();
  if (!episodes_.empty() && !episodes_.back().recovered_at_scan) episodes_.pop_back();
}

std::size_t Mapper::trimTrajectory(std::size_t keep) {
  if (trajectory_.size() <= keep) return 0;
  const std::size_t drop = trajectory_.size() - keep;
  trajectory_.erase(trajectory_.begin(), trajectory_.begin() + static_cast<std::ptrdiff_t>(drop));
  cast_.erase(cast_.begin(), cast_.begin() + static_cast<std::ptrdiff_t>(drop));
  trimmed_ = true;
  return drop;
}

void Mapper::setPose(const Pose2& pose, const std::optional<Pose2>& odometry) {
  pose_ = pose;
  initialized_ = true;
  last_delta_ = Pose2();
  last_odometry_ = (odometry && odometry->isFinite()) ? odometry : std::nullopt;
  resetTracking();
}

std::string Mapper::requestRelocalization(const std::optional<Pose2>& hint, double radius,
                                          double yaw) {
  if (map_.empty()) return "no map to search";
  if (hint && (!hint->isFinite() || !(radius > 0.0) || !std::isfinite(radius) || !(yaw > 0.0)))
    return "a hint needs finite x, y, yaw, a radius > 0 and a yaw tolerance > 0";
  resetTracking();
  RequestedSearch search;
  if (hint) {
    RelocalizationWindow w;
    w.center = *hint;
    w.xy = radius;
    w.yaw = std::min(yaw, M_PI);
    search.window = w;
  }
  requested_ = search;
  // A lost episode from the next scan on, as declared by the registration rule.
  state_ = TrackingState::kLost;
  ++counters_.lost_episodes;
  LostEpisode e;
  e.first_rejected_scan = e.lost_at_scan = counters_.scans;  // the next scan (its stamp then)
  episodes_.push_back(e);
  lost_scans_in_episode_ = 0;
  return {};
}

std::size_t Mapper::memoryBytes() const {
  return map_.size() * sizeof(SparsePointMap2::Point) + field_.memoryBytes() +
         free_.grid().memoryBytes() + keyframes_.size() * sizeof(MapSnapshot::Keyframe) +
         pyramid_.memoryBytes();
}

}  // namespace sparse_nav::core
