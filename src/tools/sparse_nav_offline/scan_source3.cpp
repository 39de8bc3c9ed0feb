#include "scan_source3.hpp"

#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "bag_scans.hpp"
#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/pcd.hpp"
#include "sparse_nav/ros/cloud3_conversions.hpp"
#include "sparse_nav/ros/conversions.hpp"

namespace sparse_nav::offline {
namespace {

namespace fs = std::filesystem;
namespace conv = ros_conversions;

/// The *.pcd files of dir, sorted by name.
std::vector<std::string> listPcdFiles(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw core::InputError(dir + ": neither a directory of .pcd files nor a rosbag");
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    // A broken link named *.pcd is kept: reading it then names it in the error.
    std::error_code entry_ec;
    if (entry.path().extension() == ".pcd" && !entry.is_directory(entry_ec))
      files.push_back(entry.path().string());
  }
  if (ec) throw core::InputError(dir + ": " + ec.message());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw core::InputError(dir + ": no .pcd files");
  return files;
}

class PcdFolder : public Scan3Source {
 public:
  explicit PcdFolder(const std::string& dir) : files_(listPcdFiles(dir)) {}
  std::size_t size() const override { return files_.size(); }
  std::string describe() const override { return std::to_string(files_.size()) + " PCD files"; }
  bool next(Scan3Input& out) override {
    if (index_ >= files_.size()) return false;
    const io::PcdCloud cloud = io::readPcd(files_[index_++]);
    out = Scan3Input();
    out.input_points = cloud.points.size();
    out.points.reserve(cloud.points.size());
    for (const Eigen::Vector3f& p : cloud.points) {
      if (p.allFinite())
        out.points.emplace_back(p.cast<double>());
      else
        ++out.non_finite;
    }
    return true;
  }

 private:
  std::vector<std::string> files_;
  std::size_t index_ = 0;
};

std::string withoutSlash(const std::string& name) {
  return !name.empty() && name[0] == '/' ? name.substr(1) : name;
}

class CloudBag : public Scan3Source {
 public:
  CloudBag(const std::string& path, const std::string& wanted) : path_(path) {
    try {
      bag_.open(path, rosbag::bagmode::Read);
      topic_ = chooseTopic(wanted);
      view_ = std::make_unique<rosbag::View>(bag_, [t = topic_](const rosbag::ConnectionInfo* c) {
        return withoutSlash(c->topic) == withoutSlash(t);
      });
      it_ = view_->begin();
    } catch (const rosbag::BagException& e) {
      throw core::InputError(path + ": not a readable rosbag: " + e.what());
    }
  }
  std::size_t size() const override { return view_->size(); }
  std::string describe() const override { return "bag topic " + topic_; }
  bool next(Scan3Input& out) override {
    if (it_ == view_->end()) return false;
    sensor_msgs::PointCloud2::ConstPtr msg;
    try {
      msg = it_->instantiate<sensor_msgs::PointCloud2>();
      ++it_;
    } catch (const rosbag::BagException& e) {
      throw core::InputError(path_ + ": " + e.what());
    }
    ++read_;
    if (!msg) throw core::InputError(path_ + ": cloud " + std::to_string(read_) + " unreadable");
    out = Scan3Input();
    std::string error;
    if (!conv::fromPointCloud2Xyz(*msg, out.points, &out.non_finite, &error))
      throw core::InputError(path_ + ": cloud " + std::to_string(read_) + " on " + topic_ + ": " +
                             error);
    out.input_points = out.points.size() + out.non_finite;
    out.stamp = conv::toSeconds(msg->header.stamp);
    return true;
  }

 private:
  /// `wanted` when it holds PointCloud2, else the first PointCloud2 topic in name order.
  std::string chooseTopic(const std::string& wanted) {
    rosbag::View all(bag_);
    std::map<std::string, std::string> types;  // topic -> type, in name order
    for (const rosbag::ConnectionInfo* c : all.getConnections()) types[c->topic] = c->datatype;
    std::string list;
    for (const auto& [t, type] : types) list += (list.empty() ? "" : ", ") + t + " (" + type + ")";
    if (list.empty()) list = "nothing";
    const std::string kCloud = "sensor_msgs/PointCloud2";
    if (!wanted.empty()) {
      for (const auto& [t, type] : types) {
        if (withoutSlash(t) != withoutSlash(wanted)) continue;
        if (type != kCloud)
          throw core::InputError(path_ + ": topic '" + t + "' holds " + type + ", not " + kCloud);
        return t;
      }
      throw core::InputError(path_ + ": no topic '" + wanted + "' (the bag has: " + list + ")");
    }
    for (const auto& [t, type] : types)
      if (type == kCloud) return t;
    throw core::InputError(path_ + ": no " + kCloud + " topic (the bag has: " + list + ")");
  }

  std::string path_, topic_;
  rosbag::Bag bag_;
  std::unique_ptr<rosbag::View> view_;
  rosbag::View::iterator it_;
  std::size_t read_ = 0;
};

}  // namespace

std::unique_ptr<Scan3Source> openScans3(const std::string& path, const std::string& topic) {
  std::error_code ec;
  if (!fs::is_directory(path, ec) && looksLikeRosbag(path))
    return std::make_unique<CloudBag>(path, topic);
  if (!topic.empty()) throw core::InputError("--topic is for bags only; " + path + " is not one");
  return std::make_unique<PcdFolder>(path);
}

}  // namespace sparse_nav::offline
