#pragma once
// nav_benchmark's view of the true world: the clearance of every cell to the nearest wall (exact
// Euclidean distance transform) and a grid search for "reachable at this clearance".

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "sparse_nav/io/map_server_map.hpp"

namespace sparse_nav {

/// Distance (m) from every cell centre to the nearest obstacle cell centre (occupied, unknown or
/// outside the image).
struct Clearance {
  int w = 0, h = 0;
  double res = 0.0, ox = 0.0, oy = 0.0;
  std::vector<double> dist;
  std::vector<std::uint8_t> free;

  explicit Clearance(const io::MapServerMap& m);
  bool cell(double x, double y, int& cx, int& cy) const {
    cx = static_cast<int>(std::floor((x - ox) / res));
    cy = static_cast<int>(std::floor((y - oy) / res));
    return cx >= 0 && cy >= 0 && cx < w && cy < h;
  }
  double at(double x, double y) const {
    int cx, cy;
    return cell(x, y, cx, cy) ? dist[static_cast<std::size_t>(cy) * w + cx] : 0.0;
  }
  /// 8-connected search over cells with clearance >= radius (from the walls and, when given,
  /// from a disc of disc_radius at disc).
  bool reachable(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double radius,
                 const Eigen::Vector2d* disc = nullptr, double disc_radius = 0.0) const;
  /// Length (m) of the shortest 8-connected cell path from a to b over cells with clearance
  /// >= radius (Dijkstra; diagonal steps sqrt(2) cells); +inf when there is none.
  double routeLength(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double radius) const;
};

}  // namespace sparse_nav
