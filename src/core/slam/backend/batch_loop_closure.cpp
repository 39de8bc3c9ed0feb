// Batch loop closure over a whole run (see batch_loop_closure.hpp for the method).

#include "sparse_nav/core/slam/backend/batch_loop_closure.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <unordered_set>

#include "sparse_nav/core/slam/icp_targets.hpp"
#include "sparse_nav/core/slam/nearest_point_field.hpp"
#include "sparse_nav/core/slam/odometry_motion_model.hpp"
#include "sparse_nav/core/slam/backend/pose_graph.hpp"
#include "sparse_nav/core/slam/backend/registration_information.hpp"
#include "sparse_nav/core/common/scan_points.hpp"
#include "sparse_nav/core/slam/sparse_point_map.hpp"

namespace sparse_nav::core {

std::string BatchLoopClosureConfig::validate() const {
  if (!(submap_travel > 0.0)) return "batch submap_travel must be > 0";
  if (!(submap_voxel > 0.0)) return "batch submap_voxel must be > 0";
  if (!(submap_range > 0.0)) return "batch submap_range must be > 0";
  if (!(submap_resolution > 0.0) || submap_resolution > 0.5)
    return "batch submap_resolution must be in (0, 0.5] m";
  if (!(loop_min_travel > 0.0)) return "batch loop_min_travel must be > 0";
  if (!(loop_search_radius > 0.0) || !(loop_max_search_radius >= loop_search_radius))
    return "batch loop_search_radius must be > 0 and <= loop_max_search_radius";
  if (!(loop_drift_per_metre >= 0.0)) return "batch loop_drift_per_metre must be >= 0";
  if (!(loop_window_xy_min > 0.0) || !(loop_window_xy_max >= loop_window_xy_min))
    return "batch loop_window_xy_min must be > 0 and <= loop_window_xy_max";
  if (!(loop_window_yaw > 0.0)) return "batch loop_window_yaw must be > 0";
  if (!(loop_node_stride >= 0.0)) return "batch loop_node_stride must be >= 0";
  if (loop_candidates_per_scan < 1) return "batch loop_candidates_per_scan must be >= 1";
  if (!(loop_min_score >= 0.0 && loop_min_score <= 1.0))
    return "batch loop_min_score must be in [0, 1]";
  if (!(loop_min_inlier_ratio >= 0.0 && loop_min_inlier_ratio <= 1.0))
    return "batch loop_min_inlier_ratio must be in [0, 1]";
  if (!(loop_max_rms > 0.0)) return "batch loop_max_rms must be > 0";
  if (!(loop_min_degeneracy >= 0.0 && loop_min_degeneracy <= 1.0))
    return "batch loop_min_degeneracy must be in [0, 1]";
  if (!(sequential_sigma_xy > 0.0) || !(sequential_sigma_yaw > 0.0) ||
      !(sequential_sigma_xy_per_metre >= 0.0) || !(sequential_sigma_yaw_per_metre >= 0.0))
    return "batch sequential sigmas must be > 0 (per-metre terms >= 0)";
  if (!(sequential_travel > 0.0)) return "batch sequential_travel must be > 0";
  if (!(sequential_min_inlier_ratio >= 0.0 && sequential_min_inlier_ratio <= 1.0))
    return "batch sequential_min_inlier_ratio must be in [0, 1]";
  if (!(sequential_max_rms > 0.0)) return "batch sequential_max_rms must be > 0";
  if (!(sequential_information.effective_points > 0.0) ||
      !(sequential_information.sigma_min > 0.0) || !(sequential_information.floor_xy >= 0.0) ||
      !(sequential_information.floor_yaw >= 0.0))
    return "batch sequential_information: effective_points, sigma_min > 0, floors >= 0";
  if (!(unregistered_sigma_scale >= 1.0)) return "batch unregistered_sigma_scale must be >= 1";
  if (!(loop_sigma_xy > 0.0) || !(loop_sigma_yaw > 0.0)) return "batch loop sigmas must be > 0";
  if (!(loop_huber >= 0.0)) return "batch loop_huber must be >= 0";
  if (!(loop_max_chi > 0.0)) return "batch loop_max_chi must be > 0";
  if (!(loop_agree_chi >= 0.0)) return "batch loop_agree_chi must be >= 0 (0: always correct)";
  if (rounds < 1 || rounds > 20) return "batch rounds must be in [1, 20]";
  if (!(keyframe_distance >= 0.0) || !(keyframe_yaw >= 0.0))
    return "batch keyframe_distance and keyframe_yaw must be >= 0";
  if (!(odom_alpha1 >= 0.0) || !(odom_alpha2 >= 0.0) || !(odom_alpha3 >= 0.0) ||
      !(odom_alpha4 >= 0.0))
    return "batch odom_alpha1..4 must be >= 0";
  if (!(odom_sigma_min_xy > 0.0) || !(odom_sigma_min_yaw > 0.0))
    return "batch odom_sigma_min_xy/yaw must be > 0";
  if (std::string p = icp.validate(); !p.empty()) return p;
  return search.validate();
}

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

/// A node's local submap: the nearby scans in the node's own frame, with its lookup.
struct Submap {
  SparsePointMap2 map;
  NearestPointField field;
  Submap(double voxel, const NearestPointField::Config& fc)
      : map(SparsePointMap2::Config{voxel}), field(fc) {}
};

class BatchLoopCloser {
 public:
  BatchLoopCloser(const std::vector<BatchScan>& scans, const BatchLoopClosureConfig& config)
      : scans_(scans), config_(config), travel_(scans.size(), 0.0) {
    for (std::size_t k = 1; k < scans_.size(); ++k)
      travel_[k] = travel_[k - 1] + std::hypot(scans_[k].pose.x - scans_[k - 1].pose.x,
                                               scans_[k].pose.y - scans_[k - 1].pose.y);
    for (const auto& s : scans_) front_.push_back(s.pose);
    estimate_ = front_;
  }

  BatchLoopClosureResult run() {
    BatchLoopClosureResult result;
    sequentialEdges(front_, result);
    for (int round = 0; round < config_.rounds; ++round) {
      ++result.rounds;
      const std::size_t before = loops_.size();
      findLoops(result);
      if (loops_.size() == before && round > 0) break;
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

 private:
  using Loop = BatchLoop;

  /// Node i's submap, built for the matches against it and then dropped (a submap of 40 m
  /// laser returns is megabytes; keeping one per node would not fit the memory budget).
  std::unique_ptr<Submap> buildSubmap(int i) const {
    // The node's own scan first, so that where scans overlap its points are the ones kept.
    std::vector<int> order{i};
    for (int k = i - 1; k >= 0 && travel_[i] - travel_[k] <= config_.submap_travel; --k)
      order.push_back(k);
    for (int k = i + 1;
         k < static_cast<int>(scans_.size()) && travel_[k] - travel_[i] <= config_.submap_travel;
         ++k)
      order.push_back(k);
    return buildSubmap(i, order, estimate_, true);
  }

  /// The scans `order` (first ones win where they overlap) placed by `placed`, in the frame of
  /// node i.
  /// `with_scores`: for the correlative search too, not just for ICP.
  std::unique_ptr<Submap> buildSubmap(int i, const std::vector<int>& order,
                                      const std::vector<Pose2>& placed, bool with_scores) const {
    const Pose2& centre = placed[static_cast<std::size_t>(i)];
    std::vector<Eigen::Vector2d> pts, nrm;
    std::vector<std::uint32_t> from;
    for (int k : order) {
      const BatchScan& s = scans_[static_cast<std::size_t>(k)];
      if (k != i && !s.registered) continue;
      const Pose2 rel = Pose2::between(centre, placed[static_cast<std::size_t>(k)]);
      const Eigen::Matrix2d rot = rel.rotation();
      const double r2 = config_.submap_range * config_.submap_range;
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
    Eigen::Vector2d lo = pts[0], hi = pts[0];
    for (const auto& p : pts) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    sm->field.reserve(lo, hi);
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

  /// Matches scan j against node i's submap around the current estimate; true with the
  /// measured pose of j in i's frame when every check passes.
  bool match(const Submap& sm, int i, int j, Pose2& measured) const {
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
        s.points,
        FieldIcpTarget{sm.field, sm.map, config_.reject_back_faces ? &viewpoint : nullptr},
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

  void findLoops(BatchLoopClosureResult& result) {
    const int n = static_cast<int>(scans_.size());
    std::vector<std::pair<int, int>> pairs;  // (submap node, scan)
    double next_query = 0.0;
    for (int j = 0; j < n; ++j) {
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
    // By submap, so that each is built once per round.
    std::sort(pairs.begin(), pairs.end());
    std::unique_ptr<Submap> sm;
    int built = -1;
    for (const auto& [i, j] : pairs) {
      if (i != built) {
        sm = buildSubmap(i);
        built = i;
      }
      ++result.candidates;
      Pose2 measured;
      // A failed pair is tried again in a later round (the estimate has moved); a matched one
      // is kept.
      if (!match(*sm, i, j, measured)) continue;
      tried_.insert(key(i, j));
      ++result.matched;
      loops_.push_back({i, j, measured});
    }
  }

  /// A loop edge's information: the submap is not the truth (loop_sigma_xy, loop_sigma_yaw).
  Eigen::Matrix3d loopInformation() const {
    return diagonalInformation(config_.loop_sigma_xy, config_.loop_sigma_yaw);
  }

  /// The largest Mahalanobis distance of a loop measurement from the relative pose in `poses`.
  double largestLoopChi(const std::vector<Pose2>& poses) const {
    const Eigen::Matrix3d info = loopInformation();
    double worst = 0.0;
    for (const Loop& l : loops_) {
      const Pose2 d =
          l.measurement.inverse() * Pose2::between(poses[static_cast<std::size_t>(l.from)],
                                                   poses[static_cast<std::size_t>(l.to)]);
      const Eigen::Vector3d r(d.x, d.y, d.yaw);
      worst = std::max(worst, std::sqrt(r.dot(info * r)));
    }
    return worst;
  }

  static long long key(int i, int j) { return static_cast<long long>(i) * 1000000LL + j; }

  /// Sequential edges: scan k registered against the scans just before it (a local submap of
  /// sequential_travel metres in the frame of k - 1, placed by `placed`), so that the edge holds
  /// no pull of older, drifted map points. Where that fails, the front end's relative pose
  /// with a weak sigma.
  void sequentialEdges(const std::vector<Pose2>& placed, BatchLoopClosureResult& result) {
    const std::size_t n = scans_.size();
    seq_measurement_.assign(n, Pose2());
    seq_information_.assign(n, Eigen::Matrix3d::Zero());
    for (std::size_t k = 1; k < n; ++k) {
      const BatchScan& s = scans_[k];
      seq_measurement_[k] = Pose2::between(front_[k - 1], front_[k]);
      const double step = std::hypot(seq_measurement_[k].x, seq_measurement_[k].y);
      const double sxy = config_.sequential_sigma_xy + config_.sequential_sigma_xy_per_metre * step;
      const double syaw =
          config_.sequential_sigma_yaw + config_.sequential_sigma_yaw_per_metre * step;
      const Eigen::Matrix3d weak = diagonalInformation(sxy * config_.unregistered_sigma_scale,
                                                       syaw * config_.unregistered_sigma_scale);
      if (!s.registered) {
        seq_information_[k] = weak;
        continue;
      }
      seq_information_[k] = s.information.isZero() ? diagonalInformation(sxy, syaw) : s.information;
      if (!config_.rematch_sequential || static_cast<int>(s.points.size()) < kMinPoints) continue;
      const int prev = static_cast<int>(k) - 1;
      std::vector<int> order;
      for (int j = prev; j >= 0 && travel_[prev] - travel_[j] <= config_.sequential_travel; --j)
        order.push_back(j);
      const std::unique_ptr<Submap> sm = buildSubmap(prev, order, placed, false);
      const Pose2 start = Pose2::between(placed[k - 1], placed[k]);
      const Eigen::Vector2d viewpoint = start.translation();
      const IcpResult<2> icp = alignIcp<2>(
          s.points,
          FieldIcpTarget{sm->field, sm->map, config_.reject_back_faces ? &viewpoint : nullptr},
          start.toIsometry(), config_.icp);
      const Pose2 out = Pose2::fromIsometry(icp.transform);
      if (!out.isFinite() || icp.inlier_ratio < config_.sequential_min_inlier_ratio ||
          icp.rms_residual > config_.sequential_max_rms ||
          std::hypot(out.x - start.x, out.y - start.y) > kMaxIcpCorrectionXy ||
          std::abs(normalizeAngle(out.yaw - start.yaw)) > kMaxIcpCorrectionYaw) {
        ++result.sequential_fallbacks;
        seq_information_[k] = weak;
        continue;
      }
      seq_measurement_[k] = out;
      seq_information_[k] = registrationInformation(icp, config_.sequential_information);
    }
  }

  /// The motion model's covariance of an odometry increment, in the frame of its start.
  Eigen::Matrix3d odometryInformation(const Pose2& inc) const {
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

  PoseGraph2 buildGraph() {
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
    for (const Loop& l : loops_) {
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

  void optimizeWithoutOutliers(BatchLoopClosureResult& result) {
    for (int pass = 0; pass < 10; ++pass) {
      PoseGraph2 g = buildGraph();
      const PoseGraphResult r = g.optimize(30);
      if (pass == 0 && result.rounds == 1) result.initial_chi2 = r.initial_chi2;
      result.final_chi2 = r.final_chi2;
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
      if (bad.empty()) {
        estimate_ = g.nodes();
        return;
      }
      std::sort(bad.rbegin(), bad.rend());
      const std::size_t drop = std::max<std::size_t>(1, bad.size() / 4);
      std::vector<bool> remove(loops_.size(), false);
      for (std::size_t k = 0; k < drop; ++k) remove[bad[k].second] = true;
      std::vector<Loop> keep;
      for (std::size_t k = 0; k < loops_.size(); ++k)
        if (!remove[k]) keep.push_back(loops_[k]);
      loops_ = std::move(keep);
      estimate_ = g.nodes();
    }
  }

  const std::vector<BatchScan>& scans_;
  const BatchLoopClosureConfig& config_;
  std::vector<double> travel_;
  std::vector<Pose2> front_, estimate_;
  std::vector<Pose2> seq_measurement_;  ///< per scan k >= 1: pose of k in the frame of k - 1
  std::vector<Eigen::Matrix3d> seq_information_;
  std::vector<Loop> loops_;
  std::size_t odometry_edges_ = 0;       ///< in the last graph built (they precede the loops)
  std::unordered_set<long long> tried_;  ///< pairs already matched
};

}  // namespace

BatchLoopClosureResult closeLoopsBatch(const std::vector<BatchScan>& scans,
                                       const BatchLoopClosureConfig& config) {
  if (const std::string p = config.validate(); !p.empty()) throw std::invalid_argument(p);
  if (scans.size() < 2) {
    BatchLoopClosureResult r;
    for (const auto& s : scans) r.poses.push_back(s.pose);
    return r;
  }
  // The graph's nodes are keyframes: a scan every keyframe_distance / keyframe_yaw of motion.
  // Scans in between ride on the keyframe before them with the front end's relative pose.
  // Per-edge error floors then count per keyframe, not per scan: at 40 Hz, 2 cm apart, a floor
  // per scan would make the registrations' sum weaker than the odometry's.
  std::vector<std::size_t> keyframe_of(scans.size(), 0);
  std::vector<BatchScan> keyframes;
  std::vector<std::size_t> keyframe_scan;
  // An odometry restart between two keyframes (at either scan or between them) breaks the
  // odometry edge between them: their readings are in different odometry frames.
  bool restart_pending = false;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    bool key = keyframes.empty();
    restart_pending = restart_pending || scans[k].odometry_restart;
    if (!key) {
      const Pose2 d = Pose2::between(scans[keyframe_scan.back()].pose, scans[k].pose);
      key = std::hypot(d.x, d.y) >= config.keyframe_distance ||
            std::abs(d.yaw) >= config.keyframe_yaw || k + 1 == scans.size() ||
            scans[k].odometry_restart;
      // A rejected scan is no keyframe (its pose is the front end's prior, not a match).
      key = key && (scans[k].registered || k + 1 == scans.size());
    }
    if (key) {
      keyframes.push_back(scans[k]);
      keyframes.back().odometry_restart = restart_pending && keyframes.size() > 1;
      restart_pending = false;
      keyframe_scan.push_back(k);
    }
    keyframe_of[k] = keyframes.size() - 1;
  }
  BatchLoopClosureResult r =
      keyframes.size() < 2 ? BatchLoopClosureResult{} : BatchLoopCloser(keyframes, config).run();
  if (keyframes.size() < 2)
    for (const auto& kf : keyframes) r.poses.push_back(kf.pose);
  for (BatchLoop& l : r.loops) {
    l.from = static_cast<int>(keyframe_scan[static_cast<std::size_t>(l.from)]);
    l.to = static_cast<int>(keyframe_scan[static_cast<std::size_t>(l.to)]);
  }
  r.keyframes = static_cast<int>(keyframes.size());
  std::vector<Pose2> poses(scans.size());
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const std::size_t f = keyframe_of[k];
    poses[k] = r.poses[f] * Pose2::between(scans[keyframe_scan[f]].pose, scans[k].pose);
  }
  r.poses = std::move(poses);
  return r;
}

}  // namespace sparse_nav::core
