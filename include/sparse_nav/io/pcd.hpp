#pragma once
// Point clouds in PCL's PCD format (v0.7), readable by pcl_viewer, CloudCompare and PCL.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace sparse_nav::io {

/// PCD v0.7 text of `points`: ASCII, FIELDS x y z (F, 4 bytes), WIDTH n, HEIGHT 1 (unorganized),
/// identity VIEWPOINT. Each coordinate is the shortest decimal that reads back as the same float.
std::string formatPcd(const std::vector<Eigen::Vector3f>& points);

/// formatPcd + atomic write (io/atomic_file.hpp); throws core::InputError.
void writePcd(const std::string& path, const std::vector<Eigen::Vector3f>& points);

}  // namespace sparse_nav::io
