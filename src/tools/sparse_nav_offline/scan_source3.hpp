#pragma once
// The 3D scans of map3d, one at a time, from either input:
//   - a folder of *.pcd files in name order (io/pcd.hpp; no stamps: PCD files carry no time);
//   - a rosbag of sensor_msgs/PointCloud2 (--topic, default the first PointCloud2 topic in name
//     order), in bag order, stamped by the message headers, read with the rosbag_storage API (no
//     roscore) through the Slam3d nodelet's own conversion (ros/cloud3_conversions.hpp).
// Both give float32 coordinates as double, so the PCD folder written as a bag by pcd_to_bag maps
// to the same trajectory and map. Points stay in the scan's own frame (map3d has no tf).

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace sparse_nav::offline {

struct Scan3Input {
  std::vector<Eigen::Vector3d> points;  ///< the finite points
  std::size_t input_points = 0;         ///< all points, the non-finite ones too
  std::size_t non_finite = 0;
  std::optional<double> stamp;  ///< s; bags only
};

class Scan3Source {
 public:
  virtual ~Scan3Source() = default;
  /// Scans in the input.
  virtual std::size_t size() const = 0;
  /// The next scan; false at the end. Throws core::InputError for an unreadable scan.
  virtual bool next(Scan3Input& out) = 0;
  /// "N PCD files" or "bag topic /cloud", for messages.
  virtual std::string describe() const = 0;
};

/// A bag (recognised by its content) or a folder of PCD files. `topic` is for bags only (empty:
/// the first PointCloud2 topic). Throws core::InputError: not a folder, no .pcd files, an
/// unreadable bag, no PointCloud2 topic (the message lists the bag's topics), a topic of
/// another type.
std::unique_ptr<Scan3Source> openScans3(const std::string& path, const std::string& topic);

}  // namespace sparse_nav::offline
