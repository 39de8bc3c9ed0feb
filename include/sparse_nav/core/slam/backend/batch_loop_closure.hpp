#pragma once
// Batch loop closure: a global correction of a whole mapping run, after the incremental front
// end (Mapper) has registered every scan.
//
// Why a batch pass: the front end's trajectory is locally accurate (a few centimetres over a few
// metres) but drifts in long corridors, and the online back end (MapperConfig::loop_closure) has
// to decide on each loop the moment it sees it, against map points of many keyframes. Here every
// scan is known, so
//   1. the graph's nodes are keyframes (every keyframe_distance / keyframe_yaw of motion); the
//      scans in between ride on their keyframe with the front end's relative pose;
//   2. sequential edges: each keyframe registered again against a local submap of the keyframes
//      of the sequential_travel metres before it (point-to-line ICP, information from J^T J);
//      odometry edges (the motion model) hold what a registration leaves weak, e.g. the
//      position along a corridor;
//   3. loops: a keyframe is matched against the submap (keyframes within +-submap_travel) of an
//      earlier keyframe far back in travel but close in the current estimate (correlative
//      search over a window that grows with the travel in between, then ICP), kept only when
//      the match is strong and not degenerate;
//   4. the pose graph is solved with a Huber kernel on the loops; loops whose error stays large
//      are dropped and the graph is solved again from the front end's poses (a wrong loop
//      cannot keep its pull); the sequential edges are then registered again against the
//      corrected placement and the graph solved once more;
//   5. steps 3-4 repeat with the corrected estimate, which brings pairs that drift had pushed
//      apart into reach. A run without a single loop, or whose loops all agree with the front
//      end's poses (loop_agree_chi), comes back unchanged.
// The graph is the one of Lu & Milios ("Globally consistent range scan alignment", 1997), solved
// by PoseGraph2 (Grisetti et al.'s tutorial); loop verification by a submap match in the spirit
// of Hess et al. (Cartographer, ICRA 2016), on this package's sparse point maps.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/slam/backend/registration_information.hpp"
#include "sparse_nav/core/slam/correlative_matcher.hpp"
#include "sparse_nav/core/slam/icp.hpp"
#include "sparse_nav/core/slam/odometry_motion_model.hpp"

namespace sparse_nav::core {

/// One scan of the run, as the front end left it.
struct BatchScan {
  Pose2 pose;                            ///< front-end estimate of the base, map frame
  std::vector<Eigen::Vector2d> points;   ///< valid returns, base frame (subsampled is fine)
  std::vector<Eigen::Vector2d> normals;  ///< per point, base frame, zero when unknown
  bool registered = true;  ///< false: the front end kept the prior (a weaker sequential edge)
  /// Information of the registration (robot frame x, y, yaw), e.g.
  /// Mapper::registrationInformation: weak along a corridor. Zero: the config's sigma model.
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  /// Odometry pose at the scan, if any: consecutive readings add an odometry edge, which
  /// holds the directions the registration leaves weak.
  std::optional<Pose2> odometry;
  /// The odometry starts anew at this scan (a new mapping session on a saved map): its reading
  /// is in another odometry frame than the scan before's, so no odometry edge links the two.
  bool odometry_restart = false;
};

struct BatchLoopClosureConfig {
  double keyframe_distance = 0.3;  ///< the graph's nodes: a scan every this much travel (m) ...
  double keyframe_yaw = 0.2;       ///< ... or turn (rad); 0 and 0: every scan
  double submap_travel = 4.0;      ///< a node's submap: scans within this travel either side (m)
  double submap_voxel = 0.05;      ///< minimum point spacing in a submap (m)
  /// A submap holds the points within a range of its centre: the range that this quantile of
  /// the matched scan's own points reach (base frame), bounded to [submap_range,
  /// submap_range_max]. Points beyond the submap cannot match and count against the inlier
  /// ratio: with a fixed 15 m, an outdoor scan whose returns reach 80 m matched half its points
  /// and its sequential edges fell back to the front end's (bench/RESULTS.md, session 16).
  /// Indoors the quantile is mostly under submap_range, which then decides.
  double submap_range = 15.0;           ///< m, at least
  double submap_range_quantile = 0.9;   ///< 0: always submap_range
  double submap_range_max = 80.0;       ///< m
  double submap_resolution = 0.1;       ///< cell of a submap's lookup (m)
  double loop_min_travel = 8.0;         ///< travel between the two scans of a loop, at least (m)
  double loop_search_radius = 3.0;      ///< estimated distance of a candidate pair, at most (m) ...
  double loop_drift_per_metre = 0.03;   ///< ... plus this per metre of travel in between
  double loop_max_search_radius = 8.0;  ///< m
  double loop_window_xy_min = 0.3;      ///< search half-width (m), grown like the radius
  double loop_window_xy_max = 1.5;      ///< m
  double loop_window_yaw = 0.25;        ///< rad
  double loop_node_stride = 1.0;        ///< travel between scans that look for loops (m)
  int loop_candidates_per_scan = 3;     ///< nearest earlier nodes tried, separated in travel
  double loop_min_score = 0.55;         ///< correlative score of the match (0..1)
  double loop_min_inlier_ratio = 0.7;   ///< ICP inliers / scan points
  double loop_max_rms = 0.05;           ///< m
  double loop_min_degeneracy = 0.1;     ///< ICP degeneracy (0 = a corridor)
  /// Re-register each scan against the scans just before it (a local submap of
  /// sequential_travel metres) for the sequential edges, instead of the front end's relative
  /// pose, which the front end got against the whole (drifted) map.
  bool rematch_sequential = true;
  double sequential_travel = 2.0;  ///< m (longer submaps inherit more of the placement error)
  /// Where the sequential_travel submap fails the checks below (too little overlap: scans a
  /// metre or more apart, a turn), the scan is registered again against this much travel
  /// before the front end's relative pose is taken, weakly (m; <= sequential_travel: no
  /// retry). Orebro (scans ~1 m apart) fell back on 72 of 236 edges, 51 with the retry.
  double sequential_retry_travel = 6.0;
  double sequential_min_inlier_ratio = 0.5;  ///< else the front end's relative pose, weakly
  double sequential_max_rms = 0.1;           ///< m
  RegistrationInformationConfig sequential_information = [] {
    RegistrationInformationConfig c;
    c.effective_points = 10.0;
    return c;
  }();
  double sequential_sigma_xy = 0.03;              ///< front-end relative pose, per edge (m) ...
  double sequential_sigma_xy_per_metre = 0.02;    ///< ... plus per metre of the step
  double sequential_sigma_yaw = 0.0087;           ///< rad (0.5 deg) ...
  double sequential_sigma_yaw_per_metre = 0.005;  ///< ... plus per metre of the step
  double unregistered_sigma_scale = 5.0;          ///< sigma factor of an edge into a rejected scan
  // Odometry edges: the motion model of Thrun, Burgard & Fox 5.4 (odometry_motion_model.hpp).
  // The defaults are the model's generic prior; after a front-end run, set them to the front
  // end's estimate (Mapper::odometryNoise().alphas(), as sparse_nav_offline's batch pass does):
  // one model, one source.
  bool odometry_edges = true;
  double odom_alpha1 = OdometryNoiseAlphas().alpha1;  ///< rotation noise per rad of rotation
  double odom_alpha2 = OdometryNoiseAlphas().alpha2;  ///< rotation noise per metre (rad/m)
  double odom_alpha3 = OdometryNoiseAlphas().alpha3;  ///< translation noise per metre
  double odom_alpha4 = OdometryNoiseAlphas().alpha4;  ///< translation noise per rad (m/rad)
  double odom_sigma_min_xy = 0.01;                    ///< m
  double odom_sigma_min_yaw = 0.005;                  ///< rad
  double loop_sigma_xy = 0.05;     ///< a loop's sigma: the submap is not the truth (m)
  double loop_sigma_yaw = 0.0175;  ///< rad (1 deg)
  double loop_huber = 2.0;         ///< Huber kernel on loops (Mahalanobis distance)
  double loop_max_chi = 3.0;       ///< loops still above this after optimisation are dropped
  /// When every loop of the final graph agrees with the front end's poses within this
  /// Mahalanobis distance, the run has no drift to correct and comes back unchanged: the front
  /// end registered each scan against the whole map, and the graph's chains of short
  /// registrations are locally the weaker estimate (simulated flat and cave: 0.008 / 0.012 m
  /// RMSE for the front end, 0.024 / 0.030 m after an unneeded correction). 0: always correct.
  double loop_agree_chi = 2.0;
  int rounds = 3;
  /// Online back end only (online_back_end.hpp): a correction waits until the loops that call
  /// for it (those that disagree with the applied poses) come from at least this many keyframes'
  /// loop searches (each loop_node_stride of travel apart), so that one look-alike place cannot
  /// move the map alone; the batch pass sees every loop at once and needs no such wait. 1: the
  /// first disagreeing loop corrects.
  int online_corroboration = 3;
  /// Online back end only: after a correction, a keyframe that searched for loops and was moved
  /// at least this much (m) by it searches again from where it is now (the batch pass's next
  /// round, for the keyframes it would change).
  double online_research_moved = 0.15;
  /// As MapperConfig::reject_back_faces: ICP skips submap points facing away from the scan
  /// (the far faces of walls thinner than the map's spacing, as in the simulated worlds).
  bool reject_back_faces = false;
  /// Loop ICP; it starts from the correlative search's result, so its first correspondences
  /// need not reach far.
  IcpConfig icp = [] {
    IcpConfig c;
    c.max_correspondence_distance = 0.3;
    return c;
  }();
  CorrelativeConfig search;
  std::string validate() const;
};

struct BatchLoop {
  int from = 0, to = 0;  ///< scan indices, from < to
  Pose2 measurement;     ///< pose of `to` in the frame of `from`
};

struct BatchLoopClosureResult {
  std::vector<Pose2> poses;      ///< corrected pose per input scan
  std::vector<BatchLoop> loops;  ///< the loops of the final graph
  int candidates = 0;            ///< pairs matched
  int matched = 0;               ///< pairs whose match passed the checks
  int kept = 0;                  ///< loops in the final graph
  int rounds = 0;
  int keyframes = 0;  ///< the graph's nodes
  /// false: no loop was found, or every loop agreed with the front end (loop_agree_chi); the
  /// poses are the front end's, unchanged.
  bool applied = false;
  /// The largest Mahalanobis distance of a final loop from the front end's poses.
  double front_loop_chi_max = 0.0;
  int sequential_fallbacks = 0;  ///< sequential re-registrations that failed, over all rounds
  double initial_chi2 = 0.0, final_chi2 = 0.0;
};

/// Corrects the whole trajectory; `scans` in run order. Throws std::invalid_argument on an
/// invalid config. With fewer than two scans, or when no loop is found, the poses come back
/// unchanged (`applied` false).
BatchLoopClosureResult closeLoopsBatch(const std::vector<BatchScan>& scans,
                                       const BatchLoopClosureConfig& config);

}  // namespace sparse_nav::core
