#pragma once
// The poster's incremental range-image registration loop, made robust:
//   1. prior  = last pose ⊕ odometry increment (constant velocity without odometry);
//   2. coarse correlative search around the prior, as wide as the prior's uncertainty;
//   3. ICP (point-to-line by default; point-to-point as in the poster) against the map;
//   4. accept or reject the registration (rule below); rejected scans keep the prior;
//   5. insert the registered points into the sparse map with the eps_D rule and ray-cast the
//      scan into the free-space grid (skipped in localization-only mode).
//
// Acceptance rule (documented in docs/ARCHITECTURE.md): a registration is accepted when
//   inlier_ratio >= min_inlier_ratio, rms_residual <= max_rms_residual, and the ICP result lies
//   within max_correction_xy / max_correction_yaw of the search result (ICP did not run away).
// Otherwise the scan keeps the prior pose, is counted as rejected and is not inserted.
// With init = kNone (the poster's plain loop) every finite ICP result is accepted.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/common/laser_scan.hpp"
#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/common/scan_points.hpp"
#include "sparse_nav/core/slam/correlative_matcher.hpp"
#include "sparse_nav/core/slam/free_space_grid.hpp"
#include "sparse_nav/core/slam/icp.hpp"
#include "sparse_nav/core/slam/map_snapshot.hpp"
#include "sparse_nav/core/slam/nearest_point_field.hpp"
#include "sparse_nav/core/slam/odometry_motion_model.hpp"
#include "sparse_nav/core/slam/relocalizer.hpp"
#include "sparse_nav/core/slam/relocalizer_check.hpp"
#include "sparse_nav/core/slam/sparse_point_map.hpp"

namespace sparse_nav::core {

/// One laser's share of a scan, in the base frame (see Mapper::processPoints).
struct SensorPoints {
  std::vector<Eigen::Vector2d> points;  ///< valid returns, in beam order
  Eigen::Vector2d sensor_origin = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> no_return_ends;  ///< optional: clear free space only
};

struct MapperConfig {
  enum class Init { kCorrelative, kNone };

  SparsePointMap2::Config map;
  NearestPointField::Config field;
  FreeSpaceGrid::Config free_space;
  ScanPointsConfig scan;
  IcpConfig icp;
  CorrelativeConfig search;

  Init init = Init::kCorrelative;  ///< kNone: the poster's plain loop (prior, then ICP)
  bool localization_only = false;  ///< register against the map, never insert
  int min_points = 20;             ///< scans with fewer valid points are not registered

  /// ICP ignores map points whose normal faces away from the robot: the far face of a wall
  /// thinner than eps_D, of which the map keeps only the face seen first (icp_targets.hpp).
  /// A large gain in the simulated worlds (0.1 m walls), mixed on the five real logs
  /// (bench/RESULTS.md), hence off by default.
  bool reject_back_faces = false;
  double icp_subsample = 0.08;    ///< voxel edge for the ICP source points (m)
  double search_subsample = 0.2;  ///< voxel edge for the correlative search points (m)
  double normal_radius = 0.3;     ///< neighbourhood for scan normals (m)

  // The map keeps up (mapping mode; mapper_forget.cpp): a map point that `forget_after` views see
  // through is removed, so a person who stood still or a door since opened leaves no wall. Seen
  // through: the two beams that bracket its bearing both end more than forget_margin beyond it,
  // it lies within forget_max_range of the laser, and the beams meet its surface at a steep
  // enough angle (|cos| to its normal >= forget_min_incidence: a wall seen at a grazing angle
  // is not seen through). A return on a point resets its count (hysteresis: one passing beam
  // never removes static structure). Off by default: on the five real logs it is mixed (fhw ATE
  // 0.141 -> 0.131 m, csail 0.101 -> 0.129 m, the others within 0.002 m; bench/RESULTS.md), and
  // in the simulator it removes most of what walking people leave but costs the maze's tour
  // (58 -> 44 of 62 legs): a drifted map is "seen through" too.
  bool forget_seen_through = false;
  int forget_after = 3;
  double forget_margin = 0.2;          ///< m
  double forget_max_range = 6.0;       ///< m
  double forget_min_incidence = 0.34;  ///< |cos| (about 70 degrees from the normal)
  /// Views count only from places at least this far apart (m): a robot standing still sees the
  /// same gap between a chair's legs in every scan, which is one view, not forget_after.
  double forget_view_spacing = 0.3;

  // New things in known free space wait (mapping mode; mapper_hold.cpp): a new point whose cell
  // the free-space grid has seen free is held back until the laser has returned from that cell
  // at least as often as rays passed through it. A person walking through a room the robot has
  // seen leaves no wall; a box that stays, or a door that closed, joins once it has been seen
  // longer than its place was seen open. Points in space never seen free (exploring) join at
  // once. The counts are one bounded balance per cell (returns minus rays through; the rays of
  // returns only: a beam without a return is no evidence here, nor for forgetting). With
  // forget_seen_through as well, a point seen through at a view whose cell's balance is below
  // -32 leaves at once (mapper_forget.cpp): join at >= 0, leave below -32. Off by default
  // (bench/RESULTS.md, Sessions 14 and 16).
  bool hold_in_free_space = false;

  // Search window: the n-sigma envelope of the pose's uncertainty since the last registered
  // scan, under the odometry motion model of Thrun, Burgard & Fox, "Probabilistic Robotics" 5.4
  // (rot1, trans, rot2 with noise alphas; odometry_motion_model.hpp), plus a base for the error
  // already in the pose. Each odometry increment since the last registration adds its model
  // covariance, and the yaw uncertainty grows the position's with the distance driven, so the
  // window widens with every rejected scan (a fixed window per scan without odometry).
  // odom_alpha1..4 are the model's prior; with adapt_odometry_noise the mapper estimates them as
  // the run goes from the residuals of accepted registrations against their priors
  // (OdometryNoiseEstimator), and the estimate is what the window (and the batch pass) uses.
  double odom_alpha1 = OdometryNoiseAlphas().alpha1;  ///< rotation noise per rad of rotation
  double odom_alpha2 = OdometryNoiseAlphas().alpha2;  ///< rotation noise per metre (rad/m)
  double odom_alpha3 = OdometryNoiseAlphas().alpha3;  ///< translation noise per metre
  double odom_alpha4 = OdometryNoiseAlphas().alpha4;  ///< translation noise per rad (m/rad)
  bool adapt_odometry_noise = true;
  OdometryNoiseEstimatorConfig odometry_noise;
  double window_sigmas = 3.0;
  double window_xy_base = 0.1;
  double window_yaw_base = 0.035;  ///< 2 deg
  /// The largest window of a normal registration. A window that would be wider (the pose has
  /// been unregistered for long) means the pose is lost: the relocalization search takes over.
  double window_xy_max = 0.8;
  /// The heading is searched as wide as the model says, up to a full turn: in-place turns with
  /// a tiny translation have a wide heading uncertainty in the model (its rot1 and rot2 are then
  /// large) while the position stays well known. A tighter cap cut off the right answer there
  /// and the next scan registered at a wrong place (bench/RESULTS.md, session 13).
  double window_yaw_max = M_PI;
  double window_xy_no_odometry = 0.3;
  double window_yaw_no_odometry = 0.25;

  // Lost and relocalization. After lost_after consecutive rejected scans, or when the window
  // needed exceeds window_*_max after a rejection, the pose is lost: no scan is inserted. Each
  // lost scan is still registered around its prior as usual; when that fails, a
  // relocalization search (relocalizer.hpp) runs against the map, first near the dead-reckoned
  // pose (a window of the pose's uncertainty, at least relocalize_xy_min / relocalize_yaw_min),
  // then, every relocalize_global_every lost scans, over the whole map at every heading. Its
  // result is refined (correlative search, ICP) and must pass the acceptance test below; the
  // pose then jumps there (state relocalizing) and the next relocalize_confirm scans must
  // register normally before the map grows again (state tracking, one recovery).
  int lost_after = 3;
  bool relocalize = true;
  RelocalizerConfig relocalizer;
  double relocalize_xy_min = 2.0;        ///< m
  double relocalize_yaw_min = 0.6;       ///< rad
  double relocalize_xy_local_max = 8.0;  ///< the local window's largest half-width (m)
  int relocalize_global_every = 5;       ///< lost scans between whole-map searches (1: every one)
  double relocalize_global_min_score = 0.6;  ///< a whole-map result's score, at least (0..1)
  /// Work bound of a requested whole-map search (requestRelocalization without a hint), in
  /// place of relocalizer.max_nodes: the robot is known to be lost, so one search may take
  /// longer (about 1 s on the Intel map) rather than give no answer (bench/kidnap.cpp).
  long relocalize_request_max_nodes = 8000000;
  int relocalize_confirm = 2;  ///< normal registrations that confirm a relocalization
  /// Look-alike places (a corridor, a row of similar rooms): when several verified hypotheses
  /// score within relocalizer.ambiguity_ratio of the best, they are kept instead of refused and
  /// each is tracked through up to this many following scans (moved by the odometry, then
  /// registered and checked as the verification does). A hypothesis whose registration fails
  /// is dropped; the answer is the one left, or the one whose product of refined scores over
  /// the scans leads every other's by the ambiguity ratio (mapper_hypotheses.cpp), and its
  /// tracked scans count as its confirmations. Still
  /// alike after these scans: no answer (searched again). 0: refused at once (sessions 9-13).
  int relocalize_hypothesis_scans = 3;
  double relocalize_min_inlier_ratio = 0.5;  ///< ICP inliers / points of the verified result
  double relocalize_max_rms = 0.08;          ///< m
  /// A registration while not tracking (and every relocalization) is refused when more than
  /// this share of its points lands in observed free space, away from every map point: at a
  /// wrong place the scan's walls cross space the map saw empty; in unmapped space they do not.
  double relocalize_max_free_conflict = 0.1;
  /// The same, the other way round (relocalizer_check.hpp): a relocalization, and every scan
  /// that confirms it, is refused when its scan sees through more than this share of the map
  /// points it has a say about (hit or passed by its beams). 1 = off, the default: at the right
  /// place four of the logs' final maps give median shares of 0.17 (intel) to 0.48 (fhw), up to
  /// 0.74 (bench/RESULTS.md, kidnap), so no bar separates a wrong place from a right one.
  double relocalize_max_see_through = 1.0;
  ViewCheckConfig relocalize_view;

  /// Corridors: when the ICP degeneracy (smallest / largest eigenvalue of the translational
  /// normal matrix, 0 in a featureless corridor) is below this, the accepted pose takes its
  /// translation along the weakest direction partly from the odometry prior, with weight
  /// 1 - degeneracy / degenerate_prior (all of it at 0). Along a corridor of a sparse map the
  /// match only has the eps_D spacing of the wall points to go by, and jitters by it. 0 = off.
  double degenerate_prior = 0.0;

  // Acceptance.
  double min_inlier_ratio = 0.3;
  double max_rms_residual = 0.1;
  double max_correction_xy = 0.3;
  double max_correction_yaw = 0.1;

  // Registration information: the pose covariance the Slam publishes, the odometry noise
  // estimate's floor and the pose graphs' registration edges (the online back end and the batch
  // pass, backend/registration_information.hpp) share this one model.
  /// Information of a registration = ICP J^T J / sigma^2 scaled to this many independent points
  /// (neighbouring scan points are correlated; without it the graph trusts ICP far too much).
  double info_effective_points = 30.0;
  double info_sigma_min = 0.02;
  double info_floor_xy = 0.02;     ///< model-error floor on a registration's sigma (m)
  double info_floor_yaw = 0.0087;  ///< ... and on its yaw sigma (rad), 0.5 deg

  /// Returns an empty string when valid, else a message naming the bad field.
  std::string validate() const;
};

/// The front end's tracking state. kTracking: registering (isolated rejections included);
/// kLost: lost_after rejections in a row (or a window past its bound), the pose is dead
/// reckoning, relocalization searches run; kRelocalizing: a verified relocalization moved the
/// pose, the next scans confirm it. The map grows only while tracking.
enum class TrackingState { kTracking, kLost, kRelocalizing };
const char* toString(TrackingState s);

struct ScanUpdate {
  enum class Status { kFirst, kRegistered, kRejected, kTooFewPoints };
  Status status = Status::kFirst;
  Pose2 prior;
  Pose2 pose;  ///< estimated robot base pose in the map frame
  double search_score = 0.0;
  IcpResult<2> icp;
  int inserted = 0;   ///< points added to the map
  int forgotten = 0;  ///< map points removed: the laser saw through them
  int held = 0;       ///< new points held back: their place was seen free (hold_in_free_space)
  int valid_points = 0;
  ScanFilterStats filter;
  SearchWindow window;  ///< the search window used (or that would have been used)
  TrackingState tracking = TrackingState::kTracking;  ///< the state after this scan
  bool relocalization_searched = false;               ///< a relocalization search ran for this scan
  bool relocalized = false;  ///< ... and its verified result moved the pose
  bool recovered = false;    ///< this scan ended a lost episode (tracking again)
  bool became_lost = false;  ///< this scan declared the pose lost (a new episode)
  /// Map-frame covariance (x, y, yaw) of the pose's uncertainty since the last registered scan
  /// (Mapper::poseCovariance after this scan): the motion model's dead reckoning when rejected.
  Eigen::Matrix3d dead_reckoning_covariance = Eigen::Matrix3d::Zero();
  double relocalization_ms = 0.0;
  /// The last relocalization search of this scan (when relocalization_searched) and what the
  /// verification made of it: "accepted", "not found", "truncated", "refused: ..." (a static
  /// string, for logs and benchmarks).
  RelocalizationResult relocalization;
  const char* relocalization_verdict = "";
  /// Look-alike hypotheses still tracked after this scan (relocalize_hypothesis_scans), and
  /// what became of them this scan ("" when none was tracked).
  int hypotheses = 0;
  const char* hypotheses_verdict = "";
  /// The hypotheses that passed this scan's verification: pose = registered here, score = the
  /// product of its refined scores so far, verified = this scan's refined score.
  std::vector<RelocalizationCandidate> tracked_hypotheses;
};

const char* toString(ScanUpdate::Status s);

struct MapperCounters {
  std::size_t scans = 0, registered = 0, rejected = 0, too_few_points = 0;
  ScanFilterStats filter;
  std::size_t lost_episodes = 0;  ///< times the pose was declared lost
  std::size_t lost_scans = 0;     ///< scans processed while not tracking
  std::size_t recoveries = 0;     ///< lost episodes that ended tracking again
  std::size_t relocalization_searches = 0, relocalizations = 0;  ///< searches, verified results
  std::size_t forgotten = 0;  ///< map points removed because the laser saw through them
  std::size_t held = 0;       ///< new points held back in known free space (per scan, summed)
  double relocalization_ms_total = 0.0, relocalization_ms_max = 0.0;
};

/// One lost episode: from the first rejected scan of the run that led to it until the scan
/// that confirmed the recovery (none while still lost). Scan indices count every scan given to
/// the mapper since its last reset.
struct LostEpisode {
  std::size_t first_rejected_scan = 0;
  double first_rejected_stamp = 0.0;
  std::size_t lost_at_scan = 0;  ///< the scan at which it was declared lost
  double lost_at_stamp = 0.0;
  std::optional<std::size_t> recovered_at_scan;
  double recovered_at_stamp = 0.0;
  std::size_t scans = 0;  ///< scans without a confirmed registration in the episode
};

class Mapper {
 public:
  explicit Mapper(const MapperConfig& config);  ///< throws std::invalid_argument when invalid
  Mapper(const Mapper&) = delete;
  Mapper& operator=(const Mapper&) = delete;

  /// Registers one scan. `odometry` is the robot's odometry pose at the scan time, if any.
  ScanUpdate processScan(const LaserScan& scan, const std::optional<Pose2>& odometry);

  /// Registers one scan given as points (e.g. a ROS PointCloud2 from LaserBridge): `points` are
  /// the valid returns in the base frame, in beam order (normals come from scan neighbours),
  /// `sensor_origin` the laser's position in the base frame (ray-casting, normal orientation),
  /// `no_return_ends` optional ends of beams without a return (they clear free space only).
  /// Non-finite points and points outside config().scan's range window around the sensor are
  /// dropped and counted. It shares processScan's code path after the scan-to-points step, so
  ///   processPoints(p.points, p.sensor_origin, stamp, odom, p.no_return_ends)
  /// with p = scanToPoints(scan, config().scan) gives the same pose and map as processScan.
  ScanUpdate processPoints(const std::vector<Eigen::Vector2d>& points,
                           const Eigen::Vector2d& sensor_origin, double stamp,
                           const std::optional<Pose2>& odometry,
                           const std::vector<Eigen::Vector2d>& no_return_ends = {});
  /// Several lasers at one instant (their points moved into the base frame at `stamp` by the
  /// caller): registered together as one scan, while normals and free-space rays use each
  /// laser's own origin. One element is exactly the single-laser processPoints above.
  ScanUpdate processPoints(const std::vector<SensorPoints>& sensors, double stamp,
                           const std::optional<Pose2>& odometry);

  /// Mapping with known poses: inserts the scan at `pose` (map frame) without registering it,
  /// e.g. to rebuild the map after a batch correction of the whole run
  /// (batch_loop_closure.hpp). Counts as registered; the pose graph is not touched. With
  /// `insert` false the pose is only recorded (a scan the front end had rejected): the scan
  /// counts as rejected and adds nothing to the map.
  ScanUpdate processScanAt(const LaserScan& scan, const Pose2& pose, bool insert = true);
  ScanUpdate processPointsAt(const std::vector<SensorPoints>& sensors, double stamp,
                             const Pose2& pose, bool insert = true);
  /// processPoints' filter of one laser's points: non-finite and out-of-window points dropped
  /// and counted (the points the front end registers, e.g. for the batch pass's record).
  ScanPoints filterPoints(const SensorPoints& sensor) const;

  const MapperConfig& config() const { return config_; }
  const SparsePointMap2& map() const { return map_; }
  /// The map's nearest-point field (its grids' tiles and bounding-box views, e.g. for memory).
  const NearestPointField& field() const { return field_; }
  /// The observed-free-space grid.
  const FreeSpaceGrid& freeSpace() const { return free_; }
  const MapperCounters& counters() const { return counters_; }
  /// The keyframes that added points (id, stamp, pose), in order.
  const std::vector<MapSnapshot::Keyframe>& keyframes() const { return keyframes_; }
  /// Map point i's views that saw through it since its last return (forget_seen_through; 0
  /// without it): what a diagnostic asks of a point that stayed.
  int seeThroughCount(std::uint32_t i) const {
    return i < see_through_.size() ? see_through_[i].count : 0;
  }
  /// Returns from the free-space cell of `w` minus rays through it (hold_in_free_space; 0
  /// without it; mapper_hold.cpp).
  int holdBalance(const Eigen::Vector2d& w) const;
  const Pose2& pose() const { return pose_; }
  TrackingState trackingState() const { return state_; }
  int consecutiveRejections() const { return consecutive_rejections_; }
  const std::vector<LostEpisode>& lostEpisodes() const { return episodes_; }
  /// The odometry noise model: the prior alphas, or their running estimate.
  const OdometryNoiseEstimator& odometryNoise() const { return noise_; }
  /// Carries another run's estimate over (a map rebuilt by the batch pass tracks on with the
  /// front end's knowledge of the odometry).
  void setOdometryNoise(const OdometryNoiseEstimator& noise) { noise_ = noise; }
  /// Covariance (map frame x, y, yaw) of the current pose: the base window's error plus what the
  /// motion model accumulated since the last registered scan; large while lost.
  Eigen::Matrix3d poseCovariance() const;
  /// The estimated pose of every scan processed since the last reset, in order (including
  /// rejected and too-few-points scans, at their prior). Loop closures may revise past entries.
  const std::vector<Pose2>& trajectory() const { return trajectory_; }
  /// Forgets all but the newest `keep` trajectory entries, for long runs whose trajectory is only
  /// a record (localization: a loaded map, or localization_only). Returns how many entries were
  /// dropped.
  std::size_t trimTrajectory(std::size_t keep);
  /// Scan k's points as they were inserted (one ScanPoints per laser): rewindTo's source.
  using ScanPartsOf = std::function<std::vector<ScanPoints>(std::size_t)>;
  /// Takes the scans from trajectory entry `first` on back out, as if they had never been
  /// processed (mapper_rewind.cpp): their map points, keyframes, trajectory entries and their
  /// rays in the free-space grid (cast again backwards from `parts_of(k)` at the pose they were
  /// inserted at; asked only for the scans that were inserted). The caller then processes them
  /// again, e.g. processScanAt at corrected poses, and the map holds what inserting every scan
  /// in order would give: no scan before `first` lost a point to a later one (the eps_D rule
  /// keeps the older point). The free-space counts are exact below their 255 cap; a capped cell
  /// stays capped. Refused (false, nothing changes) with forget_seen_through (a forgotten point
  /// cannot come back), with hold_in_free_space (a held point's fate depends on the scans after
  /// it) and after trimTrajectory (entries no longer match keyframes). Counters
  /// keep counting: they count processing calls. The tracking state is the caller's (setPose).
  /// From 0 on a map of this run alone (no loaded map under it) the map is simply cleared.
  bool rewindTo(std::size_t first, const ScanPartsOf& parts_of);
  void setLocalizationOnly(bool on) { config_.localization_only = on; }

  /// The whole map state (points, keyframes, free space, parameters) as plain data.
  MapSnapshot snapshot() const;
  /// Replaces the map with a snapshot (validated first; throws std::invalid_argument and leaves
  /// the map untouched when it is inconsistent). The pose tracking restarts.
  void loadSnapshot(const MapSnapshot& snapshot);
  /// Forgets map and trajectory.
  void reset();
  /// Restarts pose tracking at `pose` (e.g. for localization in a loaded map). `odometry` is the
  /// odometry reading at that moment, if known: the next scan's prior then includes the motion
  /// since (without it the next scan is placed at `pose` itself, and anything the robot moved in
  /// between becomes an error of the whole map).
  void setPose(const Pose2& pose, const std::optional<Pose2>& odometry = std::nullopt);
  /// The robot may be anywhere (kidnapped, started at an unknown place): the pose is declared
  /// lost and the next scans are not registered around their prior; each is searched for over
  /// the whole map at every heading, or, with a `hint`, within `radius` (m) of it and `yaw`
  /// (rad, >= pi: any heading) of its heading, until a verified result (relocalizer.hpp) is then
  /// confirmed by the next relocalize_confirm scans (state tracking), as after a lost episode.
  /// Returns "" when the search is set up, else why not (nothing changes then): no map to search,
  /// or a hint that is not finite or whose radius / yaw is not > 0.
  std::string requestRelocalization(const std::optional<Pose2>& hint = std::nullopt,
                                    double radius = 3.0, double yaw = M_PI);

  std::size_t memoryBytes() const;
  /// For a map from now on only read (map(), freeSpace(), keyframes, snapshot()): frees the
  /// nearest-point field and the relocalizer's pyramid, which only the matching reads (the
  /// offline tool frees them, when its map has them, before it takes the map file's snapshot;
  /// its rebuilt map has none: NearestPointFieldConfig::with_nearest). A scan processed afterwards
  /// throws std::logic_error (it would be matched against nothing); reset() and loadSnapshot() make
  /// the map take scans again.
  void releaseField();

  /// Information (robot frame x, y, yaw) of a registration: ICP's J^T J scaled by
  /// info_effective_points and the residual, with the info_floor_* model-error floor. Weak along
  /// a corridor. Used for the pose graphs (the online back end and batch_loop_closure.hpp;
  /// mapper_information.cpp).
  Eigen::Matrix3d registrationInformation(const IcpResult<2>& icp) const;

 private:
  /// Steps 2-5 of the loop on points already in the base frame (both entry points end here).
  /// With `known_pose`, steps 1-4 are skipped and the scan is inserted there.
  ScanUpdate registerPoints(std::vector<ScanPoints> parts, double stamp,
                            const std::optional<Pose2>& odometry,
                            const std::optional<Pose2>& known_pose = std::nullopt,
                            bool insert_known = true);
  /// Step 1: the prior of this scan (the odometry increment, else constant velocity); sets
  /// `increment` when the odometry gave one.
  Pose2 priorFor(const std::optional<Pose2>& odom, std::optional<Pose2>& increment) const;
  /// Steps 2-4 in every tracking state: registration around the prior, the lost rule, the
  /// relocalization search while lost, and the state's bookkeeping. Returns whether the scan
  /// may be inserted (only while tracking).
  bool trackScan(const std::vector<Eigen::Vector2d>& points, const std::vector<ScanPoints>& parts,
                 double stamp, const std::optional<Pose2>& increment, ScanUpdate& up,
                 std::vector<Eigen::Vector2d>& icp_pts);
  /// A registered scan at `result`: re-anchoring, the noise estimate, the relocalization's
  /// confirmations and recovery. Returns whether the scan may be inserted.
  bool acceptRegistration(const Pose2& result, bool relocalized, bool reanchored_while_lost,
                          const std::optional<Pose2>& increment, std::size_t scan_index,
                          double stamp, ScanUpdate& up);
  /// A rejected scan: the rejection run and a relocalization that was not confirmed.
  void rejectScan(std::size_t scan_index, double stamp, ScanUpdate& up);
  /// Opens a lost episode at this scan.
  void declareLost(std::size_t scan_index, double stamp, ScanUpdate& up);
  /// The open episode's scans: from its first rejection up to this scan, or up to the one
  /// before when this scan recovered.
  void countEpisodeScans(std::size_t scan_index, const ScanUpdate& up);
  /// Adds the motion model's covariance of one step (odometry increment, or none) to `cov`
  /// (map frame), moved along from `from`.
  void propagateCovariance(Eigen::Matrix3d& cov, const Pose2& from,
                           const std::optional<Pose2>& increment) const;
  /// The window of covariance `cov`, unclamped.
  SearchWindow windowOf(const Eigen::Matrix3d& cov) const;
  /// A relocalization search for the scan at `prior`; on a verified result sets `result`.
  bool relocalizeScan(const std::vector<Eigen::Vector2d>& points,
                      const std::vector<ScanPoints>& parts, const Pose2& prior,
                      const SearchWindow& raw_window, ScanUpdate& up,
                      std::vector<Eigen::Vector2d>& icp_pts, Pose2& result);
  /// The verification of a relocalization hypothesis at `candidate`: registration in `window`
  /// with the stricter test, the free-space and view checks. nullptr when it passed, else why
  /// not.
  const char* verifyAt(const std::vector<Eigen::Vector2d>& points,
                       const std::vector<ScanPoints>& parts, const Pose2& candidate,
                       const SearchWindow& window, ScanUpdate& up,
                       std::vector<Eigen::Vector2d>& icp_pts, Pose2& result);
  /// The look-alike hypotheses kept by a search, each moved by `increment` and verified on
  /// this scan (mapper_hypotheses.cpp). True when one is the answer (`result`, `icp_pts`, the
  /// registration in `up`); its tracked scans are then its confirmations.
  bool trackHypotheses(const std::vector<Eigen::Vector2d>& points,
                       const std::vector<ScanPoints>& parts, const std::optional<Pose2>& increment,
                       ScanUpdate& up, std::vector<Eigen::Vector2d>& icp_pts, Pose2& result);
  /// The relocalizer's pyramids of the current map, built when missing (relocalizeScan).
  void ensurePyramid();
  /// Whether the scan, at `pose`, sees through at most relocalize_max_see_through of the map.
  bool viewConsistent(const std::vector<ScanPoints>& parts, const Pose2& pose) const;
  /// Share of `points` (base frame) that land, at `pose`, in observed free space farther than
  /// the field's radius from every map point.
  double freeSpaceConflict(const std::vector<Eigen::Vector2d>& points, const Pose2& pose) const;
  bool plainLoop() const { return config_.init == MapperConfig::Init::kNone; }
  /// Back to tracking with no accumulated uncertainty (reset, setPose, loadSnapshot); an open
  /// lost episode is dropped.
  void resetTracking();
  /// Correlative search in `window`, then ICP and the acceptance test.
  bool registerAt(const std::vector<Eigen::Vector2d>& points, const Pose2& prior,
                  const SearchWindow& window, ScanUpdate& up, std::vector<Eigen::Vector2d>& icp_pts,
                  Pose2& result, double min_inlier_ratio, double max_rms);
  /// `result` with its translation along the match's weakest direction blended towards
  /// `reference` (config_.degenerate_prior); `result` itself when the match is not degenerate.
  Pose2 blendDegenerate(const Pose2& result, const Pose2& reference, const IcpResult<2>& icp) const;
  void insertScan(const Pose2& pose, const std::vector<ScanPoints>& parts, double stamp,
                  std::uint32_t keyframe, ScanUpdate& update);
  /// The rays insertScan cast for `parts` at `pose`, the other way (mapper_rewind.cpp).
  void uncastScan(const Pose2& pose, const std::vector<ScanPoints>& parts);
  /// The free-space rays' ends of one laser's points at `pose` (map frame): every point, then
  /// the no-return ends; insertScan casts them, uncastScan takes them back.
  static std::vector<Eigen::Vector2d> rayEnds(const Pose2& pose, const ScanPoints& sp);
  /// Counts the map points this scan sees through and removes those seen through
  /// forget_after times (mapper_forget.cpp); returns how many went.
  int forgetSeenThrough(const Pose2& pose, const std::vector<ScanPoints>& parts);
  /// Counts this scan's rays per free-space cell (hold_in_free_space; mapper_hold.cpp): +1 for
  /// a return from it, -1 for each ray through it. `ends` are rayEnds of each of `parts` at
  /// `pose`, whose first points.size() are the returns.
  void countReturns(const Pose2& pose, const std::vector<ScanPoints>& parts,
                    const std::vector<std::vector<Eigen::Vector2d>>& ends);
  /// A new point at `w` waits: its cell was seen free, and more rays passed through it than
  /// returned from it.
  bool heldBack(const Eigen::Vector2d& w) const;
  /// Rebuilds the map and its lookups without the points marked in `remove`.
  void removePoints(const std::vector<bool>& remove);

  MapperConfig config_;
  SparsePointMap2 map_;
  /// Per map point: views that saw through it lately, and where the last such view was from.
  struct SeeThrough {
    std::uint8_t count = 0;
    Eigen::Vector2f from = Eigen::Vector2f(NAN, NAN);
  };
  std::vector<SeeThrough> see_through_;
  NearestPointField field_;
  bool field_released_ = false;  ///< releaseField() was called: no scan until reset()
  FreeSpaceGrid free_;
  /// Per free-space cell: returns minus rays through, bounded (only with hold_in_free_space).
  TiledGrid<std::int16_t> hold_balance_;
  std::vector<MapSnapshot::Keyframe> keyframes_;
  std::vector<Pose2> trajectory_;
  std::vector<bool> cast_;  ///< per trajectory entry: it was inserted (its rays cast)
  bool trimmed_ = false;    ///< trimTrajectory dropped entries since the last reset / load
  MapperCounters counters_;

  bool initialized_ = false;  ///< a first pose exists (tracking state, not two-phase init)
  Pose2 pose_;
  Pose2 last_delta_;  ///< last motion, for the constant-velocity prior
  std::optional<Pose2> last_odometry_;
  std::uint32_t next_keyframe_ = 0;

  // Tracking state (see TrackingState).
  OdometryNoiseEstimator noise_;
  Eigen::Matrix3d cov_ = Eigen::Matrix3d::Zero();  ///< accumulated since the last registration
  TrackingState state_ = TrackingState::kTracking;
  int consecutive_rejections_ = 0;
  int confirmations_ = 0;
  /// A requestRelocalization() not yet answered by a relocalization: its window (none: the
  /// whole map).
  struct RequestedSearch {
    std::optional<RelocalizationWindow> window;
  };
  std::optional<RequestedSearch> requested_;
  /// A request answered by a relocalization not yet confirmed: when the next scans do not
  /// confirm it, the request holds again (the robot may still be anywhere, so the next search
  /// is the requested one, not a local one around the refuted answer).
  std::optional<RequestedSearch> unconfirmed_request_;
  int lost_scans_in_episode_ = 0;
  /// Look-alike places a search verified alike, tracked over the next scans (trackHypotheses).
  struct Hypothesis {
    Pose2 pose;              ///< its registered pose at the last scan
    double log_score = 0.0;  ///< log of the product of its refined scores over the scans so far
    int scans = 0;           ///< scans tracked after the search's
  };
  std::vector<Hypothesis> hypotheses_;
  /// The decided hypothesis' tracked scans: the confirmations its relocalization starts with.
  int pending_confirmations_ = 0;
  std::size_t first_rejected_scan_ = 0;
  double first_rejected_stamp_ = 0.0;
  std::vector<LostEpisode> episodes_;
  /// Built once per map: at the first search of a lost episode (the map does not change while
  /// lost) when mapping, at loadSnapshot in localization mode (where the map never changes).
  ScorePyramid pyramid_;
};

}  // namespace sparse_nav::core
