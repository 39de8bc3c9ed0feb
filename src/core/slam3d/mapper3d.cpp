#include "sparse_nav/core/slam3d/mapper3d.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sparse_nav/core/slam3d/voxel_filter.hpp"

namespace sparse_nav::core {
namespace {

double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

IcpConfig Mapper3dConfig::defaultIcp() {
  IcpConfig c;
  c.metric = IcpConfig::Metric::kPointToLine;  // point-to-plane in 3D
  c.rejection = IcpConfig::Rejection::kHuber;
  c.huber_scale = 0.05;
  // The coarse stage has brought the scan within a few centimetres: a narrow gate keeps the
  // query grid's cells small (twice the gate), which is most of the ICP time.
  c.max_iterations = 20;
  c.max_correspondence_distance = 0.5;
  c.min_correspondence_distance = 0.3;
  // An update below 0.5 mm / 0.03 deg changes nothing that the next scan would notice.
  c.convergence_translation = 5e-4;
  c.convergence_rotation = 5e-4;
  // The constant-velocity prior can be off by a walking step's jerk: no pull towards it.
  c.prior_sigma_xy = 0.0;
  c.prior_sigma_yaw = 0.0;
  return c;
}

IcpConfig Mapper3dConfig::defaultCoarseIcp() {
  IcpConfig c = defaultIcp();
  c.huber_scale = 0.3;
  c.max_iterations = 30;
  c.max_correspondence_distance = 4.0;
  c.min_correspondence_distance = 1.5;
  c.convergence_translation = 1e-3;
  c.convergence_rotation = 1e-3;
  return c;
}

IcpConfig Mapper3dConfig::effectiveIcp() const {
  IcpConfig c = icp;
  c.min_correspondence_distance = std::max(c.min_correspondence_distance, map.eps_d);
  c.max_correspondence_distance =
      std::max({c.max_correspondence_distance, 1.5 * map.eps_d, c.min_correspondence_distance});
  return c;
}

std::string Mapper3dConfig::validate() const {
  if (std::string e = map.validate(); !e.empty()) return e;
  if (std::string e = icp.validate(); !e.empty()) return e;
  if (!(voxel >= 0.0) || !std::isfinite(voxel) || voxel > 10.0)
    return "map3d voxel must be in [0, 10] m (0 = off), got " + std::to_string(voxel);
  if (!(min_range >= 0.0) || !std::isfinite(min_range))
    return "map3d min_range must be >= 0 m, got " + std::to_string(min_range);
  if (!(max_range > min_range)) return "map3d max_range must be > min_range";
  if (!(min_inlier_ratio >= 0.0 && min_inlier_ratio <= 1.0))
    return "map3d min_inlier_ratio must be in [0, 1], got " + std::to_string(min_inlier_ratio);
  if (!(good_inlier_ratio >= min_inlier_ratio && good_inlier_ratio <= 1.0))
    return "map3d good_inlier_ratio must be in [min_inlier_ratio, 1], got " +
           std::to_string(good_inlier_ratio);
  if (std::string e = coarse_icp.validate(); !e.empty()) return "coarse " + e;
  if (std::string e = search.validate(); !e.empty()) return e;
  if (!(coarse_eps >= 0.0) || !std::isfinite(coarse_eps) || coarse_eps > 5.0)
    return "map3d coarse_eps must be in [0, 5] m (0 = no coarse stage), got " +
           std::to_string(coarse_eps);
  if (!(coarse_voxel >= 0.0) || !std::isfinite(coarse_voxel) || coarse_voxel > 10.0)
    return "map3d coarse_voxel must be in [0, 10] m, got " + std::to_string(coarse_voxel);
  if (coarse_icp.max_correspondence_distance > 5.0)
    return "map3d coarse_icp max_correspondence_distance must be <= 5 m";
  if (effectiveIcp().max_correspondence_distance > 5.0)
    return "map3d icp max_correspondence_distance (raised to 1.5 eps_d) must be <= 5 m";
  return {};
}

namespace {

const Mapper3dConfig& checked(const Mapper3dConfig& config) {
  if (std::string e = config.validate(); !e.empty()) throw std::invalid_argument(e);
  return config;
}

}  // namespace

Mapper3d::Mapper3d(const Mapper3dConfig& config)
    : config_(checked(config)),
      icp_(config.effectiveIcp()),
      map_(config.map, icp_.max_correspondence_distance),
      search_(config.search) {
  if (config.coarse_eps > 0.0) {
    SurfaceMap3Config c = config.map;
    c.eps_d = config.coarse_eps;
    c.normal_radius = 0.0;  // automatic for the coarse spacing
    coarse_.emplace(c, config.coarse_icp.max_correspondence_distance);
  }
}

IcpResult<3> Mapper3d::refine(const Eigen::Isometry3d& start,
                              const std::vector<Eigen::Vector3d>& coarse_source,
                              const std::vector<Eigen::Vector3d>& source, Scan3Result& r) const {
  Eigen::Isometry3d from = start;
  auto t0 = std::chrono::steady_clock::now();
  if (coarse_ && coarse_->size() > 0) {
    const IcpResult<3> coarse = alignIcp<3>(coarse_source, *coarse_, start, config_.coarse_icp);
    r.coarse_iterations += coarse.iterations;
    if (coarse.transform.matrix().allFinite() && coarse.inlier_ratio >= config_.min_inlier_ratio)
      from = coarse.transform;
  }
  r.coarse = from;
  r.coarse_ms += msSince(t0);
  t0 = std::chrono::steady_clock::now();
  IcpResult<3> fine = alignIcp<3>(source, map_, from, icp_);
  r.fine_ms += msSince(t0);
  return fine;
}

void Mapper3d::insertScan(const std::vector<Eigen::Vector3d>& candidates,
                          const std::vector<Eigen::Vector3d>& coarse_source, Scan3Result& r) {
  const auto keyframe = static_cast<std::uint32_t>(trajectory_.size());
  std::vector<Eigen::Vector3d> world;
  world.reserve(candidates.size());
  for (const Eigen::Vector3d& p : candidates) world.push_back(r.pose * p);
  const std::size_t before = map_.size();
  r.added = map_.insert(world, candidates, keyframe);
  if (config_.rotation_search) {
    world.clear();
    for (std::size_t i = before; i < map_.size(); ++i)
      world.push_back(map_.map().point(static_cast<std::uint32_t>(i)).position);
    search_.addPoints(world);
  }
  if (coarse_) {
    world.clear();
    for (const Eigen::Vector3d& p : coarse_source) world.push_back(r.pose * p);
    coarse_->insert(world, coarse_source, keyframe);
  }
}

Scan3Result Mapper3d::addScan(const std::vector<Eigen::Vector3d>& points,
                              const std::optional<Eigen::Isometry3d>& motion) {
  Scan3Result r;
  r.input_points = points.size();
  auto t0 = std::chrono::steady_clock::now();
  // The map candidates first (the finest subsample), then the coarser ones from them: one
  // pass over the raw cloud instead of three, at the price of "first point per voxel" meaning
  // first among the candidates.
  const double insert_voxel =
      config_.voxel > 0.0 ? std::min(config_.voxel, config_.map.eps_d) : 0.0;
  const std::vector<Eigen::Vector3d> candidates =
      voxelSubsample(points, insert_voxel, config_.min_range, config_.max_range);
  const double all = std::numeric_limits<double>::infinity();
  const std::vector<Eigen::Vector3d> source = strideSubsample(
      config_.voxel > insert_voxel ? voxelSubsample(candidates, config_.voxel, 0.0, all)
                                   : candidates,
      config_.max_icp_points);
  std::vector<Eigen::Vector3d> coarse_source;
  if (coarse_) {
    coarse_source =
        config_.coarse_voxel >= insert_voxel
            ? voxelSubsample(candidates, config_.coarse_voxel, 0.0, all)
            : voxelSubsample(points, config_.coarse_voxel, config_.min_range, config_.max_range);
  }
  r.icp_points = source.size();
  r.candidates = candidates.size();
  r.subsample_ms = msSince(t0);

  const Eigen::Isometry3d last =
      trajectory_.empty() ? Eigen::Isometry3d::Identity() : trajectory_.back();
  r.prior = r.pose = r.coarse = last * (motion ? *motion : velocity_);
  bool insert = trajectory_.empty();
  if (!trajectory_.empty() && map_.size() > 0) {
    std::vector<Eigen::Isometry3d> starts = {r.prior};
    if (config_.rotation_search && !motion) {
      t0 = std::chrono::steady_clock::now();
      // Constant velocity, and standing still: the turn rate may just have reversed.
      const RotationSearch3::Result found =
          search_.search(coarse_source.empty() ? source : coarse_source, {r.prior, last});
      starts = found.candidates;
      r.search_score = found.score;
      r.prior_score = found.base_score;
      r.search_ms = msSince(t0);
    }
    // The search's best first; the next only when ICP from it does not fit well.
    IcpResult<3> best;
    Eigen::Isometry3d best_coarse = r.prior;
    for (const Eigen::Isometry3d& start : starts) {
      const IcpResult<3> icp = refine(start, coarse_source, source, r);
      if (!icp.transform.matrix().allFinite()) continue;
      if (icp.inlier_ratio > best.inlier_ratio) {
        best = icp;
        best_coarse = r.coarse;
      }
      ++r.starts_tried;
      if (best.inlier_ratio >= config_.good_inlier_ratio) break;
    }
    r.coarse = best_coarse;
    r.rms_residual = best.rms_residual;
    r.inlier_ratio = best.inlier_ratio;
    r.iterations = best.iterations;
    if (best.inlier_ratio >= config_.min_inlier_ratio) {
      r.pose = best.transform;
      // Re-orthonormalise: thousands of composed updates drift off SO(3) otherwise.
      r.pose.linear() = Eigen::Quaterniond(r.pose.rotation()).normalized().toRotationMatrix();
      r.registered = true;
      insert = true;
    }
  }
  t0 = std::chrono::steady_clock::now();
  if (insert) insertScan(candidates, coarse_source, r);
  r.insert_ms = msSince(t0);
  if (!trajectory_.empty()) velocity_ = last.inverse() * r.pose;
  trajectory_.push_back(r.pose);
  return r;
}

}  // namespace sparse_nav::core
