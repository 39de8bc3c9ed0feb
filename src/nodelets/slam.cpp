// sparse_nav/Slam: the sparse point map SLAM (core::Mapper) behind ROS interfaces.
//
//   subscribes  points      (sensor_msgs/PointCloud2 in base_frame, from LaserBridge)
//   publishes   tf map_frame -> odom_frame (REP-105; map_frame -> base_frame when
//               use_odometry is false), pose (geometry_msgs/PoseWithCovarianceStamped),
//               trajectory (nav_msgs/Path), map_points (sensor_msgs/PointCloud2, latched) and
//               map (nav_msgs/OccupancyGrid, latched); the last three from a wall timer every
//               map_publish_period s, and map_points / map only when the map changed.
//   services    ~reset (std_srvs/Trigger): forget map and trajectory.
//   parameters  see config/slam.yaml (frames, timing, and every core::MapperConfig field).
//
// Threads: points arrive on the nodelet's single-threaded queue; the map timer and the reset
// service run on the multi-threaded queue, so that rendering a big map never delays a scan.
// Shared state is guarded by mutex_ (see the members). The timer copies the map under the
// lock and renders outside it.
//
// Points -> core::LaserScan: Mapper::processScan takes a LaserScan and this slice keeps the core
// unchanged, so each base-frame point becomes a beam of a synthetic scan centred on the base
// origin (laser_in_base = identity, range_max = inf so no point is dropped here): its angle is
// rounded to a fine bin (kBinIncrement, <= 1 mm displacement within 10 m), empty bins are NaN.
// Consequences, to be removed by a core entry point that takes points: the mapper's filter
// counters count the empty bins as NaN (LaserBridge counts the real readings), free space is
// ray-cast from the base origin rather than the laser, and no-return beams clear nothing.

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>
#include <tf2/exceptions.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>
#include <pluginlib/class_list_macros.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sparse_nav/core/mapper.hpp"
#include "sparse_nav/core/occupancy_render.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/params.hpp"

namespace sparse_nav {

namespace conv = ros_conversions;

namespace {

constexpr double kBinIncrement = 2.0 * M_PI / 32768.0;

/// Base-frame points as a scan seen from the base origin (see the file comment).
core::LaserScan pointsToScan(const std::vector<Eigen::Vector2d>& points, double stamp) {
  core::LaserScan scan;
  scan.stamp = stamp;
  scan.range_min = 0.0;
  scan.range_max = std::numeric_limits<double>::infinity();
  scan.angle_increment = kBinIncrement;
  if (points.empty()) return scan;
  std::vector<double> angles(points.size());
  double lo = M_PI, hi = -M_PI;
  for (std::size_t i = 0; i < points.size(); ++i) {
    angles[i] = std::atan2(points[i].y(), points[i].x());
    lo = std::min(lo, angles[i]);
    hi = std::max(hi, angles[i]);
  }
  scan.angle_min = lo;
  const auto bins = static_cast<std::size_t>(std::lround((hi - lo) / kBinIncrement)) + 1;
  scan.ranges.assign(bins, std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto b = static_cast<std::size_t>(std::lround((angles[i] - lo) / kBinIncrement));
    const float r = static_cast<float>(points[i].norm());
    float& slot = scan.ranges[std::min(b, bins - 1)];
    if (!(slot <= r)) slot = r;  // two points in one bin: keep the nearer (NaN compares false)
  }
  return scan;
}

}  // namespace

class SlamNodelet : public nodelet::Nodelet {
 public:
  SlamNodelet() = default;

 private:
  void onInit() override;
  void pointsCallback(const sensor_msgs::PointCloud2::ConstPtr& msg);
  void mapTimerCallback(const ros::WallTimerEvent& event);
  bool resetService(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  std::string loadParameters();
  void publishPose(const ros::Time& stamp, const core::ScanUpdate& update);

  // Parameters: written in onInit only, read-only afterwards.
  std::string map_frame_ = "map";
  std::string odom_frame_ = "odom";
  std::string base_frame_ = "base_link";
  bool use_odometry_ = true;
  double map_publish_period_ = 1.0;
  double map_resolution_ = 0.05;
  double tf_timeout_ = 0.1;
  double transform_tolerance_ = 0.1;
  double time_jump_tolerance_ = 1.0;
  core::MapperConfig config_;

  // mutex_ guards everything below: the mapper, the per-scan stamps of its trajectory, the
  // map version counters and the last stamp seen (time-jump detection).
  std::mutex mutex_;
  std::unique_ptr<core::Mapper> mapper_;
  std::vector<ros::Time> stamps_;        ///< one per mapper trajectory entry
  std::uint64_t map_version_ = 0;        ///< bumped on every insertion and reset
  std::uint64_t published_version_ = 0;  ///< map_version_ last published (0: nothing yet)
  std::uint64_t trajectory_version_ = 0, published_trajectory_version_ = 0;
  ros::Time last_stamp_;
  // Counters of skipped clouds (under mutex_ as well, they are reported by the timer).
  std::size_t clouds_ = 0, bad_clouds_ = 0, no_odometry_ = 0, time_jumps_ = 0;

  // The ROS handles come last so they are destroyed first: no callback can then run against a
  // destroyed mutex_ or mapper_ while the nodelet unloads.
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_broadcaster_;
  ros::Subscriber points_sub_;
  ros::Publisher pose_pub_, trajectory_pub_, map_points_pub_, map_pub_;
  ros::ServiceServer reset_srv_;
  ros::WallTimer map_timer_;
};

std::string SlamNodelet::loadParameters() {
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  for (const std::string& error : {
           ros_params::get(pnh, "map_frame", map_frame_),
           ros_params::get(pnh, "odom_frame", odom_frame_),
           ros_params::get(pnh, "base_frame", base_frame_),
           ros_params::get(pnh, "use_odometry", use_odometry_),
           ros_params::get(pnh, "map_publish_period", map_publish_period_),
           ros_params::get(pnh, "map_resolution", map_resolution_),
           ros_params::get(pnh, "tf_timeout", tf_timeout_),
           ros_params::get(pnh, "transform_tolerance", transform_tolerance_),
           ros_params::get(pnh, "time_jump_tolerance", time_jump_tolerance_),
       })
    if (!error.empty()) return error;
  if (map_frame_.empty()) return "parameter map_frame must not be empty";
  if (base_frame_.empty()) return "parameter base_frame must not be empty";
  if (use_odometry_ && odom_frame_.empty())
    return "parameter odom_frame must not be empty when use_odometry is true";
  if (map_frame_ == base_frame_ || (use_odometry_ && map_frame_ == odom_frame_))
    return "parameter map_frame must differ from odom_frame and base_frame";
  if (!(map_publish_period_ >= 0.01) || map_publish_period_ > 3600.0)
    return "parameter map_publish_period must be in [0.01, 3600] s";
  if (!(map_resolution_ >= 0.005) || map_resolution_ > 10.0)
    return "parameter map_resolution must be in [0.005, 10] m";
  if (!(tf_timeout_ >= 0.0) || tf_timeout_ > 10.0)
    return "parameter tf_timeout must be in [0, 10] s";
  if (!(transform_tolerance_ >= 0.0) || transform_tolerance_ > 10.0)
    return "parameter transform_tolerance must be in [0, 10] s";
  if (!(time_jump_tolerance_ >= 0.0) || !std::isfinite(time_jump_tolerance_))
    return "parameter time_jump_tolerance must be >= 0 s";
  return ros_params::loadMapperConfig(pnh, config_);
}

void SlamNodelet::onInit() {
  if (const std::string error = loadParameters(); !error.empty()) {
    NODELET_ERROR("Slam not started: %s", error.c_str());
    return;
  }
  try {
    mapper_ = std::make_unique<core::Mapper>(config_);
  } catch (const std::invalid_argument& e) {  // validated above; kept as a second line
    NODELET_ERROR("Slam not started: parameter %s", e.what());
    return;
  }
  NODELET_INFO(
      "Slam: map_frame %s, odom_frame %s, base_frame %s, use_odometry %s, map_publish_period "
      "%.3f s, map_resolution %.3f m, tf_timeout %.3f s, transform_tolerance %.3f s, "
      "time_jump_tolerance %.3f s; mapper:\n%s",
      map_frame_.c_str(), odom_frame_.c_str(), base_frame_.c_str(),
      use_odometry_ ? "true" : "false", map_publish_period_, map_resolution_, tf_timeout_,
      transform_tolerance_, time_jump_tolerance_, ros_params::describe(config_).c_str());

  ros::NodeHandle& nh = getNodeHandle();
  ros::NodeHandle& mt_nh = getMTNodeHandle();
  ros::NodeHandle& mt_pnh = getMTPrivateNodeHandle();
  tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
  tf_broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  pose_pub_ = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("pose", 10);
  trajectory_pub_ = mt_nh.advertise<nav_msgs::Path>("trajectory", 1, true);
  map_points_pub_ = mt_nh.advertise<sensor_msgs::PointCloud2>("map_points", 1, true);
  map_pub_ = mt_nh.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
  reset_srv_ = mt_pnh.advertiseService("reset", &SlamNodelet::resetService, this);
  map_timer_ = mt_nh.createWallTimer(ros::WallDuration(map_publish_period_),
                                     &SlamNodelet::mapTimerCallback, this);
  points_sub_ = nh.subscribe("points", 10, &SlamNodelet::pointsCallback, this);
}

void SlamNodelet::pointsCallback(const sensor_msgs::PointCloud2::ConstPtr& msg) {
  const ros::Time stamp = msg->header.stamp;
  std::vector<Eigen::Vector2d> points;
  std::string error;
  bool bad = false;
  if (msg->header.frame_id != base_frame_) {
    error = "frame '" + msg->header.frame_id + "' is not base_frame '" + base_frame_ + "'";
    bad = true;
  } else if (!conv::fromPointCloud2(*msg, points, &error)) {
    bad = true;
  }
  if (bad) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++bad_clouds_;
    NODELET_WARN_THROTTLE(5.0, "Slam: dropping cloud: %s (%zu dropped)", error.c_str(),
                          bad_clouds_);
    return;
  }

  // Odometry prior at the cloud stamp. With use_odometry and no tf, the cloud is skipped (not
  // registered with a constant-velocity guess, which would double-count the motion when the
  // odometry comes back).
  std::optional<core::Pose2> odom_pose;
  if (use_odometry_) {
    try {
      const geometry_msgs::TransformStamped t =
          tf_buffer_->lookupTransform(odom_frame_, base_frame_, stamp, ros::Duration(tf_timeout_));
      odom_pose = conv::fromTransformMsg(t.transform);
    } catch (const tf2::TransformException& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      ++no_odometry_;
      NODELET_WARN_THROTTLE(5.0,
                            "Slam: no tf %s <- %s at the cloud stamp, skipping (%zu "
                            "skipped): %s",
                            odom_frame_.c_str(), base_frame_.c_str(), no_odometry_, e.what());
      return;
    }
  }

  const core::LaserScan scan = pointsToScan(points, conv::toSeconds(stamp));
  core::ScanUpdate update;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++clouds_;
    if (!last_stamp_.isZero() && stamp < last_stamp_ - ros::Duration(time_jump_tolerance_)) {
      // A bag restarted or looped: the map belongs to the old timeline.
      ++time_jumps_;
      NODELET_WARN("Slam: time jumped back from %.3f to %.3f s: map and trajectory reset",
                   last_stamp_.toSec(), stamp.toSec());
      mapper_->reset();
      stamps_.clear();
      ++map_version_;
      tf_buffer_->clear();
    }
    last_stamp_ = stamp;
    update = mapper_->processScan(scan, odom_pose);
    stamps_.push_back(stamp);
    if (update.inserted > 0 || update.optimized) ++map_version_;
    ++trajectory_version_;
  }

  // tf: map -> odom = map<-base * (odom<-base)^-1, future-dated by transform_tolerance so that
  // lookups of map -> base_link at the latest odometry time succeed between scans.
  geometry_msgs::TransformStamped tf;
  tf.header.stamp = stamp + ros::Duration(transform_tolerance_);
  tf.header.frame_id = map_frame_;
  if (use_odometry_) {
    tf.child_frame_id = odom_frame_;
    tf.transform = conv::toTransformMsg(update.pose * odom_pose->inverse());
  } else {
    tf.child_frame_id = base_frame_;
    tf.transform = conv::toTransformMsg(update.pose);
  }
  tf_broadcaster_->sendTransform(tf);
  publishPose(stamp, update);
}

void SlamNodelet::publishPose(const ros::Time& stamp, const core::ScanUpdate& update) {
  geometry_msgs::PoseWithCovarianceStamped::Ptr msg(new geometry_msgs::PoseWithCovarianceStamped);
  msg->header.stamp = stamp;
  msg->header.frame_id = map_frame_;
  msg->pose.pose = conv::toPoseMsg(update.pose);
  // Covariance (x, y, yaw): from the ICP J^T J (scaled to info_effective_points independent
  // points, as the pose graph does) when registered; a loose 1 m / 0.5 rad otherwise.
  Eigen::Matrix3d cov = Eigen::Vector3d(1.0, 1.0, 0.25).asDiagonal();
  if (update.status == core::ScanUpdate::Status::kRegistered && update.icp.inliers > 0) {
    const double sigma = std::max(update.icp.rms_residual, config_.info_sigma_min);
    const double scale =
        std::min(1.0, config_.info_effective_points / static_cast<double>(update.icp.inliers));
    const Eigen::Matrix3d info =
        update.icp.hessian * scale / (sigma * sigma) + Eigen::Matrix3d::Identity() * 1e-6;
    const Eigen::Matrix3d c = info.inverse();
    if (c.allFinite()) cov = c;
  } else if (update.status == core::ScanUpdate::Status::kFirst) {
    cov.setZero();
  }
  const int idx[3] = {0, 1, 5};  // x, y, yaw in the 6 x 6 row-major covariance
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) msg->pose.covariance[idx[r] * 6 + idx[c]] = cov(r, c);
  pose_pub_.publish(msg);
}

void SlamNodelet::mapTimerCallback(const ros::WallTimerEvent&) {
  // Copy under the lock, convert and render outside it.
  std::optional<core::SparsePointMap2> map;
  std::optional<core::FreeSpaceGrid> free;
  std::vector<core::Pose2> trajectory;
  std::vector<ros::Time> stamps;
  std::uint64_t version = 0;
  bool trajectory_changed = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    version = map_version_;
    if (version != published_version_) {
      map.emplace(mapper_->map());
      free.emplace(mapper_->freeSpace());
      published_version_ = version;
    }
    if (trajectory_version_ != published_trajectory_version_) {
      trajectory = mapper_->trajectory();
      stamps = stamps_;
      published_trajectory_version_ = trajectory_version_;
      trajectory_changed = true;
    }
  }
  const ros::Time now = ros::Time::now();

  if (trajectory_changed) {
    nav_msgs::Path::Ptr path(new nav_msgs::Path);
    path->header.frame_id = map_frame_;
    path->header.stamp = stamps.empty() ? now : stamps.back();
    const std::size_t n = std::min(trajectory.size(), stamps.size());
    path->poses.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      path->poses[i].header.frame_id = map_frame_;
      path->poses[i].header.stamp = stamps[i];
      path->poses[i].pose = conv::toPoseMsg(trajectory[i]);
    }
    trajectory_pub_.publish(path);
  }
  if (!map) return;

  sensor_msgs::PointCloud2::Ptr cloud(new sensor_msgs::PointCloud2);
  cloud->header.frame_id = map_frame_;
  cloud->header.stamp = now;
  std::vector<Eigen::Vector2d> positions;
  positions.reserve(map->size());
  for (const auto& p : map->points()) positions.push_back(p.position);
  conv::toPointCloud2(positions, *cloud);
  map_points_pub_.publish(cloud);

  try {
    const core::OccupancyGridData grid = core::renderOccupancy(*map, *free, map_resolution_);
    nav_msgs::OccupancyGrid::Ptr msg(new nav_msgs::OccupancyGrid);
    msg->header.frame_id = map_frame_;
    msg->header.stamp = now;
    msg->info.map_load_time = now;
    conv::toOccupancyGridMsg(grid, *msg);
    map_pub_.publish(msg);
  } catch (const std::invalid_argument& e) {
    NODELET_WARN_THROTTLE(30.0, "Slam: occupancy grid not rendered: %s", e.what());
  }
}

bool SlamNodelet::resetService(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  mapper_->reset();
  stamps_.clear();
  last_stamp_ = ros::Time();
  ++map_version_;
  ++trajectory_version_;
  res.success = true;
  res.message = "map and trajectory reset";
  NODELET_INFO("Slam: reset by service");
  return true;
}

}  // namespace sparse_nav

PLUGINLIB_EXPORT_CLASS(sparse_nav::SlamNodelet, nodelet::Nodelet)
