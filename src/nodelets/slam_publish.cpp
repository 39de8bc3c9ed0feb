// The Slam nodelet's outputs: pose and tf, the trajectory, and the map timer (map_points, map,
// ~stats) (slam_nodelet.hpp, slam.cpp).
#include "slam_nodelet.hpp"

namespace sparse_nav {

namespace conv = ros_conversions;

void SlamNodelet::publishPose(const ros::Time& stamp, const core::ScanUpdate& update) {
  geometry_msgs::PoseWithCovarianceStamped::Ptr msg(new geometry_msgs::PoseWithCovarianceStamped);
  msg->header.stamp = stamp;
  msg->header.frame_id = params_.map_frame;
  msg->pose.pose = conv::toPoseMsg(update.pose);
  // Covariance (x, y, yaw): from the ICP J^T J (scaled to info_effective_points independent
  // points, as the pose graph does) when registered; a loose 1 m / 0.5 rad otherwise.
  const core::MapperConfig& config = params_.mapper;
  Eigen::Matrix3d cov = Eigen::Vector3d(1.0, 1.0, 0.25).asDiagonal();
  if (update.status == core::ScanUpdate::Status::kRegistered && update.icp.inliers > 0) {
    const double sigma = std::max(update.icp.rms_residual, config.info_sigma_min);
    const double scale =
        std::min(1.0, config.info_effective_points / static_cast<double>(update.icp.inliers));
    const Eigen::Matrix3d info =
        update.icp.hessian * scale / (sigma * sigma) + Eigen::Matrix3d::Identity() * 1e-6;
    const Eigen::Matrix3d c = info.inverse();
    if (c.allFinite()) cov = c;
  } else if (update.status == core::ScanUpdate::Status::kFirst) {
    cov.setZero();
  } else {
    // Rejected: the motion model's uncertainty since the last registered scan; while lost at
    // least the loose 1 m / 0.5 rad.
    cov = update.dead_reckoning_covariance;
    if (update.tracking == core::TrackingState::kLost)
      cov = cov.cwiseMax(Eigen::Matrix3d(Eigen::Vector3d(1.0, 1.0, 0.25).asDiagonal()));
  }
  if (update.tracking == core::TrackingState::kRelocalizing) {
    // A relocalization not yet confirmed by the following scans: at least 0.3 m / 0.1 rad.
    cov = cov.cwiseMax(Eigen::Matrix3d(Eigen::Vector3d(0.09, 0.09, 0.01).asDiagonal()));
  }
  // Tracking state in the log (issue 12): lost / recovered, throttled.
  if (update.became_lost || update.tracking == core::TrackingState::kLost)
    NODELET_WARN_THROTTLE(5.0,
                          "Slam: lost: scans rejected, not mapping, relocalizing (pose "
                          "sigma %.2f m)",
                          std::sqrt(std::max(cov(0, 0), cov(1, 1))));
  if (update.relocalized)
    NODELET_INFO_THROTTLE(1.0, "Slam: relocalized at (%.2f, %.2f, %.2f), confirming", update.pose.x,
                          update.pose.y, update.pose.yaw);
  if (update.recovered)
    NODELET_INFO_THROTTLE(1.0, "Slam: recovered at (%.2f, %.2f, %.2f), mapping again",
                          update.pose.x, update.pose.y, update.pose.yaw);
  const int idx[3] = {0, 1, 5};  // x, y, yaw in the 6 x 6 row-major covariance
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) msg->pose.covariance[idx[r] * 6 + idx[c]] = cov(r, c);
  pose_pub_.publish(msg);
}

void SlamNodelet::publishTrajectory() {
  std::vector<core::Pose2> trajectory;
  std::vector<ros::Time> stamps;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (trajectory_version_ == published_trajectory_version_) return;
    // Only the poses the Path shows are copied (a mapping run's trajectory grows for ever).
    const std::vector<core::Pose2>& all = mapper_->trajectory();
    const std::size_t n = std::min(all.size(), stamps_.size());
    for (const std::size_t i :
         core::decimatedIndices(n, static_cast<std::size_t>(params_.trajectory_max_poses))) {
      trajectory.push_back(all[i]);
      stamps.push_back(stamps_[i]);
    }
    published_trajectory_version_ = trajectory_version_;
  }
  nav_msgs::Path::Ptr path(new nav_msgs::Path);
  path->header.frame_id = params_.map_frame;
  path->header.stamp = stamps.empty() ? ros::Time::now() : stamps.back();
  path->poses.resize(trajectory.size());  // one stamp per pose, copied together above
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    path->poses[i].header.frame_id = params_.map_frame;
    path->poses[i].header.stamp = stamps[i];
    path->poses[i].pose = conv::toPoseMsg(trajectory[i]);
  }
  trajectory_pub_.publish(path);
}

void SlamNodelet::mapTimerCallback(const ros::WallTimerEvent&) {
  publishTrajectory();
  // Copy under the lock, convert and render outside it.
  std::optional<core::SparsePointMap2> map;
  std::optional<core::FreeSpaceGrid> free;
  std_msgs::Float64MultiArray::Ptr stats(new std_msgs::Float64MultiArray);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stats->data = {static_cast<double>(timed_scans_),
                   timed_scans_ > 0 ? scan_ms_sum_ / static_cast<double>(timed_scans_) : 0.0,
                   scan_ms_max_,
                   static_cast<double>(mapper_->trajectory().size()),
                   static_cast<double>(mapper_->map().size()),
                   ros::Time::now().toSec()};
    timed_scans_ = 0;
    scan_ms_sum_ = scan_ms_max_ = 0.0;
    if (map_version_ != published_version_) {
      map.emplace(mapper_->map());
      free.emplace(mapper_->freeSpace());
      published_version_ = map_version_;
    }
  }
  const ros::Time now = ros::Time::now();
  stats_pub_.publish(stats);

  if (!map) return;

  sensor_msgs::PointCloud2::Ptr cloud(new sensor_msgs::PointCloud2);
  cloud->header.frame_id = params_.map_frame;
  cloud->header.stamp = now;
  std::vector<Eigen::Vector2d> positions;
  positions.reserve(map->size());
  for (const auto& p : map->points()) positions.push_back(p.position);
  conv::toPointCloud2(positions, *cloud);
  map_points_pub_.publish(cloud);

  try {
    const core::OccupancyGridData grid = core::renderOccupancy(*map, *free, params_.map_resolution);
    nav_msgs::OccupancyGrid::Ptr msg(new nav_msgs::OccupancyGrid);
    msg->header.frame_id = params_.map_frame;
    msg->header.stamp = now;
    msg->info.map_load_time = now;
    conv::toOccupancyGridMsg(grid, *msg);
    map_pub_.publish(msg);
  } catch (const std::invalid_argument& e) {
    NODELET_WARN_THROTTLE(30.0, "Slam: occupancy grid not rendered: %s", e.what());
  }
}

void SlamNodelet::diagnosticTimerCallback(const ros::WallTimerEvent&) {
  diagnostics_->force_update();
}

void SlamNodelet::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  core::HealthReport report;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    core::SlamHealthContext c;
    c.mapping = params_.mode == SlamParams::Mode::kMapping;
    c.waiting_for_map = !c.mapping && !have_map_;
    c.tracking = mapper_->trackingState();
    c.counters = mapper_->counters();
    c.time_jumps = time_jumps_;
    c.map_points = mapper_->map().size();
    c.callback_exceptions = guard_.caught();
    report = health_.assess(ros::Time::now().toSec(), c);
  }
  status.summary(static_cast<unsigned char>(report.level), report.summary);
  for (const auto& [key, value] : report.values) status.add(key, value);
}

}  // namespace sparse_nav
