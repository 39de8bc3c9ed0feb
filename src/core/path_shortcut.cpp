#include "sparse_nav/core/path_shortcut.hpp"

#include <algorithm>

namespace sparse_nav::core {

std::vector<Eigen::Vector2d> shortcutPath(const std::vector<Eigen::Vector2d>& path,
                                          const SegmentTest& visible) {
  if (path.size() <= 2) return path;
  std::vector<Eigen::Vector2d> out{path.front()};
  const std::size_t last = path.size() - 1;
  std::size_t i = 0;
  while (i < last) {
    // Gallop (i + 2, i + 3, i + 5, i + 9, ...) until a point is not visible, then bisect between
    // the last visible and the first blocked one. path[i + 1] is always reachable: it is the
    // path's own next segment.
    std::size_t good = i + 1, bad = last + 1, step = 1;
    while (good < last) {
      const std::size_t probe = std::min(i + 1 + step, last);
      if (!visible(path[i], path[probe])) {
        bad = probe;
        break;
      }
      good = probe;
      step *= 2;
    }
    while (bad - good > 1 && good < last) {
      const std::size_t mid = good + (bad - good) / 2;
      if (visible(path[i], path[mid]))
        good = mid;
      else
        bad = mid;
    }
    out.push_back(path[good]);
    i = good;
  }
  return out;
}

double pathLength(const std::vector<Eigen::Vector2d>& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

}  // namespace sparse_nav::core
