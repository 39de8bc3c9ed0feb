#include "sparse_nav/io/map_server_snapshot.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/core/slam/sparse_point_map.hpp"
#include "sparse_nav/io/map_file.hpp"

namespace sparse_nav::io {
namespace {

constexpr std::uint8_t kFreeCount = 10;  // "observed free" this often

bool isFree(const MapServerMap& m, int x, int y) {
  if (x < 0 || y < 0 || x >= m.width || y >= m.height) return false;
  return isFreeOccupancy(m.at(x, y));
}

}  // namespace

core::MapSnapshot snapshotFromMapServer(const MapServerMap& m, double eps_d, double free_resolution,
                                        double normal_radius) {
  const double c = std::cos(m.origin_yaw), s = std::sin(m.origin_yaw);
  const auto centre = [&](int x, int y) {
    const double u = (x + 0.5) * m.resolution, v = (y + 0.5) * m.resolution;
    return Eigen::Vector2d(m.origin_x + c * u - s * v, m.origin_y + s * u + c * v);
  };
  // 1. Wall surface cells, thinned by the eps_d rule (row order: deterministic).
  core::SparsePointMap2::Config config;
  config.eps_d = eps_d;
  core::SparsePointMap2 points(config);
  std::vector<Eigen::Vector2d> free_sides;  // per kept point: towards its free neighbours
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      if (!isOccupiedOccupancy(m.at(x, y))) continue;
      Eigen::Vector2d towards_free = Eigen::Vector2d::Zero();
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if ((dx != 0 || dy != 0) && isFree(m, x + dx, y + dy))
            towards_free += Eigen::Vector2d(c * dx - s * dy, s * dx + c * dy);
      if (towards_free.isZero()) continue;
      const Eigen::Vector2d p = centre(x, y);
      if (points.insert(p, p, Eigen::Vector2d::Zero(), 0)) free_sides.push_back(towards_free);
    }
  if (points.empty())
    throw core::InputError(m.image_path + ": no occupied cell next to free space: nothing to " +
                           "localize against");

  // 2. Normals: the direction of least spread of the neighbours, facing the free side.
  core::MapSnapshot snap;
  snap.eps_d = eps_d;
  snap.free_resolution = free_resolution;
  snap.keyframes.push_back({0, 0.0, core::Pose2()});
  std::vector<std::uint32_t> near;
  for (std::uint32_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d p = points.point(i).position;
    near.clear();
    points.radiusSearch(p, normal_radius, near);
    Eigen::Vector2d normal = Eigen::Vector2d::Zero();
    if (near.size() >= 3) {
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      for (const auto j : near) mean += points.point(j).position;
      mean /= static_cast<double>(near.size());
      Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
      for (const auto j : near) {
        const Eigen::Vector2d d = points.point(j).position - mean;
        cov += d * d.transpose();
      }
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
      normal = es.eigenvectors().col(0);
      if (normal.dot(free_sides[i]) < 0.0) normal = -normal;
    }
    core::MapSnapshot::Point q;
    q.x = q.local_x = p.x();
    q.y = q.local_y = p.y();
    q.normal_x = static_cast<float>(normal.x());
    q.normal_y = static_cast<float>(normal.y());
    snap.points.push_back(q);
  }

  // 3. Free space: every free cell's centre marks the free-space cell it falls in.
  double lo_x = std::numeric_limits<double>::infinity(), lo_y = lo_x, hi_x = -lo_x, hi_y = -lo_x;
  for (const int cx : {0, m.width})
    for (const int cy : {0, m.height}) {
      const double u = cx * m.resolution, v = cy * m.resolution;
      const double wx = m.origin_x + c * u - s * v, wy = m.origin_y + s * u + c * v;
      lo_x = std::min(lo_x, wx), hi_x = std::max(hi_x, wx);
      lo_y = std::min(lo_y, wy), hi_y = std::max(hi_y, wy);
    }
  snap.free_origin_x = std::floor(lo_x / free_resolution) * free_resolution;
  snap.free_origin_y = std::floor(lo_y / free_resolution) * free_resolution;
  snap.free_width =
      static_cast<std::uint32_t>(std::ceil((hi_x - snap.free_origin_x) / free_resolution));
  snap.free_height =
      static_cast<std::uint32_t>(std::ceil((hi_y - snap.free_origin_y) / free_resolution));
  snap.free_cells.assign(static_cast<std::size_t>(snap.free_width) * snap.free_height, 0);
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      if (!isFree(m, x, y)) continue;
      const Eigen::Vector2d p = centre(x, y);
      const auto i = static_cast<long>(std::floor((p.x() - snap.free_origin_x) / free_resolution));
      const auto j = static_cast<long>(std::floor((p.y() - snap.free_origin_y) / free_resolution));
      if (i < 0 || j < 0 || i >= static_cast<long>(snap.free_width) ||
          j >= static_cast<long>(snap.free_height))
        continue;
      snap.free_cells[static_cast<std::size_t>(j) * snap.free_width + static_cast<std::size_t>(i)] =
          kFreeCount;
    }
  return snap;
}

core::MapSnapshot loadLocalizationMap(const std::string& path, double eps_d,
                                      double free_resolution) {
  if (isMapFile(path)) return loadMap(path);
  return snapshotFromMapServer(readMapServerMap(path), eps_d, free_resolution);
}

}  // namespace sparse_nav::io
