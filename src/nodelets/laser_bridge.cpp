// sparse_nav/LaserBridge: the bridge from any laser driver to the SLAM nodelet.
//
//   subscribes  scan    (sensor_msgs/LaserScan, laser frame)
//   publishes   points  (sensor_msgs/PointCloud2, base frame, stamp = scan stamp; float32
//                        x, y, z and vp_x, vp_y, vp_z = the laser's origin in the base frame)
//   parameters  see config/laser_bridge.yaml: ~base_frame, ~tf_timeout, ~scan/min_range,
//               ~scan/max_range, ~angle_min, ~angle_max, ~deskew, ~odom_frame.
//
// Per scan: the message is checked (inconsistent ranges/angles: dropped, counted, throttled
// warning); NaN, inf, too-near, beyond-range and out-of-window readings are dropped and counted
// (a throttled summary every 30 s when anything was dropped); the points are moved into the base
// frame with the full 3D tf base_frame <- laser frame at the scan stamp (so an upside-down laser
// is handled), optionally de-skewed (below), and published. No tf at the stamp: throttled
// warning, scan skipped and counted; never identity. An all-invalid or empty scan still gives an
// (empty) cloud, so downstream sees one cloud per scan.
//
// De-skew (deskew: true): tf odom_frame <- base_frame at the first and the last beam's time
// (stamp + (n-1) * time_increment) gives the motion over the sweep, interpolated per beam
// (ros/scan_projection.hpp). Without that tf (or time_increment 0) the scan is published
// without de-skew, counted, with a throttled warning.
//
// Several lasers: one bridge per laser (remap each one's `scan`), all publishing into the same
// `points` topic. Each cloud carries its laser's origin (vp_*) so that Slam ray-casts free
// space from the right place without knowing the laser frames.

#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2/LinearMath/Transform.h>
#include <tf2/exceptions.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>
#include <optional>
#include <string>

#include "sparse_nav/ros/callback_guard.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/params.hpp"
#include "sparse_nav/ros/scan_projection.hpp"
#include "sparse_nav/ros/tf_wait.hpp"
#include "sparse_nav/ros/time_math.hpp"

namespace sparse_nav {

namespace conv = ros_conversions;

class LaserBridgeNodelet : public nodelet::Nodelet {
 public:
  LaserBridgeNodelet() = default;

 private:
  void onInit() override;
  std::string loadParameters();
  void scanCallback(const sensor_msgs::LaserScan::ConstPtr& msg);
  /// The base's motion over the sweep from the odometry tf, or nullopt (counted, warned).
  std::optional<core::Pose2> sweepMotion(const sensor_msgs::LaserScan& msg);

  // Parameters: written in onInit only.
  std::string base_frame_ = "base_link";
  std::string odom_frame_ = "odom";
  double tf_timeout_ = 0.1;
  bool deskew_ = false;
  conv::ScanProjectionConfig config_;

  // Counters: touched only in scanCallback, which the nodelet's single-threaded callback queue
  // never runs concurrently with itself, so they need no mutex.
  std::size_t scans_ = 0, bad_scans_ = 0, no_tf_scans_ = 0, not_deskewed_ = 0;
  std::size_t out_of_window_ = 0;
  core::ScanFilterStats filtered_;
  /// The scan callback runs through it (declared before the ROS handles, which it outlives).
  ros_guard::CallbackGuard guard_{"LaserBridge"};

  // ROS handles last: destroyed first.
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Subscriber scan_sub_;
  ros::Publisher points_pub_;
};

std::string LaserBridgeNodelet::loadParameters() {
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  for (const std::string& error :
       {ros_params::get(pnh, "base_frame", base_frame_),
        ros_params::get(pnh, "odom_frame", odom_frame_),
        ros_params::get(pnh, "tf_timeout", tf_timeout_), ros_params::get(pnh, "deskew", deskew_),
        ros_params::get(pnh, "scan/min_range", config_.min_range),
        ros_params::get(pnh, "scan/max_range", config_.max_range),
        ros_params::get(pnh, "angle_min", config_.angle_min),
        ros_params::get(pnh, "angle_max", config_.angle_max)})
    if (!error.empty()) return error;
  if (base_frame_.empty()) return "parameter base_frame must not be empty";
  if (deskew_ && odom_frame_.empty())
    return "parameter odom_frame must not be empty when deskew is true";
  if (!(tf_timeout_ >= 0.0) || tf_timeout_ > 10.0)
    return "parameter tf_timeout must be in [0, 10] s";
  if (const std::string error = config_.validate(); !error.empty()) {
    // Name the parameter as it is spelled: scan/min_range, scan/max_range, angle_min, ...
    const bool range = error.rfind('m', 0) == 0;
    return "parameter " + std::string(range ? "scan/" : "") + error;
  }
  return {};
}

void LaserBridgeNodelet::onInit() {
  if (const std::string error = loadParameters(); !error.empty()) {
    NODELET_ERROR("LaserBridge not started: %s", error.c_str());
    return;
  }
  NODELET_INFO(
      "LaserBridge: base_frame %s, tf_timeout %.3f s, scan/min_range %.3f m, scan/max_range "
      "%.3f m, angle_min %.3f rad, angle_max %.3f rad, deskew %s (odom_frame %s)",
      base_frame_.c_str(), tf_timeout_, config_.min_range, config_.max_range, config_.angle_min,
      config_.angle_max, deskew_ ? "true" : "false", odom_frame_.c_str());

  ros::NodeHandle& nh = getNodeHandle();
  tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
  guard_.advertise(getPrivateNodeHandle());
  points_pub_ = nh.advertise<sensor_msgs::PointCloud2>("points", 10);
  scan_sub_ =
      nh.subscribe("scan", 10, guard_.message("scan", &LaserBridgeNodelet::scanCallback, this));
}

std::optional<core::Pose2> LaserBridgeNodelet::sweepMotion(const sensor_msgs::LaserScan& msg) {
  const double duration = conv::sweepDuration(msg);
  if (!(duration > 0.0)) {  // 0: no time_increment; < 0 (a negative one) is not a sweep either
    ++not_deskewed_;
    NODELET_WARN_THROTTLE(
        30.0,
        "LaserBridge: deskew on but scans from '%s' have no positive time_increment; "
        "published without de-skew (%zu)",
        msg.header.frame_id.c_str(), not_deskewed_);
    return std::nullopt;
  }
  try {
    const ros::Time start = msg.header.stamp;
    const ros::Time end = ros_time::addClamped(start, duration);  // never throws
    const core::Pose2 a = conv::fromTransformMsg(
        ros_tf::lookupTransformWall(*tf_buffer_, odom_frame_, base_frame_, start, tf_timeout_)
            .transform);
    const core::Pose2 b = conv::fromTransformMsg(
        ros_tf::lookupTransformWall(*tf_buffer_, odom_frame_, base_frame_, end, tf_timeout_)
            .transform);
    return core::Pose2::between(a, b);
  } catch (const tf2::TransformException& e) {
    ++not_deskewed_;
    NODELET_WARN_THROTTLE(5.0,
                          "LaserBridge: no tf %s <- %s over the sweep, published without "
                          "de-skew (%zu): %s",
                          odom_frame_.c_str(), base_frame_.c_str(), not_deskewed_, e.what());
    return std::nullopt;
  }
}

void LaserBridgeNodelet::scanCallback(const sensor_msgs::LaserScan::ConstPtr& msg) {
  ++scans_;
  if (const std::string error = conv::checkLaserScan(*msg); !error.empty()) {
    ++bad_scans_;
    NODELET_WARN_THROTTLE(5.0, "LaserBridge: dropping scan from '%s': %s (%zu of %zu dropped)",
                          msg->header.frame_id.c_str(), error.c_str(), bad_scans_, scans_);
    return;
  }

  tf2::Transform base_from_laser;
  try {
    const geometry_msgs::TransformStamped t = ros_tf::lookupTransformWall(
        *tf_buffer_, base_frame_, msg->header.frame_id, msg->header.stamp, tf_timeout_);
    const geometry_msgs::Quaternion& q = t.transform.rotation;
    const geometry_msgs::Vector3& v = t.transform.translation;
    base_from_laser =
        tf2::Transform(tf2::Quaternion(q.x, q.y, q.z, q.w), tf2::Vector3(v.x, v.y, v.z));
  } catch (const tf2::TransformException& e) {
    ++no_tf_scans_;
    NODELET_WARN_THROTTLE(5.0,
                          "LaserBridge: no tf %s <- %s at the scan stamp, skipping (%zu of "
                          "%zu skipped): %s",
                          base_frame_.c_str(), msg->header.frame_id.c_str(), no_tf_scans_, scans_,
                          e.what());
    return;
  }

  const std::optional<core::Pose2> motion =
      deskew_ && !msg->ranges.empty() ? sweepMotion(*msg) : std::nullopt;
  const conv::ProjectedScan projected = conv::projectScan(*msg, base_from_laser, config_, motion);
  filtered_.add(projected.stats);
  out_of_window_ += projected.out_of_window;

  sensor_msgs::PointCloud2::Ptr cloud(new sensor_msgs::PointCloud2);
  cloud->header.stamp = msg->header.stamp;
  cloud->header.frame_id = base_frame_;
  conv::toViewpointCloud2(projected.points, projected.viewpoint, *cloud);
  if (filtered_.nan_or_inf + filtered_.below_min + filtered_.max_range + out_of_window_ +
          bad_scans_ + no_tf_scans_ >
      0)
    NODELET_INFO_THROTTLE(30.0,
                          "LaserBridge: %zu scans (%zu dropped as inconsistent, %zu without "
                          "tf); readings valid %zu, nan/inf %zu, below min %zu, max range or "
                          "beyond %zu, out of window %zu",
                          scans_, bad_scans_, no_tf_scans_, filtered_.valid, filtered_.nan_or_inf,
                          filtered_.below_min, filtered_.max_range, out_of_window_);
  points_pub_.publish(cloud);  // not touched after this: zero-copy to nodelets in the manager
}

}  // namespace sparse_nav

PLUGINLIB_EXPORT_CLASS(sparse_nav::LaserBridgeNodelet, nodelet::Nodelet)
