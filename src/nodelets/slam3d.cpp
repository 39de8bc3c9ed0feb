// sparse_nav/Slam3d: the 3D sparse point map SLAM (core::Mapper3d, as sparse_nav_offline map3d)
// behind ROS interfaces, with a 2D obstacle slice of the map (core::ObstacleSlice) for the 2D
// Planner.
//
//   subscribes  cloud            (sensor_msgs/PointCloud2, x y z as float32 or float64, any
//                                 frame with a tf to base_frame, e.g. a lidar driver's)
//   publishes   tf map_frame -> odom_frame (REP-105; map_frame -> base_frame without odometry),
//               pose             (geometry_msgs/PoseWithCovarianceStamped, map frame, 6-DoF;
//                                 the covariance is not estimated: zero)
//               trajectory       (nav_msgs/Path, latched, at most trajectory_max_poses poses)
//               map_points       (sensor_msgs/PointCloud2, latched, map frame, 3D)
//               obstacle_points  (sensor_msgs/PointCloud2, latched, map frame, z = 0): the map
//                                 points with z in [min_height, max_height], thinned to
//                                 slice_eps in 2D: the Planner's sites (remap its map_points)
//               the last three from a wall timer every map_publish_period s, when changed.
//   services    ~save_map (sparse_nav/SaveMap): PATH/map.pcd and PATH/trajectory.tum (path ""
//                                 = ~map_file), each written atomically;
//               ~reset (std_srvs/Trigger): forget map and trajectory.
//   parameters  see config/slam3d.yaml (ros/slam3d_params.hpp).
//
// Odometry (use_odometry, the default): the prior of a cloud is the increment of tf
// odom_frame <- base_frame between the previous cloud's stamp and this one's, and map ->
// odom_frame is published so that map -> base_frame is the registered pose (REP-105). Without
// (use_odometry false or odom_frame ""): constant velocity and a rotation search
// (core/slam3d/mapper3d.hpp) and map -> base_frame is published, as the 2D Slam does: there is no
// odom frame to hang map under, and inventing one would claim a drift-free odometry that does not
// exist. The sensor's mounting is tf base_frame <- cloud frame at the cloud stamp.
//
// Threads: clouds arrive on the nodelet's single-threaded queue (registration there, one at a
// time; a tf wait is bounded by tf_timeout); the map timer and the services run on the
// multi-threaded queue and hold mutex_ only to copy the map's points.

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Path.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <sparse_nav/SaveMap.h>
#include <std_srvs/Trigger.h>
#include <tf2/exceptions.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>
#include <pluginlib/class_list_macros.hpp>

#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/common/decimate.hpp"
#include "sparse_nav/core/slam3d/mapper3d.hpp"
#include "sparse_nav/core/slam3d/obstacle_slice.hpp"
#include "sparse_nav/io/pcd.hpp"
#include "sparse_nav/io/tum.hpp"
#include "sparse_nav/ros/callback_guard.hpp"
#include "sparse_nav/ros/cloud3_conversions.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/slam3d_params.hpp"
#include "sparse_nav/ros/tf_wait.hpp"
#include "sparse_nav/ros/time_math.hpp"

namespace sparse_nav {

namespace conv = ros_conversions;
using ros_params::Slam3dParams;

class Slam3dNodelet : public nodelet::Nodelet {
 public:
  Slam3dNodelet() = default;
  Slam3dNodelet(const Slam3dNodelet&) = delete;
  Slam3dNodelet& operator=(const Slam3dNodelet&) = delete;
  ~Slam3dNodelet() override {
    cloud_sub_.shutdown();
    map_timer_.stop();
  }

 private:
  void onInit() override;
  void cloudCallback(const sensor_msgs::PointCloud2::ConstPtr& msg);
  /// The cloud's points in base_frame and, with odometry, tf odom <- base at its stamp; false
  /// (counted, warned) when a tf is missing or the cloud is malformed.
  bool prepare(const sensor_msgs::PointCloud2& msg, std::vector<Eigen::Vector3d>& points,
               std::optional<Eigen::Isometry3d>& odom_pose);
  Eigen::Isometry3d lookup(const std::string& target, const std::string& source,
                           const ros::Time& stamp) const;
  void register3d(const std::vector<Eigen::Vector3d>& points,
                  const std::optional<Eigen::Isometry3d>& odom_pose, const ros::Time& stamp);
  void publishPose(const Eigen::Isometry3d& map_from_base,
                   const std::optional<Eigen::Isometry3d>& odom_pose, const ros::Time& stamp);
  void mapTimerCallback(const ros::WallTimerEvent&);
  bool saveMap(sparse_nav::SaveMap::Request& req, sparse_nav::SaveMap::Response& res);
  bool reset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  /// Forget map, slice and trajectory (mutex_ held).
  void resetLocked();
  /// A throttled warning with the running count of skipped clouds.
  void skip(const std::string& why);

  Slam3dParams params_;
  ros_guard::CallbackGuard guard_{"Slam3d"};
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_broadcaster_;

  std::mutex mutex_;  ///< guards the members below it
  std::unique_ptr<core::Mapper3d> mapper_;
  core::ObstacleSlice slice_;
  std::vector<io::StampedPose3> trajectory_;  ///< map <- base per registered or skipped scan
  std::optional<Eigen::Isometry3d> last_odom_;
  ros::Time last_stamp_;
  std::size_t published_poses_ = 0;
  bool map_dirty_ = false;  ///< the map changed since the last publication
  std::size_t clouds_ = 0, skipped_ = 0, rejected_ = 0;

  ros::Subscriber cloud_sub_;
  ros::Publisher pose_pub_, trajectory_pub_, map_points_pub_, obstacle_pub_;
  ros::ServiceServer save_srv_, reset_srv_;
  ros::WallTimer map_timer_;
};

void Slam3dNodelet::onInit() {
  ros::NodeHandle& nh = getNodeHandle();
  ros::NodeHandle& mt_nh = getMTNodeHandle();
  ros::NodeHandle& mt_pnh = getMTPrivateNodeHandle();
  if (const std::string error = ros_params::loadSlam3dParams(getPrivateNodeHandle(), params_);
      !error.empty()) {
    NODELET_ERROR("Slam3d not started: %s", error.c_str());
    return;
  }
  mapper_ = std::make_unique<core::Mapper3d>(params_.mapper);
  slice_ = core::ObstacleSlice(params_.slice);
  NODELET_INFO("Slam3d: %s", ros_params::describe(params_).c_str());
  tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
  tf_broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  guard_.advertise(mt_pnh);
  pose_pub_ = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("pose", 10);
  trajectory_pub_ = mt_nh.advertise<nav_msgs::Path>("trajectory", 1, true);
  map_points_pub_ = mt_nh.advertise<sensor_msgs::PointCloud2>("map_points", 1, true);
  obstacle_pub_ = mt_nh.advertise<sensor_msgs::PointCloud2>("obstacle_points", 1, true);
  save_srv_ = mt_pnh.advertiseService("save_map",
                                      guard_.service("~save_map", &Slam3dNodelet::saveMap, this));
  reset_srv_ =
      mt_pnh.advertiseService("reset", guard_.service("~reset", &Slam3dNodelet::reset, this));
  map_timer_ =
      mt_nh.createWallTimer(ros::WallDuration(params_.map_publish_period),
                            guard_.timer("map timer", &Slam3dNodelet::mapTimerCallback, this));
  cloud_sub_ = nh.subscribe("cloud", static_cast<std::uint32_t>(params_.queue_size),
                            guard_.message("cloud", &Slam3dNodelet::cloudCallback, this));
}

void Slam3dNodelet::skip(const std::string& why) {
  ++skipped_;
  NODELET_WARN_THROTTLE(5.0, "Slam3d: cloud skipped: %s (%zu skipped of %zu)", why.c_str(),
                        skipped_, clouds_);
}

Eigen::Isometry3d Slam3dNodelet::lookup(const std::string& target, const std::string& source,
                                        const ros::Time& stamp) const {
  if (target == source) return Eigen::Isometry3d::Identity();
  const geometry_msgs::TransformStamped t =
      ros_tf::lookupTransformWall(*tf_buffer_, target, source, stamp, params_.tf_timeout);
  return conv::fromTransformMsg3(t.transform);
}

bool Slam3dNodelet::prepare(const sensor_msgs::PointCloud2& msg,
                            std::vector<Eigen::Vector3d>& points,
                            std::optional<Eigen::Isometry3d>& odom_pose) {
  std::string error;
  if (!conv::fromPointCloud2Xyz(msg, points, nullptr, &error)) {
    skip(error);
    return false;
  }
  const std::string frame = !msg.header.frame_id.empty() && msg.header.frame_id[0] == '/'
                                ? msg.header.frame_id.substr(1)
                                : msg.header.frame_id;
  if (frame.empty()) {
    skip("the cloud has no frame_id");
    return false;
  }
  try {
    const Eigen::Isometry3d base_from_sensor = lookup(params_.base_frame, frame, msg.header.stamp);
    if (!base_from_sensor.isApprox(Eigen::Isometry3d::Identity()))
      for (Eigen::Vector3d& p : points) p = base_from_sensor * p;
    if (params_.odometry())
      odom_pose = lookup(params_.odom_frame, params_.base_frame, msg.header.stamp);
  } catch (const tf2::TransformException& e) {
    skip(std::string("no tf at its stamp: ") + e.what());
    return false;
  }
  return true;
}

void Slam3dNodelet::cloudCallback(const sensor_msgs::PointCloud2::ConstPtr& msg) {
  ++clouds_;
  const ros::Time stamp = msg->header.stamp;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // A stamp back in time: a bag restarted or the clock jumped. The old map does not belong
    // to the new run: start over (as the 2D Slam does beyond its time_jump_tolerance).
    if (!last_stamp_.isZero() && stamp < last_stamp_) {
      NODELET_WARN("Slam3d: cloud stamp %.3f s is before the last one (%.3f s): map reset",
                   stamp.toSec(), last_stamp_.toSec());
      resetLocked();
    } else if (!last_stamp_.isZero() && stamp == last_stamp_) {
      skip("same stamp as the last cloud");
      return;
    }
  }
  std::vector<Eigen::Vector3d> points;
  std::optional<Eigen::Isometry3d> odom_pose;
  if (!prepare(*msg, points, odom_pose)) return;
  register3d(points, odom_pose, stamp);
}

void Slam3dNodelet::register3d(const std::vector<Eigen::Vector3d>& points,
                               const std::optional<Eigen::Isometry3d>& odom_pose,
                               const ros::Time& stamp) {
  Eigen::Isometry3d pose;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::optional<Eigen::Isometry3d> motion;
    if (odom_pose && last_odom_) motion = last_odom_->inverse() * *odom_pose;
    const core::Scan3Result r = mapper_->addScan(points, motion);
    last_odom_ = odom_pose;
    last_stamp_ = stamp;
    pose = r.pose;
    trajectory_.push_back({conv::toSeconds(stamp), pose});
    if (r.added > 0) {
      slice_.update(mapper_->map().map());
      map_dirty_ = true;
    }
    if (!r.registered && trajectory_.size() > 1) {
      ++rejected_;
      NODELET_WARN_THROTTLE(5.0,
                            "Slam3d: registration rejected (inliers %.2f): the pose is the prior "
                            "(%zu rejected of %zu)",
                            r.inlier_ratio, rejected_, trajectory_.size());
    }
  }
  publishPose(pose, odom_pose, stamp);
}

void Slam3dNodelet::publishPose(const Eigen::Isometry3d& map_from_base,
                                const std::optional<Eigen::Isometry3d>& odom_pose,
                                const ros::Time& stamp) {
  geometry_msgs::TransformStamped t;
  t.header.frame_id = params_.map_frame;
  // Future-dated, as the 2D Slam: consumers can look up map <- base until the next cloud.
  t.header.stamp = ros_time::addClamped(stamp, params_.transform_tolerance);
  if (odom_pose) {
    t.child_frame_id = params_.odom_frame;
    t.transform = conv::toTransformMsg3(map_from_base * odom_pose->inverse());
  } else {
    t.child_frame_id = params_.base_frame;
    t.transform = conv::toTransformMsg3(map_from_base);
  }
  tf_broadcaster_->sendTransform(t);
  geometry_msgs::PoseWithCovarianceStamped pose;
  pose.header.frame_id = params_.map_frame;
  pose.header.stamp = stamp;
  pose.pose.pose = conv::toPoseMsg3(map_from_base);
  pose_pub_.publish(pose);
}

void Slam3dNodelet::mapTimerCallback(const ros::WallTimerEvent&) {
  std::vector<Eigen::Vector3d> map_points;
  std::vector<Eigen::Vector2d> slice;
  std::vector<io::StampedPose3> poses;
  bool map_changed = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    map_changed = map_dirty_;
    if (map_changed) {
      map_points.reserve(mapper_->map().size());
      for (const auto& p : mapper_->map().map().points()) map_points.push_back(p.position);
      slice = slice_.points();
    }
    if (trajectory_.size() != published_poses_) {
      for (std::size_t i : core::decimatedIndices(
               trajectory_.size(), static_cast<std::size_t>(params_.trajectory_max_poses)))
        poses.push_back(trajectory_[i]);
      published_poses_ = trajectory_.size();
    }
    map_dirty_ = false;
  }
  if (!map_changed && poses.empty()) return;
  const ros::Time now = ros::Time::now();
  if (map_changed) {
    sensor_msgs::PointCloud2 cloud;
    conv::toPointCloud2Xyz(map_points, cloud);
    cloud.header.frame_id = params_.map_frame;
    cloud.header.stamp = now;
    map_points_pub_.publish(cloud);
    sensor_msgs::PointCloud2 flat;
    conv::toPointCloud2(slice, flat);
    flat.header = cloud.header;
    obstacle_pub_.publish(flat);
  }
  if (!poses.empty()) {
    nav_msgs::Path path;
    path.header.frame_id = params_.map_frame;
    path.header.stamp = now;
    for (const io::StampedPose3& p : poses) {
      geometry_msgs::PoseStamped s;
      s.header.frame_id = params_.map_frame;
      s.header.stamp = conv::toRosTime(p.stamp);
      s.pose = conv::toPoseMsg3(p.pose);
      path.poses.push_back(s);
    }
    trajectory_pub_.publish(path);
  }
}

bool Slam3dNodelet::saveMap(sparse_nav::SaveMap::Request& req, sparse_nav::SaveMap::Response& res) {
  const std::string dir = req.path.empty() ? params_.map_file : req.path;
  if (dir.empty()) {
    res.success = false;
    res.message = "no path given and ~map_file is empty";
    return true;
  }
  std::vector<Eigen::Vector3f> points;
  std::vector<io::StampedPose3> poses;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    points.reserve(mapper_->map().size());
    for (const auto& p : mapper_->map().map().points())
      points.emplace_back(p.position.cast<float>());
    poses = trajectory_;
  }
  try {
    std::filesystem::create_directories(dir);
    io::writePcd(dir + "/map.pcd", points);
    io::writeTum3(dir + "/trajectory.tum", poses);
  } catch (const std::exception& e) {
    res.success = false;
    res.message = dir + ": " + e.what();
    return true;
  }
  res.success = true;
  res.message = "wrote " + dir + "/map.pcd (" + std::to_string(points.size()) +
                " points) and trajectory.tum (" + std::to_string(poses.size()) + " poses)";
  return true;
}

void Slam3dNodelet::resetLocked() {
  mapper_ = std::make_unique<core::Mapper3d>(params_.mapper);
  slice_.reset();
  trajectory_.clear();
  last_odom_.reset();
  last_stamp_ = ros::Time();
  map_dirty_ = true;
  published_poses_ = static_cast<std::size_t>(-1);  // publish the empty trajectory
}

bool Slam3dNodelet::reset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  resetLocked();
  res.success = true;
  res.message = "map and trajectory forgotten";
  return true;
}

}  // namespace sparse_nav

PLUGINLIB_EXPORT_CLASS(sparse_nav::Slam3dNodelet, nodelet::Nodelet)
