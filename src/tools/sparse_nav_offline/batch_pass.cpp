#include "batch_pass.hpp"

#include <chrono>
#include <limits>

#include "sparse_nav/core/scan_points.hpp"

namespace sparse_nav::offline {

void BatchPass::record(const core::LaserScan& scan, const core::ScanUpdate& up,
                       const std::optional<core::Pose2>& odometry, const core::Mapper& mapper) {
  // The points as the front end's ICP uses them (subsampled), normals from the full scan.
  const core::MapperConfig& config = mapper.config();
  const core::ScanPoints sp = core::scanToPoints(scan, config.scan);
  std::vector<Eigen::Vector2d> normals;
  core::estimateScanNormals(sp.points, sp.sensor_origin, config.normal_radius, 6, normals);
  core::BatchScan b;
  b.pose = up.pose;
  b.registered = up.status == core::ScanUpdate::Status::kRegistered ||
                 up.status == core::ScanUpdate::Status::kFirst;
  if (up.status == core::ScanUpdate::Status::kRegistered)
    b.information = mapper.registrationInformation(up.icp);
  b.odometry = odometry;
  for (const int i : core::voxelSubsample(sp.points, config.icp_subsample)) {
    b.points.push_back(sp.points[static_cast<std::size_t>(i)]);
    b.normals.push_back(normals[static_cast<std::size_t>(i)]);
  }
  batch_scans_.push_back(std::move(b));
  scans_.push_back(scan);
}

BatchPassResult BatchPass::run(const core::MapperConfig& config,
                               const core::OdometryNoiseAlphas* noise) const {
  using Clock = std::chrono::steady_clock;
  BatchPassResult b;
  core::BatchLoopClosureConfig batch_config = config_;
  if (noise) {
    batch_config.odom_alpha1 = noise->alpha1;
    batch_config.odom_alpha2 = noise->alpha2;
    batch_config.odom_alpha3 = noise->alpha3;
    batch_config.odom_alpha4 = noise->alpha4;
  }
  const auto t0 = Clock::now();
  b.result = core::closeLoopsBatch(batch_scans_, batch_config);
  const auto t1 = Clock::now();
  b.map = std::make_unique<core::Mapper>(config);
  // The extent is known: size the lookup once (no regrowth, no old and new copy at once).
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (std::size_t k = 0; k < batch_scans_.size(); ++k)
    for (const Eigen::Vector2d& p : batch_scans_[k].points) {
      if (!batch_scans_[k].registered) break;
      const Eigen::Vector2d w = b.result.poses[k].transform(p);
      lo = lo.cwiseMin(w);
      hi = hi.cwiseMax(w);
    }
  b.map->reserveExtent(lo, hi);
  // Scans the front end rejected keep their (corrected) pose but stay out of the map, as they
  // did in the front end's.
  for (std::size_t k = 0; k < scans_.size(); ++k)
    b.map->processScanAt(scans_[k], b.result.poses[k], batch_scans_[k].registered);
  b.ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  b.rebuild_ms = std::chrono::duration<double, std::milli>(Clock::now() - t1).count();
  return b;
}

}  // namespace sparse_nav::offline
