#pragma once
// Trajectories in the TUM RGB-D format, "t x y z qx qy qz qw" per line, as read by evo and the
// TUM benchmark scripts. 2D poses go out as z = 0 and a rotation about +z.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"

namespace sparse_nav::io {

struct StampedPose {
  double stamp = 0.0;  ///< seconds
  core::Pose2 pose;
};

/// One line per pose, in order. Every number is the shortest decimal that parses back to the
/// identical double (std::to_chars, at most 17 significant digits), so t, x and y survive
/// formatTum -> readTum bit for bit; yaw goes through the quaternion (qz = sin(yaw/2),
/// qw = cos(yaw/2)) and comes back within a few ulp. Fixed "%.6f" would lose sub-micrometre
/// detail and make regression comparisons of trajectories flaky. Throws std::invalid_argument
/// for a non-finite stamp or pose (no TUM reader accepts "nan").
std::string formatTum(const std::vector<StampedPose>& poses);

/// formatTum + atomic write (io/atomic_file.hpp); throws core::InputError.
void writeTum(const std::string& path, const std::vector<StampedPose>& poses);

/// Parses TUM text; blank lines and lines starting with '#' are skipped. Yaw is the heading of
/// the (possibly 3D, possibly unnormalized) quaternion, wrapped to (-pi, pi]; z is ignored.
/// Throws core::InputError "name:line: reason" for a wrong field count, a bad or non-finite
/// number, or a zero quaternion.
std::vector<StampedPose> parseTum(const std::string& text, const std::string& name_for_errors);

/// readFileBytes + parseTum.
std::vector<StampedPose> readTum(const std::string& path);

// 6-DoF trajectories (3D mapping): the same format with z and the full quaternion.
struct StampedPose3 {
  double stamp = 0.0;  ///< seconds
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

/// As formatTum, with the full 3D pose (quaternion from the rotation, qw >= 0 not enforced).
std::string formatTum3(const std::vector<StampedPose3>& poses);
void writeTum3(const std::string& path, const std::vector<StampedPose3>& poses);
/// As parseTum (same line rules and errors); the quaternion is normalised.
std::vector<StampedPose3> parseTum3(const std::string& text, const std::string& name_for_errors);
std::vector<StampedPose3> readTum3(const std::string& path);

}  // namespace sparse_nav::io
