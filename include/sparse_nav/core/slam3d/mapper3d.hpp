#pragma once
// The poster's registration loop for 3D scans (6-DoF poses):
//   1. prior  = last pose * motion increment: the caller's odometry increment when it has one,
//      else constant velocity (the last registered increment repeated);
//   2. without odometry, a rotation search (rotation_search3.hpp) around the constant- and the
//      zero-velocity predictions picks the start for ICP;
//      then a coarse initialisation: point-to-plane ICP of a coarse voxel subsample against a
//      coarse sparse map (eps coarse_eps, i.e. the poster's eps_D = 2 m kind of map) with wide
//      correspondence gates, so that a prior that is off by a jerk of a hand-held sensor
//      (tens of degrees, half a metre) still converges;
//   3. the scan is voxel-subsampled (voxel_filter.hpp) and registered by point-to-plane ICP
//      (icp.hpp, alignIcp<3>) against the sparse surface map (surface_map3.hpp), normals from
//      map neighbours, Huber weights by default, starting from the coarse result;
//   4. the registered scan's points join the map by the exact eps_D rule.
// No loop closure: a front end, as the poster's 3D result.

#include <Eigen/Geometry>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/slam/icp.hpp"
#include "sparse_nav/core/slam3d/rotation_search3.hpp"
#include "sparse_nav/core/slam3d/surface_map3.hpp"

namespace sparse_nav::core {

struct Mapper3dConfig {
  SurfaceMap3Config map;
  /// Registration input: one point per voxel of this edge (m); 0 keeps every point. The map
  /// candidates are one point per voxel of min(voxel, eps_d), so that a coarse registration
  /// voxel does not thin the map below the eps_D spacing.
  double voxel = 0.5;
  /// Points nearer than min_range (the robot itself) or beyond max_range are ignored (m).
  double min_range = 1.0;
  double max_range = 100.0;
  /// At most this many registration points (evenly strided after the voxel filter); 0 = all.
  /// 3000 of the ~5500 voxels of a BALM scan give the same trajectory in half the ICP time.
  std::size_t max_icp_points = 3000;
  /// ICP; its gates are raised to at least eps_d (min) and 1.5 eps_d (max), since map points
  /// are up to eps_d apart along a surface.
  IcpConfig icp = defaultIcp();
  /// Rotation search when the caller gives no motion (off: ICP starts at the prediction).
  bool rotation_search = true;
  RotationSearch3Config search;
  /// Coarse stage: map spacing (m; 0 = no coarse stage), input voxel (m) and ICP (gates in m).
  double coarse_eps = 1.0;
  double coarse_voxel = 1.0;
  IcpConfig coarse_icp = defaultCoarseIcp();
  /// A registration with fewer inliers than this fraction of its points is rejected: the pose
  /// stays at the prior and the scan does not touch the map.
  double min_inlier_ratio = 0.6;
  /// A registration at least this good ends the search; a worse one tries the next start (the
  /// rotation search's best around the other prediction) and keeps the better.
  double good_inlier_ratio = 0.85;
  std::string validate() const;
  static IcpConfig defaultIcp();
  static IcpConfig defaultCoarseIcp();
  /// The ICP configuration used, with the gates raised as described above.
  IcpConfig effectiveIcp() const;
};

struct Scan3Result {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< scan frame -> map frame
  Eigen::Isometry3d prior = Eigen::Isometry3d::Identity();
  bool registered = false;  ///< false: the first scan, or ICP rejected (pose = prior)
  std::size_t input_points = 0, icp_points = 0, candidates = 0, added = 0;
  Eigen::Isometry3d coarse = Eigen::Isometry3d::Identity();  ///< after the coarse stage
  int coarse_iterations = 0;
  int starts_tried = 0;
  /// Time per stage (ms, wall): subsampling, rotation search, coarse ICP, fine ICP, insertion.
  double subsample_ms = 0.0, search_ms = 0.0, coarse_ms = 0.0, fine_ms = 0.0,
         insert_ms = 0.0;                        ///< ICP starts (rotation search candidates) tried
  double search_score = 0.0, prior_score = 0.0;  ///< rotation search, per point (0..2)
  double rms_residual = 0.0, inlier_ratio = 0.0;
  int iterations = 0;
};

class Mapper3d {
 public:
  /// Throws std::invalid_argument when the config is invalid.
  explicit Mapper3d(const Mapper3dConfig& config = Mapper3dConfig());
  Mapper3d(const Mapper3d&) = delete;
  Mapper3d& operator=(const Mapper3d&) = delete;

  /// Registers one scan (points in the scan frame). `motion`: the increment from the previous
  /// scan's pose to this one, in the previous scan's frame (odometry); nullopt = constant
  /// velocity. Non-finite points are ignored.
  Scan3Result addScan(const std::vector<Eigen::Vector3d>& points,
                      const std::optional<Eigen::Isometry3d>& motion = std::nullopt);

  const Mapper3dConfig& config() const { return config_; }
  const SurfaceMap3& map() const { return map_; }
  const std::vector<Eigen::Isometry3d>& trajectory() const { return trajectory_; }

 private:
  /// Coarse then fine ICP from start; r.coarse gets the coarse result.
  IcpResult<3> refine(const Eigen::Isometry3d& start,
                      const std::vector<Eigen::Vector3d>& coarse_source,
                      const std::vector<Eigen::Vector3d>& source, Scan3Result& r) const;
  void insertScan(const std::vector<Eigen::Vector3d>& candidates,
                  const std::vector<Eigen::Vector3d>& coarse_source, Scan3Result& r);

  Mapper3dConfig config_;
  IcpConfig icp_;
  SurfaceMap3 map_;
  std::optional<SurfaceMap3> coarse_;  ///< none without a coarse stage
  RotationSearch3 search_;
  std::vector<Eigen::Isometry3d> trajectory_;
  Eigen::Isometry3d velocity_ = Eigen::Isometry3d::Identity();
};

}  // namespace sparse_nav::core
