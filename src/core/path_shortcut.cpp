#include "sparse_nav/core/path_shortcut.hpp"

namespace sparse_nav::core {

std::vector<Eigen::Vector2d> shortcutPath(const std::vector<Eigen::Vector2d>& path,
                                          const SegmentTest& visible) {
  if (path.size() <= 2) return path;
  std::vector<Eigen::Vector2d> out{path.front()};
  std::size_t i = 0;
  const std::size_t last = path.size() - 1;
  while (i < last) {
    std::size_t j = i + 1;
    while (j < last && visible(path[i], path[j + 1])) ++j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

double pathLength(const std::vector<Eigen::Vector2d>& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

}  // namespace sparse_nav::core
