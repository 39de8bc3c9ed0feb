#include "sparse_nav/io/pcd.hpp"

#include <charconv>
#include <cmath>

#include "sparse_nav/io/atomic_file.hpp"

namespace sparse_nav::io {
namespace {

void appendFloat(std::string& out, float v) {
  if (std::isnan(v)) {
    out += "nan";  // PCL writes and reads invalid points as nan
    return;
  }
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v);
  out.append(buffer, result.ptr);
}

}  // namespace

std::string formatPcd(const std::vector<Eigen::Vector3f>& points) {
  const std::string n = std::to_string(points.size());
  std::string out =
      "# .PCD v0.7 - Point Cloud Data file format\n"
      "VERSION 0.7\n"
      "FIELDS x y z\n"
      "SIZE 4 4 4\n"
      "TYPE F F F\n"
      "COUNT 1 1 1\n"
      "WIDTH " +
      n +
      "\n"
      "HEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS " +
      n +
      "\n"
      "DATA ascii\n";
  out.reserve(out.size() + points.size() * 36);
  for (const auto& p : points) {
    appendFloat(out, p.x());
    out += ' ';
    appendFloat(out, p.y());
    out += ' ';
    appendFloat(out, p.z());
    out += '\n';
  }
  return out;
}

void writePcd(const std::string& path, const std::vector<Eigen::Vector3f>& points) {
  writeFileAtomically(path, formatPcd(points));
}

}  // namespace sparse_nav::io
