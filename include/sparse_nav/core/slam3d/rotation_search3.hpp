#pragma once
// Coarse rotation search for 3D registration: a correlative scan matcher (Olson 2009, as the 2D
// correlative_matcher.hpp) over rotations only. A hand-held or head-mounted 3D lidar turns by
// up to 30 degrees between two scans at 2 Hz and changes its turn rate as fast, so neither a
// constant-velocity nor a zero-velocity prior is within ICP's basin of convergence (a few
// degrees at 20 m range). Translation errors are small in comparison (< 0.7 m), so the search
// is over a grid of rotation perturbations about the sensor, each scored by how many scan
// points land in map-occupied voxels; ICP then starts from the best one.
//
// The map side is a hash set of voxels (edge `voxel`) holding a map point, each also marking
// its 26 neighbours at a lower score, so that a translation error below a voxel still scores.

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include <tsl/robin_map.h>

namespace sparse_nav::core {

struct RotationSearch3Config {
  double voxel = 0.5;            ///< occupancy voxel (m)
  double max_angle_deg = 45;     ///< search radius around each base rotation (deg)
  double step_deg = 10;          ///< first grid step (deg); then a grid of step/3 around the best
  double max_range = 12.0;       ///< only points this near score (far ones alias at coarse steps)
  std::size_t max_points = 250;  ///< scoring points (evenly strided)
  std::string validate() const;
};

class RotationSearch3 {
 public:
  /// Throws std::invalid_argument for an invalid config.
  explicit RotationSearch3(const RotationSearch3Config& config = RotationSearch3Config());

  /// Adds map points (map frame) to the occupancy.
  void addPoints(const std::vector<Eigen::Vector3d>& world);

  struct Result {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    /// The best pose found around each base, best first (pose is the first).
    std::vector<Eigen::Isometry3d> candidates;
    double score = 0.0;       ///< of the best pose, per scoring point (0..2)
    double base_score = 0.0;  ///< of the first base pose unperturbed
    std::size_t hypotheses = 0;
  };
  /// The best of the rotation perturbations R_base * dR (translation of the base kept) around
  /// each base pose, for `points` in the sensor frame.
  Result search(const std::vector<Eigen::Vector3d>& points,
                const std::vector<Eigen::Isometry3d>& bases) const;

  std::size_t voxels() const { return occupancy_.size(); }

 private:
  double score(const std::vector<Eigen::Vector3d>& points, const Eigen::Isometry3d& pose) const;
  std::uint64_t key(const Eigen::Vector3d& p) const;

  RotationSearch3Config config_;
  double inv_voxel_;
  struct MixHash {
    std::size_t operator()(std::uint64_t x) const;
  };
  tsl::robin_map<std::uint64_t, std::uint8_t, MixHash> occupancy_;  ///< 2 occupied, 1 beside
};

}  // namespace sparse_nav::core
