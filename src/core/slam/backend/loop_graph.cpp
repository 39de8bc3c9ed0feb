// The loop closure's keyframe graph and rules (loop_graph.hpp; the method in
// batch_loop_closure.hpp).

#include "sparse_nav/core/slam/backend/loop_graph.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "sparse_nav/core/common/scan_points.hpp"
#include "sparse_nav/core/slam/backend/registration_information.hpp"
#include "sparse_nav/core/slam/icp_targets.hpp"
#include "sparse_nav/core/slam/nearest_point_field.hpp"
#include "sparse_nav/core/slam/odometry_motion_model.hpp"
#include "sparse_nav/core/slam/sparse_point_map.hpp"

namespace sparse_nav::core {

namespace {

constexpr int kMinPoints = 20;  ///< fewer scan points are not registered
// ICP that moves further than this from where it started ran away (as the front end's rule).
constexpr double kMaxIcpCorrectionXy = 0.3;   ///< m
constexpr double kMaxIcpCorrectionYaw = 0.1;  ///< rad

Eigen::Matrix3d diagonalInformation(double sigma_xy, double sigma_yaw) {
  return Eigen::Vector3d(1.0 / (sigma_xy * sigma_xy), 1.0 / (sigma_xy * sigma_xy),
                         1.0 / (sigma_yaw * sigma_yaw))
      .asDiagonal();
}

/// The submap range a scan calls for (BatchLoopClosureConfig::submap_range_quantile): how far
/// the given quantile of its points reaches, bounded.
double submapReach(const std::vector<Eigen::Vector2d>& points,
                   const BatchLoopClosureConfig& config) {
  if (points.empty() || config.submap_range_quantile <= 0.0) return config.submap_range;
  std::vector<double> r2;
  r2.reserve(points.size());
  for (const Eigen::Vector2d& p : points) r2.push_back(p.squaredNorm());
  const auto at = static_cast<std::ptrdiff_t>(
      std::floor(config.submap_range_quantile * static_cast<double>(r2.size() - 1)));
  std::nth_element(r2.begin(), r2.begin() + at, r2.end());
  return std::clamp(std::sqrt(r2[static_cast<std::size_t>(at)]), config.submap_range,
                    config.submap_range_max);
}

}  // namespace

bool isKeyframe(const Pose2& last_keyframe, const BatchScan& scan,
                const BatchLoopClosureConfig& config) {
  const Pose2 d = Pose2::between(last_keyframe, scan.pose);
  return scan.registered && (std::hypot(d.x, d.y) >= config.keyframe_distance ||
                             std::abs(d.yaw) >= config.keyframe_yaw);
}

/// A node's local submap: the nearby scans in the node's own frame, with its lookup.
struct LoopGraph::Submap {
  SparsePointMap2 map;
  NearestPointField field;
  Submap(double voxel, const NearestPointField::Config& fc)
      : map(SparsePointMap2::Config{voxel}), field(fc) {}
};

void LoopGraph::addKeyframe(BatchScan scan) {
  const std::size_t k = scans_.size();
  if (k == 0) {
    travel_.push_back(0.0);
    front_.push_back(scan.pose);
    estimate_.push_back(scan.pose);
  } else {
    const Pose2& prev = front_.back();
    travel_.push_back(travel_.back() + std::hypot(scan.pose.x - prev.x, scan.pose.y - prev.y));
    estimate_.push_back(estimate_.back() * Pose2::between(prev, scan.pose));
    front_.push_back(scan.pose);
  }
  seq_measurement_.emplace_back(k == 0 ? Pose2() : Pose2::between(front_[k - 1], front_[k]));
  seq_information_.emplace_back(Eigen::Matrix3d::Zero());
  reach_.push_back(submapReach(scan.points, config_));
  scans_.push_back(std::move(scan));
}

BatchLoopClosureResult LoopGraph::runBatch() {
  BatchLoopClosureResult result;
  sequentialEdges(front_, result);
  for (int round = 0; round < config_.rounds; ++round) {
    ++result.rounds;
    double next_query = 0.0;
    const int added = findLoops(0, scans_.size(), next_query, result);
    if (added == 0 && round > 0) break;
    optimizeWithoutOutliers(result);
    // The loops have moved the neighbourhoods: register each scan again against its
    // predecessors as now placed, then solve once more.
    if (config_.rematch_sequential) {
      sequentialEdges(estimate_, result);
      optimizeWithoutOutliers(result);
    }
  }
  result.kept = static_cast<int>(loops_.size());
  result.loops = loops_;
  result.front_loop_chi_max = largestLoopChi(front_);
  // Without a loop, or with loops that all agree with the front end, there is nothing to
  // correct globally, and the front end, which registered each scan against the whole map, is
  // locally the better estimate than the short re-registration chains (measured on exp1.dat
  // and the simulated flat and cave, bench/RESULTS.md).
  result.applied = !loops_.empty() && result.front_loop_chi_max > config_.loop_agree_chi;
  result.poses = result.applied ? estimate_ : front_;
  return result;
}

std::unique_ptr<LoopGraph::Submap> LoopGraph::loopSubmap(int i) const {
  // The node's own scan first, so that where scans overlap its points are the ones kept.
  // Node i's submap is built for the matches against it and then dropped (a submap of 40 m
  // laser returns is megabytes; keeping one per node would not fit the memory budget).
  std::vector<int> order{i};
  for (int k = i - 1; k >= 0 && travel_[i] - travel_[k] <= config_.submap_travel; --k)
    order.push_back(k);
  for (int k = i + 1;
       k < static_cast<int>(scans_.size()) && travel_[k] - travel_[i] <= config_.submap_travel; ++k)
    order.push_back(k);
  // Its reach is the node's own (the scans matched against it are a few metres from it).
  return buildSubmap(i, order, estimate_, reach_[static_cast<std::size_t>(i)], true);
}

/// The scans `order` (first ones win where they overlap) placed by `placed`, in the frame of
/// node i. `with_scores`: for the correlative search too, not just for ICP.
std::unique_ptr<LoopGraph::Submap> LoopGraph::buildSubmap(int i, const std::vector<int>& order,
                                                          const std::vector<Pose2>& placed,
                                                          double range, bool with_scores) const {
  const Pose2& centre = placed[static_cast<std::size_t>(i)];
  std::vector<Eigen::Vector2d> pts, nrm;
  std::vector<std::uint32_t> from;
  for (int k : order) {
    const BatchScan& s = scans_[static_cast<std::size_t>(k)];
    if (k != i && !s.registered) continue;
    const Pose2 rel = Pose2::between(centre, placed[static_cast<std::size_t>(k)]);
    const Eigen::Matrix2d rot = rel.rotation();
    const double r2 = range * range;
    for (std::size_t p = 0; p < s.points.size(); ++p) {
      const Eigen::Vector2d q = rel.transform(s.points[p]);
      if (q.squaredNorm() > r2) continue;
      pts.push_back(q);
      nrm.push_back(p < s.normals.size() ? Eigen::Vector2d(rot * s.normals[p])
                                         : Eigen::Vector2d::Zero());
      from.push_back(static_cast<std::uint32_t>(k));
    }
  }
  NearestPointField::Config fc;
  fc.resolution = config_.submap_resolution;
  fc.with_scores = with_scores;
  fc.score_sigma = std::max(fc.score_sigma, fc.resolution);
  // Wide enough for ICP's first correspondences, no wider: stamping the lookup is most of a
  // submap's cost.
  fc.radius = config_.icp.max_correspondence_distance + fc.resolution;
  auto sm = std::make_unique<Submap>(config_.submap_voxel, fc);
  if (pts.empty()) return sm;
  const SparsePointMap2& m = sm->map;
  for (std::size_t p = 0; p < pts.size(); ++p) {
    const auto index = sm->map.insert(pts[p], pts[p], nrm[p], from[p]);
    if (!index) continue;
    sm->field.addPoint(
        pts[p], static_cast<std::int32_t>(*index),
        [&m](std::int32_t j) { return m.point(static_cast<std::uint32_t>(j)).position; }, nrm[p]);
  }
  return sm;
}

/// Matches scan j against node i's submap around the current estimate; true with the measured
/// pose of j in i's frame when every check passes.
bool LoopGraph::match(const Submap& sm, int i, int j, Pose2& measured) const {
  const BatchScan& s = scans_[static_cast<std::size_t>(j)];
  if (static_cast<int>(s.points.size()) < kMinPoints) return false;
  const double gap = travel_[j] - travel_[i];
  const Pose2 prior = Pose2::between(estimate_[static_cast<std::size_t>(i)],
                                     estimate_[static_cast<std::size_t>(j)]);
  const SearchWindow window{std::clamp(config_.loop_drift_per_metre * gap,
                                       config_.loop_window_xy_min, config_.loop_window_xy_max),
                            config_.loop_window_yaw};
  const auto coarse = pick(s.points, voxelSubsample(s.points, 0.4));
  const auto fine = pick(s.points, voxelSubsample(s.points, 0.2));
  const CorrelativeResult cr =
      correlativeSearch(coarse, fine, sm.field, prior, window, config_.search);
  if (cr.score < config_.loop_min_score) return false;
  const Eigen::Vector2d viewpoint = cr.pose.translation();
  const IcpResult<2> icp = alignIcp<2>(
      s.points, FieldIcpTarget{sm.field, sm.map, config_.reject_back_faces ? &viewpoint : nullptr},
      cr.pose.toIsometry(), config_.icp);
  const Pose2 out = Pose2::fromIsometry(icp.transform);
  if (!out.isFinite() || icp.inlier_ratio < config_.loop_min_inlier_ratio ||
      icp.rms_residual > config_.loop_max_rms || icp.degeneracy < config_.loop_min_degeneracy ||
      std::hypot(out.x - cr.pose.x, out.y - cr.pose.y) > kMaxIcpCorrectionXy ||
      std::abs(normalizeAngle(out.yaw - cr.pose.yaw)) > kMaxIcpCorrectionYaw)
    return false;
  measured = out;
  return true;
}

int LoopGraph::findLoops(std::size_t first, std::size_t last, double& next_query,
                         BatchLoopClosureResult& stats) {
  last = std::min(last, scans_.size());
  std::vector<std::pair<int, int>> pairs;  // (submap node, scan)
  for (int j = static_cast<int>(first); j < static_cast<int>(last); ++j) {
    if (travel_[j] < next_query || !scans_[static_cast<std::size_t>(j)].registered) continue;
    next_query = travel_[j] + config_.loop_node_stride;
    // Earlier nodes in reach, nearest first, at least a submap apart in travel.
    std::vector<std::pair<double, int>> near;
    const Pose2& pj = estimate_[static_cast<std::size_t>(j)];
    for (int i = 0; i < j; ++i) {
      if (!scans_[static_cast<std::size_t>(i)].registered) continue;  // no submap of its own
      const double gap = travel_[j] - travel_[i];
      if (gap < config_.loop_min_travel) break;  // travel_ grows with i
      const double radius =
          std::min(config_.loop_max_search_radius,
                   config_.loop_search_radius + config_.loop_drift_per_metre * gap);
      const Pose2& pi = estimate_[static_cast<std::size_t>(i)];
      const double d = std::hypot(pi.x - pj.x, pi.y - pj.y);
      if (d <= radius) near.emplace_back(d, i);
    }
    std::sort(near.begin(), near.end());
    std::vector<int> chosen;
    for (const auto& [d, i] : near) {
      if (static_cast<int>(chosen.size()) >= config_.loop_candidates_per_scan) break;
      bool separate = true;
      for (int c : chosen)
        if (std::abs(travel_[c] - travel_[i]) < config_.submap_travel) separate = false;
      if (!separate || tried_.count(key(i, j))) continue;
      chosen.push_back(i);
    }
    for (int i : chosen) pairs.emplace_back(i, j);
  }
  // By submap, so that each is built once per call.
  std::sort(pairs.begin(), pairs.end());
  std::unique_ptr<Submap> sm;
  int built = -1, added = 0;
  for (const auto& [i, j] : pairs) {
    if (i != built) {
      sm = loopSubmap(i);
      built = i;
    }
    ++stats.candidates;
    Pose2 measured;
    // A failed pair is tried again in a later call (the estimate has moved); a matched one is
    // kept.
    if (!match(*sm, i, j, measured)) continue;
    tried_.insert(key(i, j));
    ++stats.matched;
    ++added;
    loops_.push_back({i, j, measured});
  }
  return added;
}

/// A loop edge's information: the submap is not the truth (loop_sigma_xy, loop_sigma_yaw).
Eigen::Matrix3d LoopGraph::loopInformation() const {
  return diagonalInformation(config_.loop_sigma_xy, config_.loop_sigma_yaw);
}

std::vector<double> LoopGraph::loopChi(const std::vector<Pose2>& poses) const {
  const Eigen::Matrix3d info = loopInformation();
  std::vector<double> chi;
  chi.reserve(loops_.size());
  for (const BatchLoop& l : loops_) {
    const Pose2 d =
        l.measurement.inverse() * Pose2::between(poses[static_cast<std::size_t>(l.from)],
                                                 poses[static_cast<std::size_t>(l.to)]);
    const Eigen::Vector3d r(d.x, d.y, d.yaw);
    chi.push_back(std::sqrt(r.dot(info * r)));
  }
  return chi;
}

double LoopGraph::largestLoopChi(const std::vector<Pose2>& poses) const {
  double worst = 0.0;
  for (const double c : loopChi(poses)) worst = std::max(worst, c);
  return worst;
}

void LoopGraph::sequentialEdges(const std::vector<Pose2>& placed, BatchLoopClosureResult& stats) {
  for (std::size_t k = 1; k < scans_.size(); ++k) sequentialEdge(k, placed, stats);
}

/// Scan k registered against the scans just before it (a local submap of sequential_travel
/// metres in the frame of k - 1, placed by `placed`), so that the edge holds no pull of older,
/// drifted map points; where that fails, against sequential_retry_travel metres of them; where
/// that fails too, the front end's relative pose with a weak sigma.
void LoopGraph::sequentialEdge(std::size_t k, const std::vector<Pose2>& placed,
                               BatchLoopClosureResult& stats) {
  if (k == 0 || k >= scans_.size()) return;
  const BatchScan& s = scans_[k];
  seq_measurement_[k] = Pose2::between(front_[k - 1], front_[k]);
  const double step = std::hypot(seq_measurement_[k].x, seq_measurement_[k].y);
  const double sxy = config_.sequential_sigma_xy + config_.sequential_sigma_xy_per_metre * step;
  const double syaw = config_.sequential_sigma_yaw + config_.sequential_sigma_yaw_per_metre * step;
  const Eigen::Matrix3d weak = diagonalInformation(sxy * config_.unregistered_sigma_scale,
                                                   syaw * config_.unregistered_sigma_scale);
  if (!s.registered) {
    seq_information_[k] = weak;
    return;
  }
  seq_information_[k] = s.information.isZero() ? diagonalInformation(sxy, syaw) : s.information;
  if (!config_.rematch_sequential || static_cast<int>(s.points.size()) < kMinPoints) return;
  const int prev = static_cast<int>(k) - 1;
  const Pose2 start = Pose2::between(placed[k - 1], placed[k]);
  const Eigen::Vector2d viewpoint = start.translation();
  const auto match = [&](double travel) {
    std::vector<int> order;
    for (int j = prev; j >= 0 && travel_[prev] - travel_[j] <= travel; --j) order.push_back(j);
    // As far as scan k's own points reach: the ones beyond the submap would count as outliers.
    const std::unique_ptr<Submap> sm = buildSubmap(prev, order, placed, reach_[k], false);
    return alignIcp<2>(
        s.points,
        FieldIcpTarget{sm->field, sm->map, config_.reject_back_faces ? &viewpoint : nullptr},
        start.toIsometry(), config_.icp);
  };
  const auto fails = [&](const IcpResult<2>& r) {
    const Pose2 o = Pose2::fromIsometry(r.transform);
    return !o.isFinite() || r.inlier_ratio < config_.sequential_min_inlier_ratio ||
           r.rms_residual > config_.sequential_max_rms ||
           std::hypot(o.x - start.x, o.y - start.y) > kMaxIcpCorrectionXy ||
           std::abs(normalizeAngle(o.yaw - start.yaw)) > kMaxIcpCorrectionYaw;
  };
  IcpResult<2> icp = match(config_.sequential_travel);
  // Too little overlap with the scans just before (scans far apart, a turn): a longer stretch
  // of the run before falling back to the front end's relative pose.
  if (fails(icp) && config_.sequential_retry_travel > config_.sequential_travel)
    icp = match(config_.sequential_retry_travel);
  const Pose2 out = Pose2::fromIsometry(icp.transform);
  if (fails(icp)) {
    ++stats.sequential_fallbacks;
    seq_information_[k] = weak;
    return;
  }
  seq_measurement_[k] = out;
  seq_information_[k] = registrationInformation(icp, config_.sequential_information);
}

/// The motion model's covariance of an odometry increment, in the frame of its start.
Eigen::Matrix3d LoopGraph::odometryInformation(const Pose2& inc) const {
  const OdometryMotionNoise m = odometryMotionNoise(inc, config_.odom_alpha1, config_.odom_alpha2,
                                                    config_.odom_alpha3, config_.odom_alpha4);
  const double s_trans = std::max(config_.odom_sigma_min_xy, m.s_trans);
  // Along the direction of travel: s_trans; across it: the heading error s_rot1 times trans.
  const double s_across = std::max(config_.odom_sigma_min_xy, m.s_rot1 * m.trans);
  const double s_yaw = std::max(config_.odom_sigma_min_yaw, std::hypot(m.s_rot1, m.s_rot2));
  const double c = std::cos(m.rot1), s = std::sin(m.rot1);
  Eigen::Matrix2d r;
  r << c, -s, s, c;
  const Eigen::Matrix2d cov_xy =
      r * Eigen::Vector2d(s_trans * s_trans, s_across * s_across).asDiagonal() * r.transpose();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  cov.topLeftCorner<2, 2>() = cov_xy;
  cov(2, 2) = s_yaw * s_yaw;
  return cov.inverse();
}

PoseGraph2 LoopGraph::buildGraph() {
  odometry_edges_ = 0;
  PoseGraph2 g;
  for (const Pose2& p : front_) g.addNode(p);
  for (std::size_t k = 1; k < scans_.size(); ++k) {
    PoseGraphEdge e;
    e.from = static_cast<int>(k - 1);
    e.to = static_cast<int>(k);
    e.measurement = seq_measurement_[k];
    e.information = seq_information_[k];
    g.addEdge(e);
    if (config_.odometry_edges && scans_[k].odometry && scans_[k - 1].odometry &&
        !scans_[k].odometry_restart) {
      PoseGraphEdge o;
      o.from = e.from;
      o.to = e.to;
      o.measurement = Pose2::between(*scans_[k - 1].odometry, *scans_[k].odometry);
      o.information = odometryInformation(o.measurement);
      g.addEdge(o);
      ++odometry_edges_;
    }
  }
  for (const BatchLoop& l : loops_) {
    PoseGraphEdge e;
    e.from = l.from;
    e.to = l.to;
    e.measurement = l.measurement;
    e.information = loopInformation();
    e.huber_delta = config_.loop_huber;
    g.addEdge(e);
  }
  return g;
}

void LoopGraph::optimizeWithoutOutliers(BatchLoopClosureResult& stats) {
  if (scans_.size() < 2) return;
  for (int pass = 0; pass < 10; ++pass) {
    PoseGraph2 g = buildGraph();
    const PoseGraphResult r = g.optimize(30);
    if (solves_++ == 0) stats.initial_chi2 = r.initial_chi2;
    stats.final_chi2 = r.final_chi2;
    // Drop the loops the optimum still disagrees with (worst first, a few at a time: one bad
    // loop also strains the good ones near it).
    const std::size_t first_loop = scans_.size() - 1 + odometry_edges_;
    std::vector<std::pair<double, std::size_t>> bad;
    for (std::size_t k = 0; k < loops_.size(); ++k) {
      const PoseGraphEdge& e = g.edges()[first_loop + k];
      const Eigen::Vector3d err = g.edgeError(e);
      const double chi = std::sqrt(err.dot(e.information * err));
      if (chi > config_.loop_max_chi) bad.emplace_back(chi, k);
    }
    estimate_ = g.nodes();
    if (bad.empty()) return;
    std::sort(bad.rbegin(), bad.rend());
    const std::size_t drop = std::max<std::size_t>(1, bad.size() / 4);
    std::vector<bool> remove(loops_.size(), false);
    for (std::size_t k = 0; k < drop; ++k) remove[bad[k].second] = true;
    std::vector<BatchLoop> keep;
    for (std::size_t k = 0; k < loops_.size(); ++k)
      if (!remove[k]) keep.push_back(loops_[k]);
    loops_ = std::move(keep);
  }
}

}  // namespace sparse_nav::core
