#include "sparse_nav/io/tum.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/atomic_file.hpp"
#include "sparse_nav/io/number_format.hpp"

namespace sparse_nav::io {

std::string formatTum(const std::vector<StampedPose>& poses) {
  std::string out;
  out.reserve(poses.size() * 96);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const StampedPose& p = poses[i];
    if (!std::isfinite(p.stamp) || !p.pose.isFinite()) {
      // TUM readers (evo, ours) reject "nan"; refuse here, where the culprit is still known.
      throw std::invalid_argument("formatTum: pose " + std::to_string(i) + " is not finite");
    }
    const double half = 0.5 * p.pose.yaw;
    out += formatDouble(p.stamp);
    out += ' ';
    out += formatDouble(p.pose.x);
    out += ' ';
    out += formatDouble(p.pose.y);
    out += " 0 0 0 ";
    out += formatDouble(std::sin(half));
    out += ' ';
    out += formatDouble(std::cos(half));
    out += '\n';
  }
  return out;
}

void writeTum(const std::string& path, const std::vector<StampedPose>& poses) {
  writeFileAtomically(path, formatTum(poses));
}

namespace {

/// Calls row(v, fail) with the 8 numbers of every pose line of TUM text; fail(why) throws
/// "name:line: why". Shared by the 2D and the 6-DoF readers so that both accept the same files.
template <typename Row>
void forEachTumRow(const std::string& text, const std::string& name_for_errors, Row&& row) {
  std::size_t line_start = 0;
  for (int line_number = 1; line_start < text.size(); ++line_number) {
    std::size_t line_end = text.find('\n', line_start);
    if (line_end == std::string::npos) line_end = text.size();
    const std::string_view line(text.data() + line_start, line_end - line_start);
    line_start = line_end + 1;
    auto fail = [&](const std::string& why) {
      throw core::InputError(name_for_errors + ":" + std::to_string(line_number) + ": " + why);
    };

    // Split on spaces, tabs and a Windows '\r'.
    double v[8];
    int fields = 0;
    std::size_t i = 0;
    for (;;) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
      if (i >= line.size()) break;
      if (fields == 0 && line[i] == '#') break;  // comment line
      std::size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
      const std::string_view token = line.substr(i, j - i);
      if (fields == 8) fail("more than 8 fields (expected 't x y z qx qy qz qw')");
      if (!parseDouble(token, v[fields]) || !std::isfinite(v[fields])) {
        fail("field " + std::to_string(fields + 1) + " is not a finite number: '" +
             std::string(token) + "'");
      }
      ++fields;
      i = j;
    }
    if (fields == 0) continue;
    if (fields != 8) {
      fail(std::to_string(fields) + " fields, expected 8 ('t x y z qx qy qz qw')");
    }
    const double norm2 = v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7];
    if (!(norm2 > 1e-12)) fail("zero quaternion");
    row(v);
  }
}

}  // namespace

std::vector<StampedPose> parseTum(const std::string& text, const std::string& name_for_errors) {
  std::vector<StampedPose> poses;
  forEachTumRow(text, name_for_errors, [&](const double* v) {
    const double qx = v[4], qy = v[5], qz = v[6], qw = v[7];
    // Heading of the rotation; this form is invariant to the quaternion's scale, so an
    // unnormalized quaternion gives the same yaw.
    const double yaw = std::atan2(2.0 * (qw * qz + qx * qy), qw * qw + qx * qx - qy * qy - qz * qz);
    poses.push_back({v[0], core::Pose2(v[1], v[2], core::normalizeAngle(yaw))});
  });
  return poses;
}

std::vector<StampedPose> readTum(const std::string& path) {
  return parseTum(readFileBytes(path), path);
}

std::string formatTum3(const std::vector<StampedPose3>& poses) {
  std::string out;
  out.reserve(poses.size() * 128);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const StampedPose3& p = poses[i];
    if (!std::isfinite(p.stamp) || !p.pose.matrix().allFinite())
      throw std::invalid_argument("formatTum3: pose " + std::to_string(i) + " is not finite");
    const Eigen::Quaterniond q(p.pose.rotation());
    const double values[8] = {p.stamp,
                              p.pose.translation().x(),
                              p.pose.translation().y(),
                              p.pose.translation().z(),
                              q.x(),
                              q.y(),
                              q.z(),
                              q.w()};
    for (int k = 0; k < 8; ++k) {
      if (k > 0) out += ' ';
      out += formatDouble(values[k]);
    }
    out += '\n';
  }
  return out;
}

void writeTum3(const std::string& path, const std::vector<StampedPose3>& poses) {
  writeFileAtomically(path, formatTum3(poses));
}

std::vector<StampedPose3> parseTum3(const std::string& text, const std::string& name_for_errors) {
  std::vector<StampedPose3> poses;
  forEachTumRow(text, name_for_errors, [&](const double* v) {
    StampedPose3 p;
    p.stamp = v[0];
    p.pose = Eigen::Isometry3d::Identity();
    p.pose.linear() = Eigen::Quaterniond(v[7], v[4], v[5], v[6]).normalized().toRotationMatrix();
    p.pose.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    poses.push_back(p);
  });
  return poses;
}

std::vector<StampedPose3> readTum3(const std::string& path) {
  return parseTum3(readFileBytes(path), path);
}

}  // namespace sparse_nav::io
