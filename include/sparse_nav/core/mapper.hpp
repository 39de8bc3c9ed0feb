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

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/correlative_matcher.hpp"
#include "sparse_nav/core/free_space_grid.hpp"
#include "sparse_nav/core/icp.hpp"
#include "sparse_nav/core/laser_scan.hpp"
#include "sparse_nav/core/map_snapshot.hpp"
#include "sparse_nav/core/nearest_point_field.hpp"
#include "sparse_nav/core/pose2.hpp"
#include "sparse_nav/core/scan_points.hpp"
#include "sparse_nav/core/sparse_point_map.hpp"

namespace sparse_nav::core {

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

  double icp_subsample = 0.08;    ///< voxel edge for the ICP source points (m)
  double search_subsample = 0.2;  ///< voxel edge for the correlative search points (m)
  double normal_radius = 0.3;     ///< neighbourhood for scan normals (m)

  // Search window: the n-sigma envelope of the odometry increment under the odometry motion
  // model of Thrun, Burgard & Fox, "Probabilistic Robotics" 5.4 (rot1, trans, rot2 with noise
  // alphas), plus a base for the error already in the pose; a fixed window without odometry.
  double odom_alpha1 = 0.05;  ///< rotation noise per radian of rotation
  double odom_alpha2 = 0.03;  ///< rotation noise per metre of translation (rad/m)
  double odom_alpha3 = 0.05;  ///< translation noise per metre of translation
  double odom_alpha4 = 0.01;  ///< translation noise per radian of rotation (m/rad)
  double window_sigmas = 3.0;
  double window_xy_base = 0.1;
  double window_yaw_base = 0.035;  ///< 2 deg
  double window_xy_max = 0.8;
  double window_yaw_max = 0.6;
  double window_xy_no_odometry = 0.3;
  double window_yaw_no_odometry = 0.25;

  // Acceptance.
  double min_inlier_ratio = 0.3;
  double max_rms_residual = 0.1;
  double max_correction_xy = 0.3;
  double max_correction_yaw = 0.1;

  /// Returns an empty string when valid, else a message naming the bad field.
  std::string validate() const;
};

struct ScanUpdate {
  enum class Status { kFirst, kRegistered, kRejected, kTooFewPoints };
  Status status = Status::kFirst;
  Pose2 prior;
  Pose2 pose;  ///< estimated robot base pose in the map frame
  double search_score = 0.0;
  IcpResult<2> icp;
  int inserted = 0;  ///< points added to the map
  int valid_points = 0;
  ScanFilterStats filter;
};

const char* toString(ScanUpdate::Status s);

struct MapperCounters {
  std::size_t scans = 0, registered = 0, rejected = 0, too_few_points = 0;
  ScanFilterStats filter;
};

class Mapper {
 public:
  explicit Mapper(const MapperConfig& config);  ///< throws std::invalid_argument when invalid
  Mapper(const Mapper&) = delete;
  Mapper& operator=(const Mapper&) = delete;

  /// Registers one scan. `odometry` is the robot's odometry pose at the scan time, if any.
  ScanUpdate processScan(const LaserScan& scan, const std::optional<Pose2>& odometry);

  const MapperConfig& config() const { return config_; }
  const SparsePointMap2& map() const { return map_; }
  const FreeSpaceGrid& freeSpace() const { return free_; }
  const MapperCounters& counters() const { return counters_; }
  const Pose2& pose() const { return pose_; }
  /// The estimated pose of every scan processed since the last reset, in order (including
  /// rejected and too-few-points scans, at their prior). Loop closures may revise past entries.
  const std::vector<Pose2>& trajectory() const { return trajectory_; }
  void setLocalizationOnly(bool on) { config_.localization_only = on; }

  /// The whole map state (points, keyframes, free space, parameters) as plain data.
  MapSnapshot snapshot() const;
  /// Replaces the map with a snapshot (validated first; throws std::invalid_argument and leaves
  /// the map untouched when it is inconsistent). The pose tracking restarts.
  void loadSnapshot(const MapSnapshot& snapshot);
  /// Forgets map and trajectory.
  void reset();
  /// Restarts pose tracking at `pose` (e.g. for localization in a loaded map).
  void setPose(const Pose2& pose);

  std::size_t memoryBytes() const;

 private:
  SearchWindow windowFor(const std::optional<Pose2>& odometry_increment) const;
  void insertScan(const Pose2& pose, const ScanPoints& scan, double stamp, std::uint32_t keyframe,
                  ScanUpdate& update);

  MapperConfig config_;
  SparsePointMap2 map_;
  NearestPointField field_;
  FreeSpaceGrid free_;
  std::vector<MapSnapshot::Keyframe> keyframes_;
  std::vector<Pose2> trajectory_;
  MapperCounters counters_;

  bool initialized_ = false;  ///< a first pose exists (tracking state, not two-phase init)
  Pose2 pose_;
  Pose2 last_delta_;  ///< last motion, for the constant-velocity prior
  std::optional<Pose2> last_odometry_;
  std::uint32_t next_keyframe_ = 0;
};

}  // namespace sparse_nav::core
