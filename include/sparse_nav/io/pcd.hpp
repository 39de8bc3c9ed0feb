#pragma once
// Point clouds in PCL's PCD format (v0.7): written as ASCII x y z, readable by pcl_viewer,
// CloudCompare and PCL; read from ASCII or binary files with any extra fields (intensity, ...).

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace sparse_nav::io {

/// PCD v0.7 text of `points`: ASCII, FIELDS x y z (F, 4 bytes), WIDTH n, HEIGHT 1 (unorganized),
/// identity VIEWPOINT. Each coordinate is the shortest decimal that reads back as the same float.
std::string formatPcd(const std::vector<Eigen::Vector3f>& points);

/// formatPcd + atomic write (io/atomic_file.hpp); throws core::InputError.
void writePcd(const std::string& path, const std::vector<Eigen::Vector3f>& points);

struct PcdCloud {
  /// x y z of every point in file order; invalid points (NaN, as PCL writes them) are kept.
  std::vector<Eigen::Vector3f> points;
  std::size_t width = 0, height = 0;
  bool binary = false;  ///< DATA binary (else ascii)
  std::vector<std::string> fields;
};

/// Parses a PCD file's bytes: any VERSION, FIELDS with x, y, z (TYPE F, SIZE 4 or 8, COUNT 1) and
/// any other fields (skipped), DATA ascii or binary. Throws core::InputError "name: reason" for
/// a missing or inconsistent header line, DATA binary_compressed (not supported), a truncated
/// body or a bad number.
PcdCloud parsePcd(const std::string& bytes, const std::string& name_for_errors);

/// readFileBytes + parsePcd.
PcdCloud readPcd(const std::string& path);

}  // namespace sparse_nav::io
