#include "core/planner/path_shortcut.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sparse_nav/core/planner/voronoi_diagram.hpp"

namespace sparse_nav::core {
namespace {
/// Bisection steps per point and sweep of pullTaut: the move is found to 1/16 of the way.
constexpr int kPullBisections = 4;
}  // namespace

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

std::vector<Eigen::Vector2d> densifyPath(const std::vector<Eigen::Vector2d>& path,
                                         double max_step) {
  if (path.size() < 2 || !(max_step > 0.0)) return path;
  std::vector<Eigen::Vector2d> out{path.front()};
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector2d d = path[i] - path[i - 1];
    const int pieces = static_cast<int>(std::ceil(d.norm() / max_step));
    for (int k = 1; k < pieces; ++k)
      out.emplace_back(path[i - 1] + d * (static_cast<double>(k) / pieces));
    out.push_back(path[i]);
  }
  return out;
}

std::vector<Eigen::Vector2d> pullTaut(std::vector<Eigen::Vector2d> path, const SegmentTest& visible,
                                      int sweeps) {
  for (int sweep = 0; sweep < sweeps && path.size() > 2; ++sweep) {
    // A midpoint on every segment: a corner that cannot move alone (a bend that needs two
    // corners, e.g. around a round obstacle) gets a new point beside it that can.
    std::vector<Eigen::Vector2d> split{path.front()};
    for (std::size_t i = 1; i < path.size(); ++i) {
      split.emplace_back(0.5 * (path[i - 1] + path[i]));
      split.push_back(path[i]);
    }
    path.swap(split);
    bool moved = false;
    std::vector<Eigen::Vector2d> out{path.front()};
    for (std::size_t i = 1; i + 1 < path.size(); ++i) {
      const Eigen::Vector2d& a = out.back();  // already moved
      const Eigen::Vector2d& c = path[i + 1];
      const Eigen::Vector2d& b = path[i];
      const Eigen::Vector2d t = closestPointOnSegment(b, a, c);
      Eigen::Vector2d kept = b;
      if ((t - b).squaredNorm() <= 1e-18) {  // on the chord already (the shortcut drops it)
        out.push_back(b);
        continue;
      }
      // All the way if possible, else bisect between the last visible and the first blocked
      // fraction (visibility need not be monotone in the fraction; every kept one is tested).
      const auto fits = [&](double alpha) {
        const Eigen::Vector2d q = b + alpha * (t - b);
        return visible(a, q) && visible(q, c);
      };
      double good = 0.0, bad = 1.0;
      if (fits(1.0)) {
        good = 1.0;
      } else {
        for (int k = 0; k < kPullBisections; ++k) {
          const double mid = 0.5 * (good + bad);
          (fits(mid) ? good : bad) = mid;
        }
      }
      if (good > 0.0) {
        kept = b + good * (t - b);
        moved = true;
      }
      out.push_back(kept);
    }
    out.push_back(path.back());
    path = shortcutPath(out, visible);
    if (!moved) break;
  }
  return path;
}

double pathLength(const std::vector<Eigen::Vector2d>& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

double pathDistance(const std::vector<Eigen::Vector2d>& path,
                    const std::vector<Eigen::Vector2d>& points) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < path.size(); ++i)
    for (const auto& q : points)
      best = std::min(best, pointSegmentDistance(q, path[i - 1], path[i]));
  return best;
}

}  // namespace sparse_nav::core
