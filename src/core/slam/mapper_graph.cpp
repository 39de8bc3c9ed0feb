// The mapper's back-end: pose-graph edges from each registration, loop detection against "old"
// keyframes, optimisation and re-anchoring of the map. See MapperConfig's loop_* fields.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "sparse_nav/core/slam/backend/registration_information.hpp"
#include "sparse_nav/core/slam/icp_targets.hpp"
#include "sparse_nav/core/slam/mapper.hpp"

namespace sparse_nav::core {

Eigen::Matrix3d Mapper::odometryInformation(const SearchWindow& w) const {
  const double k = config_.window_sigmas > 0.0 ? config_.window_sigmas : 3.0;
  const double sxy = std::max(w.xy / k, 0.01), syaw = std::max(w.yaw / k, 0.002);
  return Eigen::Vector3d(1.0 / (sxy * sxy), 1.0 / (sxy * sxy), 1.0 / (syaw * syaw)).asDiagonal();
}

Eigen::Matrix3d Mapper::registrationInformation(const IcpResult<2>& icp) const {
  RegistrationInformationConfig c;
  c.effective_points = config_.info_effective_points;
  c.sigma_min = config_.info_sigma_min;
  c.floor_xy = config_.info_floor_xy;
  c.floor_yaw = config_.info_floor_yaw;
  return core::registrationInformation(icp, c);
}

void Mapper::updateGraph(int node, const std::vector<Eigen::Vector2d>& icp_points,
                         const std::optional<Pose2>& increment, ScanUpdate& up) {
  const Pose2 prev = trajectory_.back();  // == graph node node - 1
  // The re-registrations against old / recent points skip back faces like the front end does.
  const Eigen::Vector2d here(up.pose.x, up.pose.y);
  const Eigen::Vector2d* viewpoint = config_.reject_back_faces ? &here : nullptr;
  PoseGraphEdge seq;
  seq.from = node - 1;
  seq.to = node;
  seq.measurement = Pose2::between(prev, up.pose);
  seq.information = odometryInformation(windowFor(increment));
  if (up.status != ScanUpdate::Status::kRegistered) {
    graph_.addEdge(seq);
    return;
  }

  // Which keyframes does the registered scan match? Old = more than loop_min_gap scans ago.
  const auto split = static_cast<std::uint32_t>(std::max(0, node - config_.loop_min_gap));
  const double gate2 =
      config_.icp.min_correspondence_distance * config_.icp.min_correspondence_distance;
  std::unordered_map<std::uint32_t, int> old_votes;
  int matched = 0, matched_old = 0;
  for (const auto& p : icp_points) {
    const Eigen::Vector2d w = up.pose.transform(p);
    const std::int32_t i = field_.nearestIndex(w);
    if (i < 0) continue;
    const auto& mp = map_.point(static_cast<std::uint32_t>(i));
    if ((mp.position - w).squaredNorm() > gate2) continue;
    ++matched;
    if (mp.keyframe < split) {
      ++matched_old;
      ++old_votes[mp.keyframe];
    }
  }
  const bool revisit = split > 0 && matched_old >= config_.loop_min_old_points &&
                       matched_old >= config_.loop_min_old_fraction * matched;
  if (!revisit) {
    seq.information += registrationInformation(up.icp);
    graph_.addEdge(seq);
    if (split > 0 && config_.loop_wide_search &&
        node - last_wide_search_ >= config_.loop_search_interval)
      searchWideLoop(node, icp_points, up);
    return;
  }

  // Sequential edge from the recent points only, so that the snap onto the old map (the loop)
  // is not hidden inside the sequential measurement.
  if (matched - matched_old >= config_.loop_min_old_points) {
    const IcpResult<2> recent =
        alignIcp<2>(icp_points, AgeFilteredIcpTarget{map_, split, false, viewpoint},
                    up.pose.toIsometry(), config_.icp);
    if (recent.inliers >= config_.loop_min_old_points &&
        recent.rms_residual <= config_.max_rms_residual) {
      seq.measurement = Pose2::between(prev, Pose2::fromIsometry(recent.transform));
      seq.information += registrationInformation(recent);
    }
  }
  graph_.addEdge(seq);

  // Loop edge from the old points only, to the old keyframe matched most.
  const IcpResult<2> old =
      alignIcp<2>(icp_points, AgeFilteredIcpTarget{map_, split, true, viewpoint},
                  up.pose.toIsometry(), config_.icp);
  if (old.inliers < config_.loop_min_old_points || old.rms_residual > config_.loop_max_rms ||
      old.inlier_ratio < config_.loop_min_inlier_ratio * matched_old / std::max(1, matched) ||
      old.degeneracy < config_.loop_min_degeneracy)
    return;
  const auto best =
      std::max_element(old_votes.begin(), old_votes.end(),
                       [](const auto& a, const auto& b) { return a.second < b.second; });
  addLoopEdge(static_cast<int>(best->first), node, old, up);
}

bool Mapper::searchWideLoop(int node, const std::vector<Eigen::Vector2d>& icp_points,
                            ScanUpdate& up) {
  const auto split = static_cast<std::uint32_t>(std::max(0, node - config_.loop_min_gap));
  const Eigen::Vector2d here(up.pose.x, up.pose.y);
  const Eigen::Vector2d* viewpoint = config_.reject_back_faces ? &here : nullptr;
  const double r2 = config_.loop_search_radius * config_.loop_search_radius;
  bool near_old = false;
  for (const auto& kf : keyframes_) {
    if (kf.id >= split) break;  // keyframes_ is in scan order
    if ((Eigen::Vector2d(kf.pose.x, kf.pose.y) - here).squaredNorm() <= r2) {
      near_old = true;
      break;
    }
  }
  if (!near_old) return false;
  last_wide_search_ = node;

  // A lookup of the old points around the robot only (coarser than the front end's: it is
  // built for this one search).
  std::vector<std::uint32_t> near;
  map_.radiusSearch(here, config_.loop_points_radius, near);
  std::vector<Eigen::Vector2d> old_pos;
  std::vector<std::uint32_t> old_kf;
  NearestPointField::Config fc;
  fc.resolution = 0.1;
  fc.radius = 0.4;
  fc.score_sigma = 0.15;
  fc.segment_half_length = config_.field.segment_half_length;
  NearestPointField field(fc);
  for (const std::uint32_t i : near) {
    const auto& mp = map_.point(i);
    if (mp.keyframe >= split) continue;
    old_pos.push_back(mp.position);
    old_kf.push_back(mp.keyframe);
    field.addPoint(
        mp.position, static_cast<std::int32_t>(old_pos.size() - 1),
        [&old_pos](std::int32_t j) { return old_pos[static_cast<std::size_t>(j)]; }, mp.normal);
  }
  if (static_cast<int>(old_pos.size()) < config_.loop_min_old_points) return false;

  const auto coarse_pts =
      pick(icp_points, voxelSubsample(icp_points, 2.0 * config_.search_subsample));
  const auto fine_pts = pick(icp_points, voxelSubsample(icp_points, config_.search_subsample));
  const CorrelativeResult cr = correlativeSearch(
      coarse_pts, fine_pts, field, up.pose,
      SearchWindow{config_.loop_window_xy, config_.loop_window_yaw}, config_.search);
  if (cr.score < config_.loop_min_score) return false;
  const IcpResult<2> old =
      alignIcp<2>(icp_points, AgeFilteredIcpTarget{map_, split, true, viewpoint},
                  cr.pose.toIsometry(), config_.icp);
  if (old.inliers < config_.loop_min_old_points || old.rms_residual > config_.loop_max_rms ||
      old.inlier_ratio < config_.loop_wide_min_inlier_ratio ||
      old.degeneracy < config_.loop_min_degeneracy)
    return false;

  // The old keyframe the aligned scan matches most.
  std::unordered_map<std::uint32_t, int> votes;
  const Pose2 result = Pose2::fromIsometry(old.transform);
  for (const auto& p : icp_points) {
    const std::int32_t i = field.nearestIndex(result.transform(p));
    if (i >= 0) ++votes[old_kf[static_cast<std::size_t>(i)]];
  }
  if (votes.empty()) return false;
  const auto best = std::max_element(
      votes.begin(), votes.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  addLoopEdge(static_cast<int>(best->first), node, old, up);
  return true;
}

void Mapper::addLoopEdge(int from, int node, const IcpResult<2>& result, ScanUpdate& up) {
  PoseGraphEdge loop;
  loop.from = from;
  loop.to = node;
  loop.measurement = Pose2::between(graph_.nodes()[from], Pose2::fromIsometry(result.transform));
  loop.information = registrationInformation(result);
  loop.huber_delta = config_.loop_huber;
  graph_.addEdge(loop);
  ++counters_.loop_edges;
  up.loop_closed = true;

  const Eigen::Vector3d e = graph_.edgeError(loop);
  const bool disagrees = std::hypot(e.x(), e.y()) > config_.loop_trigger_xy ||
                         std::abs(e.z()) > config_.loop_trigger_yaw;
  if (!disagrees || node - last_optimization_ < config_.loop_min_scans_between_optimizations)
    return;

  // Optimise, then move the map with its keyframes.
  std::vector<Pose2> before = trajectory_;
  before.push_back(up.pose);
  graph_.optimize(10);
  const auto& nodes = graph_.nodes();
  for (int k = 0; k < node; ++k) trajectory_[k] = nodes[k];
  up.pose = nodes[node];
  for (auto& kf : keyframes_)
    if (kf.id < nodes.size()) kf.pose = nodes[kf.id];
  reanchorMap(before);
  free_stale_ = true;
  last_optimization_ = node;
  ++counters_.optimizations;
  up.optimized = true;
}

void Mapper::reanchorMap(const std::vector<Pose2>& before) {
  const auto& nodes = graph_.nodes();
  const std::vector<SparsePointMap2::Point> points = map_.points();
  map_.clear();
  see_through_.clear();  // the indices change
  field_.clear();
  // Re-insert in the original order, so where corrected points now crowd each other, the
  // oldest keeps its place (the eps_D rule again).
  for (const auto& p : points) {
    const std::uint32_t kf = p.keyframe;
    if (kf >= nodes.size() || kf >= before.size()) continue;
    const Pose2& now = nodes[kf];
    const Eigen::Vector2d w = now.transform(p.local);
    const Eigen::Vector2d n = Eigen::Rotation2Dd(now.yaw - before[kf].yaw) * p.normal;
    const auto index = map_.insert(w, p.local, n, kf);
    if (!index) continue;
    field_.addPoint(
        w, static_cast<std::int32_t>(*index),
        [this](std::int32_t j) { return map_.point(static_cast<std::uint32_t>(j)).position; }, n);
  }
}

void Mapper::rebuildFreeSpace() const {
  free_.clear();
  std::vector<Eigen::Vector2d> ends;
  const std::size_t n = std::min(scan_store_.size(), trajectory_.size());
  for (std::size_t k = 0; k < n; ++k) {
    const StoredScan& s = scan_store_[k];
    if (s.ends.empty()) continue;
    const Pose2& pose = trajectory_[k];
    ends.clear();
    for (const auto& e : s.ends) ends.push_back(pose.transform(e.cast<double>()));
    free_.addScan(pose.transform(s.origin.cast<double>()), ends);
  }
  free_stale_ = false;
}

const FreeSpaceGrid& Mapper::freeSpace() const {
  if (free_stale_) rebuildFreeSpace();
  return free_;
}

}  // namespace sparse_nav::core
