#include "bag_scans.hpp"

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include <fstream>
#include <set>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/scan_projection.hpp"
#include "sparse_nav/ros/time_math.hpp"

namespace sparse_nav::offline {

namespace conv = ros_conversions;

namespace {

std::string withoutSlash(const std::string& name) {
  return !name.empty() && name[0] == '/' ? name.substr(1) : name;
}

bool sameTopic(const std::string& a, const std::string& b) {
  return withoutSlash(a) == withoutSlash(b);
}

/// The whole bag's time span, so that no tf sample is pruned from the buffer.
ros::Duration cacheTimeFor(rosbag::View& view) {
  if (view.size() == 0) return ros::Duration(10.0);
  return ros_time::durationClamped(
      ros_time::secondsBetween(view.getBeginTime(), view.getEndTime()) + 60.0);
}

}  // namespace

bool looksLikeRosbag(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[13] = {};
  in.read(magic, 12);
  return in && std::string(magic, 12) == "#ROSBAG V2.0";
}

struct BagScanSource::Impl {
  BagScanOptions options;
  std::string path;
  rosbag::Bag bag;
  std::unique_ptr<rosbag::View> scans;
  rosbag::View::iterator it;
  std::unique_ptr<tf2::BufferCore> tf;    // every /tf and /tf_static message
  std::unique_ptr<tf2::BufferCore> odom;  // the Odometry topic as transforms odom <- base
  bool has_odometry = false;
  std::string odometry_source;
  std::vector<std::string> notes;
  std::set<std::string> identity_frames;  // laser frames with no tf at all in the bag
  core::ScanFilterStats filtered;

  void loadTf() {
    rosbag::View view(bag, [](const rosbag::ConnectionInfo* c) {
      return sameTopic(c->topic, "tf") || sameTopic(c->topic, "tf_static");
    });
    tf = std::make_unique<tf2::BufferCore>(cacheTimeFor(view));
    for (const rosbag::MessageInstance& m : view) {
      const auto msg = m.instantiate<tf2_msgs::TFMessage>();
      if (!msg) continue;  // another type on a tf topic: not tf
      const bool is_static = sameTopic(m.getTopic(), "tf_static");
      for (geometry_msgs::TransformStamped t : msg->transforms) {
        t.header.frame_id = withoutSlash(t.header.frame_id);
        t.child_frame_id = withoutSlash(t.child_frame_id);
        tf->setTransform(t, "bag", is_static);
      }
    }
  }

  void loadOdometryTopic() {
    rosbag::View view(bag, [topic = options.odom_topic](const rosbag::ConnectionInfo* c) {
      return sameTopic(c->topic, topic);
    });
    if (view.size() == 0)
      throw core::InputError(path + ": no topic '" + options.odom_topic + "' in the bag");
    odom = std::make_unique<tf2::BufferCore>(cacheTimeFor(view));
    std::size_t n = 0;
    for (const rosbag::MessageInstance& m : view) {
      const auto msg = m.instantiate<nav_msgs::Odometry>();
      if (!msg)
        throw core::InputError(path + ": topic '" + options.odom_topic + "' holds " +
                               m.getDataType() + ", not nav_msgs/Odometry");
      geometry_msgs::TransformStamped t;
      t.header.stamp = msg->header.stamp;
      t.header.frame_id = "odom";
      t.child_frame_id = "base";
      t.transform.translation.x = msg->pose.pose.position.x;
      t.transform.translation.y = msg->pose.pose.position.y;
      t.transform.translation.z = msg->pose.pose.position.z;
      t.transform.rotation = msg->pose.pose.orientation;
      odom->setTransform(t, "bag");
      ++n;
    }
    has_odometry = n > 0;
    odometry_source = "topic " + options.odom_topic + " (" + std::to_string(n) + " messages)";
  }

  std::optional<core::Pose2> odometryAt(const ros::Time& stamp, std::string& problem) const {
    try {
      if (odom)
        return conv::fromTransformMsg(odom->lookupTransform("odom", "base", stamp).transform);
      return conv::fromTransformMsg(
          tf->lookupTransform(options.odom_frame, options.base_frame, stamp).transform);
    } catch (const tf2::TransformException& e) {
      problem = e.what();
      return std::nullopt;
    }
  }
};

BagScanSource::BagScanSource(const std::string& path, const BagScanOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.options = options;
  d.options.base_frame = withoutSlash(options.base_frame);
  d.options.odom_frame = withoutSlash(options.odom_frame);
  d.path = path;
  try {
    d.bag.open(path, rosbag::bagmode::Read);
    d.scans = std::make_unique<rosbag::View>(
        d.bag, [topic = options.scan_topic](const rosbag::ConnectionInfo* c) {
          return sameTopic(c->topic, topic);
        });
    if (d.scans->size() == 0) {
      rosbag::View all(d.bag);
      std::set<std::string> topics;
      for (const rosbag::ConnectionInfo* c : all.getConnections())
        topics.insert(c->topic + " (" + c->datatype + ")");
      std::string list;
      for (const auto& t : topics) list += (list.empty() ? "" : ", ") + t;
      throw core::InputError(path + ": no messages on topic '" + options.scan_topic +
                             "' (the bag has: " + (list.empty() ? "nothing" : list) +
                             "); choose one with --scan-topic");
    }
    for (const rosbag::ConnectionInfo* c : d.scans->getConnections())
      if (c->datatype != "sensor_msgs/LaserScan")
        throw core::InputError(path + ": topic '" + c->topic + "' holds " + c->datatype +
                               ", not sensor_msgs/LaserScan");
    d.loadTf();
    if (!options.use_odometry) {
      d.odometry_source = "none (--odometry none)";
    } else if (!options.odom_topic.empty()) {
      d.loadOdometryTopic();
    } else {
      std::string error;
      d.has_odometry =
          d.tf->canTransform(d.options.odom_frame, d.options.base_frame, ros::Time(0), &error);
      d.odometry_source = d.has_odometry
                              ? "tf " + d.options.odom_frame + " -> " + d.options.base_frame
                              : "none (no tf " + d.options.odom_frame + " -> " +
                                    d.options.base_frame + " in the bag)";
      if (!d.has_odometry)
        d.notes.push_back("no odometry in the bag (no tf " + d.options.odom_frame + " -> " +
                          d.options.base_frame +
                          "; try --odom-topic): mapping without, constant-velocity prior");
    }
    d.it = d.scans->begin();
  } catch (const rosbag::BagException& e) {
    throw core::InputError(path + ": not a readable rosbag: " + e.what());
  }
}

BagScanSource::~BagScanSource() = default;

bool BagScanSource::next(BagScan& out) {
  Impl& d = *impl_;
  if (d.it == d.scans->end()) return false;
  sensor_msgs::LaserScan::ConstPtr msg;
  try {
    msg = d.it->instantiate<sensor_msgs::LaserScan>();
    ++d.it;
  } catch (const rosbag::BagException& e) {
    throw core::InputError(d.path + ": " + e.what());
  }
  if (!msg) throw core::InputError(d.path + ": a scan message could not be read");
  out = BagScan();
  out.stamp = conv::toSeconds(msg->header.stamp);
  out.beams = msg->ranges.size();

  // 1. The LaserBridge: check, tf base <- laser at the stamp, convert, float32 cloud.
  if (std::string error = conv::checkLaserScan(*msg); !error.empty()) {
    out.status = BagScan::Status::kBadScan;
    out.problem = error;
    return true;
  }
  const std::string laser_frame = withoutSlash(msg->header.frame_id);
  tf2::Transform base_from_laser = tf2::Transform::getIdentity();
  if (laser_frame != d.options.base_frame) {
    if (!d.tf->_frameExists(laser_frame)) {
      if (d.identity_frames.insert(laser_frame).second)
        d.notes.push_back("no tf for the laser frame '" + laser_frame +
                          "' in the bag: the laser is taken to be at the origin of '" +
                          d.options.base_frame + "' (the LaserBridge would drop these scans)");
    } else {
      try {
        const geometry_msgs::TransformStamped t =
            d.tf->lookupTransform(d.options.base_frame, laser_frame, msg->header.stamp);
        const geometry_msgs::Quaternion& q = t.transform.rotation;
        const geometry_msgs::Vector3& v = t.transform.translation;
        base_from_laser =
            tf2::Transform(tf2::Quaternion(q.x, q.y, q.z, q.w), tf2::Vector3(v.x, v.y, v.z));
      } catch (const tf2::TransformException& e) {
        out.status = BagScan::Status::kNoLaserTf;
        out.problem = e.what();
        return true;
      }
    }
  }
  const conv::ProjectedScan projected =
      conv::projectScan(*msg, base_from_laser, d.options.projection);
  d.filtered.add(projected.stats);
  sensor_msgs::PointCloud2 cloud;
  cloud.header.stamp = msg->header.stamp;
  cloud.header.frame_id = d.options.base_frame;
  conv::toViewpointCloud2(projected.points, projected.viewpoint, cloud);

  // 2. The Slam nodelet: the cloud's points, the odometry at the stamp (skipped without it).
  std::string error;
  if (!conv::fromPointCloud2(cloud, out.points, &error))
    throw std::logic_error("toViewpointCloud2 made an unreadable cloud: " + error);
  conv::viewpointOf(cloud, out.sensor_origin);  // none for an empty cloud: the base origin
  if (d.has_odometry) {
    out.odometry = d.odometryAt(msg->header.stamp, error);
    if (!out.odometry) {
      out.status = BagScan::Status::kNoOdometry;
      out.problem = error;
      out.points.clear();
    }
  }
  return true;
}

std::size_t BagScanSource::scanCount() const { return impl_->scans->size(); }
const std::string& BagScanSource::odometrySource() const { return impl_->odometry_source; }
bool BagScanSource::hasOdometry() const { return impl_->has_odometry; }
const std::vector<std::string>& BagScanSource::notes() const { return impl_->notes; }
const core::ScanFilterStats& BagScanSource::filtered() const { return impl_->filtered; }

}  // namespace sparse_nav::offline
