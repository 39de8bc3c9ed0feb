#include "core/planner/funnel_path.hpp"

#include <algorithm>
#include <cmath>

namespace sparse_nav::core {

std::optional<std::vector<Portal>> channelPortals(const TriangleMesh& mesh,
                                                  const std::vector<Eigen::Vector2d>& sites,
                                                  const std::vector<Eigen::Vector2d>& polyline) {
  std::vector<Portal> out;
  if (polyline.empty() || mesh.empty()) return out;
  int t = mesh.locate(sites, polyline.front());
  if (t < 0) return std::nullopt;
  const std::size_t cap = 4 * mesh.corners.size() + 16;
  for (std::size_t k = 1; k < polyline.size(); ++k) {
    const Eigen::Vector2d& a = polyline[k - 1];
    const Eigen::Vector2d& b = polyline[k];
    for (std::size_t step = 0;; ++step) {
      if (step > cap) return std::nullopt;
      // Leave t through the edge that b lies strictly beyond and that a-b crosses (the entry
      // edge has b on its inner side, so it is never chosen again).
      const auto& c = mesh.corners[t];
      int exit = -1;
      for (int i = 0; i < 3 && exit < 0; ++i) {
        const Eigen::Vector2d& p = sites[c[(i + 1) % 3]];
        const Eigen::Vector2d& q = sites[c[(i + 2) % 3]];
        if (orientation(p, q, b) >= 0.0) continue;
        const double sp = orientation(a, b, p), sq = orientation(a, b, q);
        if ((sp <= 0.0 && sq >= 0.0) || (sp >= 0.0 && sq <= 0.0)) exit = i;
      }
      if (exit < 0) {
        // b is inside t — or on the wrong side of one edge through rounding with a-b grazing a
        // corner: then step through any edge b is beyond (a visibility step).
        for (int i = 0; i < 3 && exit < 0; ++i)
          if (orientation(sites[c[(i + 1) % 3]], sites[c[(i + 2) % 3]], b) < 0.0) exit = i;
        if (exit < 0) break;  // b is in t
      }
      const int next = mesh.neighbours[t][exit];
      if (next < 0) return std::nullopt;  // the polyline leaves the hull
      // Leaving a counter-clockwise triangle through p -> q: q is on the left of travel.
      const Portal crossing{c[(exit + 2) % 3], c[(exit + 1) % 3]};
      if (!out.empty() && out.back().left == crossing.right && out.back().right == crossing.left)
        out.pop_back();  // straight back through the edge just crossed
      else
        out.push_back(crossing);
      t = next;
    }
  }
  return out;
}

std::vector<PortalPoints> shrinkPortals(const std::vector<Portal>& portals,
                                        const std::vector<Eigen::Vector2d>& sites,
                                        double clearance) {
  std::vector<PortalPoints> out;
  out.reserve(portals.size());
  for (const Portal& p : portals) {
    const Eigen::Vector2d& l = sites[p.left];
    const Eigen::Vector2d& r = sites[p.right];
    const double length = (r - l).norm();
    if (!(length > 2.0 * clearance)) {
      const Eigen::Vector2d mid = 0.5 * (l + r);
      out.push_back({mid, mid});
      continue;
    }
    const Eigen::Vector2d u = (r - l) / length;
    out.push_back({l + clearance * u, r - clearance * u});
  }
  return out;
}

std::vector<Eigen::Vector2d> funnelPath(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                                        const std::vector<PortalPoints>& portals,
                                        std::vector<FunnelCorner>* corners) {
  if (corners) corners->clear();
  // Portal 0 is the start itself, the last one the goal.
  std::vector<PortalPoints> gates;
  gates.reserve(portals.size() + 2);
  gates.push_back({start, start});
  gates.insert(gates.end(), portals.begin(), portals.end());
  gates.push_back({goal, goal});

  std::vector<Eigen::Vector2d> path{start};
  Eigen::Vector2d apex = start, left = start, right = start;
  std::size_t left_index = 0, right_index = 0;
  const auto same = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - b).squaredNorm() < 1e-18;
  };
  const std::size_t n = gates.size();
  for (std::size_t i = 1; i < n; ++i) {
    const Eigen::Vector2d& l = gates[i].left;
    const Eigen::Vector2d& r = gates[i].right;
    // The right side tightens when the new right point is on or left of apex -> right.
    if (orientation(apex, right, r) >= 0.0) {
      if (same(apex, right) || orientation(apex, left, r) < 0.0) {
        right = r;  // still right of the left side: narrow the funnel
        right_index = i;
      } else {
        // Crossed over the left side: the left point is a corner of the path; restart there.
        apex = left;
        path.push_back(apex);
        if (corners && left_index >= 1 && left_index + 1 < n)  // not the start or goal gate
          corners->push_back({static_cast<int>(left_index) - 1, true});
        right = left;
        i = left_index;
        right_index = left_index;
        continue;
      }
    }
    // The left side tightens when the new left point is on or right of apex -> left.
    if (orientation(apex, left, l) <= 0.0) {
      if (same(apex, left) || orientation(apex, right, l) > 0.0) {
        left = l;
        left_index = i;
      } else {
        apex = right;
        path.push_back(apex);
        if (corners && right_index >= 1 && right_index + 1 < n)
          corners->push_back({static_cast<int>(right_index) - 1, false});
        left = right;
        i = right_index;
        left_index = right_index;
        continue;
      }
    }
  }
  if (!same(path.back(), goal)) path.push_back(goal);
  return path;
}

}  // namespace sparse_nav::core
