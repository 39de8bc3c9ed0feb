// sparse_nav/LaserBridge: the bridge from any laser driver to the SLAM nodelet.
//
//   subscribes  scan    (sensor_msgs/LaserScan, laser frame)
//   publishes   points  (sensor_msgs/PointCloud2 x, y, z float32, base frame, stamp = scan stamp)
//   parameters  ~base_frame (base_link), ~tf_timeout (0.1 s), ~scan/min_range (0.05 m),
//               ~scan/max_range (40 m): readings outside [min_range, max_range) are dropped.
//
// Per scan: the message is checked (inconsistent ranges/angles: dropped, counted, throttled
// warning); NaN, inf, too-near and out-of-window readings are dropped and counted
// (core::scanToPoints); the points are moved into the base frame with the full 3D tf
// base_frame <- laser frame at the scan stamp (so an upside-down laser is handled), and
// published. No tf at the stamp: throttled warning, scan skipped and counted; never identity.
// An all-invalid scan still gives an (empty) cloud, so downstream sees one cloud per scan.
//
// Several lasers: run one bridge per laser, each publishing its own `points` topic (remap);
// the SLAM nodelet takes one cloud topic (merging comes with a later issue).
// Not yet: de-skewing over the sweep with time_increment.

#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2/LinearMath/Transform.h>
#include <tf2/exceptions.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>
#include <string>

#include "sparse_nav/core/scan_points.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/params.hpp"

namespace sparse_nav {

namespace conv = ros_conversions;

class LaserBridgeNodelet : public nodelet::Nodelet {
 public:
  LaserBridgeNodelet() = default;

 private:
  void onInit() override;
  void scanCallback(const sensor_msgs::LaserScan::ConstPtr& msg);

  std::string base_frame_ = "base_link";
  double tf_timeout_ = 0.1;
  core::ScanPointsConfig scan_config_;

  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Subscriber scan_sub_;
  ros::Publisher points_pub_;

  // Counters: touched only in scanCallback, which the nodelet's single-threaded callback queue
  // never runs concurrently with itself, so they need no mutex.
  std::size_t scans_ = 0;
  std::size_t bad_scans_ = 0;
  std::size_t no_tf_scans_ = 0;
  core::ScanFilterStats filtered_;
};

void LaserBridgeNodelet::onInit() {
  ros::NodeHandle& nh = getNodeHandle();
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  for (const std::string& error :
       {ros_params::get(pnh, "base_frame", base_frame_),
        ros_params::get(pnh, "tf_timeout", tf_timeout_),
        ros_params::get(pnh, "scan/min_range", scan_config_.min_range),
        ros_params::get(pnh, "scan/max_range", scan_config_.max_range)}) {
    if (!error.empty()) {
      NODELET_ERROR("LaserBridge not started: %s", error.c_str());
      return;
    }
  }
  if (base_frame_.empty()) {
    NODELET_ERROR("LaserBridge not started: parameter base_frame must not be empty");
    return;
  }
  if (!(tf_timeout_ >= 0.0) || tf_timeout_ > 10.0) {
    NODELET_ERROR("LaserBridge not started: parameter tf_timeout must be in [0, 10] s");
    return;
  }
  if (const std::string error = scan_config_.validate(); !error.empty()) {
    NODELET_ERROR("LaserBridge not started: parameter scan/: %s", error.c_str());
    return;
  }
  NODELET_INFO(
      "LaserBridge: base_frame %s, tf_timeout %.3f s, scan/min_range %.3f m, "
      "scan/max_range %.3f m",
      base_frame_.c_str(), tf_timeout_, scan_config_.min_range, scan_config_.max_range);

  tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
  points_pub_ = nh.advertise<sensor_msgs::PointCloud2>("points", 10);
  scan_sub_ = nh.subscribe("scan", 10, &LaserBridgeNodelet::scanCallback, this);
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
    const geometry_msgs::TransformStamped t = tf_buffer_->lookupTransform(
        base_frame_, msg->header.frame_id, msg->header.stamp, ros::Duration(tf_timeout_));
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

  // Points in the laser frame first (identity mounting), then the full 3D transform.
  const core::ScanPoints sp = core::scanToPoints(conv::fromMsg(*msg), scan_config_);
  filtered_.add(sp.stats);

  sensor_msgs::PointCloud2::Ptr cloud(new sensor_msgs::PointCloud2);
  cloud->header.stamp = msg->header.stamp;
  cloud->header.frame_id = base_frame_;
  conv::toPointCloud2(sp.points, *cloud);
  sensor_msgs::PointCloud2Iterator<float> x(*cloud, "x"), y(*cloud, "y"), z(*cloud, "z");
  for (const Eigen::Vector2d& p : sp.points) {
    const tf2::Vector3 b = base_from_laser * tf2::Vector3(p.x(), p.y(), 0.0);
    *x = static_cast<float>(b.x());
    *y = static_cast<float>(b.y());
    *z = static_cast<float>(b.z());
    ++x;
    ++y;
    ++z;
  }
  NODELET_DEBUG_THROTTLE(10.0,
                         "LaserBridge: %zu scans, readings valid %zu, nan/inf %zu, "
                         "below min %zu, max range %zu",
                         scans_, filtered_.valid, filtered_.nan_or_inf, filtered_.below_min,
                         filtered_.max_range);
  points_pub_.publish(cloud);  // not touched after this: zero-copy to nodelets in the manager
}

}  // namespace sparse_nav

PLUGINLIB_EXPORT_CLASS(sparse_nav::LaserBridgeNodelet, nodelet::Nodelet)
