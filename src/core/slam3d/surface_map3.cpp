#include "sparse_nav/core/slam3d/surface_map3.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sparse_nav::core {
namespace {

/// A normal backed by this many neighbours is not recomputed any more: more points barely
/// change it, and recomputing every old point near each new one would cost more than ICP.
constexpr std::uint16_t kSaturatedSupport = 24;
constexpr double kMaxCell = 10.0;  ///< SparsePointMap's largest cell edge

}  // namespace

std::string SurfaceMap3Config::validate() const {
  if (!(eps_d > 0.0) || !std::isfinite(eps_d) || eps_d > 5.0)
    return "map3d eps_d must be in (0, 5] m, got " + std::to_string(eps_d);
  if (!(normal_radius >= 0.0) || !std::isfinite(normal_radius) || normal_radius > 5.0)
    return "map3d normal_radius must be in [0, 5] m (0 = automatic), got " +
           std::to_string(normal_radius);
  if (normal_radius > 0.0 && normal_radius < eps_d)
    return "map3d normal_radius must be >= eps_d (a normal needs neighbours), got " +
           std::to_string(normal_radius);
  if (min_normal_neighbors < 3 || min_normal_neighbors > 1000)
    return "map3d min_normal_neighbors must be in [3, 1000], got " +
           std::to_string(min_normal_neighbors);
  if (!(max_planarity_ratio > 0.0 && max_planarity_ratio <= 1.0))
    return "map3d max_planarity_ratio must be in (0, 1], got " +
           std::to_string(max_planarity_ratio);
  return {};
}

double SurfaceMap3Config::effectiveNormalRadius() const {
  return normal_radius > 0.0 ? normal_radius : std::max(0.5, 2.0 * eps_d);
}

namespace {

SparsePointMap3::Config checkedCell(const SurfaceMap3Config& config, double max_query_radius) {
  if (const std::string e = config.validate(); !e.empty()) throw std::invalid_argument(e);
  if (!(max_query_radius > 0.0) || !std::isfinite(max_query_radius) ||
      max_query_radius > kMaxCell / 2.0)
    throw std::invalid_argument("map3d max_query_radius must be in (0, 5] m, got " +
                                std::to_string(max_query_radius));
  SparsePointMap3::Config c;
  c.eps_d = std::min(
      kMaxCell, 2.0 * std::max({max_query_radius, config.effectiveNormalRadius(), config.eps_d}));
  return c;
}

}  // namespace

SurfaceMap3::SurfaceMap3(const SurfaceMap3Config& config, double max_query_radius)
    : config_(config), index_(checkedCell(config, max_query_radius)) {
  SparsePointMap3::Config m;
  m.eps_d = config.eps_d;
  map_ = SparsePointMap3(m);
  normal_radius_ = config.effectiveNormalRadius();
}

std::size_t SurfaceMap3::insert(const std::vector<Eigen::Vector3d>& world,
                                const std::vector<Eigen::Vector3d>& local, std::uint32_t keyframe) {
  if (world.size() != local.size())
    throw std::invalid_argument("SurfaceMap3::insert: world and local sizes differ");
  const std::size_t before = map_.size();
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < world.size(); ++i) {
    // The eps_D rule, exact, asked of the coarse grid: a radius of eps_D there touches 1 to 8
    // cells (2.7 on average) where the eps_D grid always looks up 27, and most candidates are
    // refused by a point in the first cell. The points then go into both grids.
    if (!world[i].allFinite() || index_.hasPointWithin(world[i], config_.eps_d)) continue;
    map_.insertUnchecked(world[i], local[i], zero, keyframe);
    index_.insertUnchecked(world[i], zero, zero, keyframe);
    normals_.push_back(zero);
    support_.push_back(0);
    is_dirty_.push_back(0);
  }
  // Every point near a new one may have a better normal now (the new ones included).
  std::vector<std::uint32_t> near;
  dirty_.clear();
  for (std::size_t i = before; i < map_.size(); ++i) {
    near.clear();
    index_.radiusSearch(map_.point(static_cast<std::uint32_t>(i)).position, normal_radius_, near);
    for (const std::uint32_t j : near) {
      if (is_dirty_[j] || support_[j] >= kSaturatedSupport) continue;
      is_dirty_[j] = 1;
      dirty_.push_back(j);
    }
  }
  for (const std::uint32_t j : dirty_) {
    updateNormal(j, near);
    is_dirty_[j] = 0;
  }
  return map_.size() - before;
}

void SurfaceMap3::updateNormal(std::uint32_t i, std::vector<std::uint32_t>& scratch) {
  scratch.clear();
  const Eigen::Vector3d& p = map_.point(i).position;
  index_.radiusSearch(p, normal_radius_, scratch);
  support_[i] = static_cast<std::uint16_t>(std::min<std::size_t>(scratch.size(), 65535));
  normals_[i].setZero();
  if (scratch.size() < static_cast<std::size_t>(config_.min_normal_neighbors)) return;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const std::uint32_t j : scratch) mean += map_.point(j).position;
  mean /= static_cast<double>(scratch.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const std::uint32_t j : scratch) {
    const Eigen::Vector3d d = map_.point(j).position - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  const Eigen::Vector3d ev = es.eigenvalues();  // ascending
  if (!(ev[1] > 0.0) || ev[0] > config_.max_planarity_ratio * ev[1]) return;
  const Eigen::Vector3d n = es.eigenvectors().col(0);
  if (n.allFinite() && n.norm() > 0.5) normals_[i] = n.normalized();
}

bool SurfaceMap3::nearest(const Eigen::Vector3d& q, double max_distance, Eigen::Vector3d& point,
                          Eigen::Vector3d& normal) const {
  const auto hit = index_.nearest(q, max_distance);
  if (!hit) return false;
  point = map_.point(hit->index).position;
  normal = normals_[hit->index];
  return true;
}

std::size_t SurfaceMap3::memoryBytes() const {
  const std::size_t n = map_.size();
  return 2 * n * (sizeof(SparsePointMap3::Point) + sizeof(std::uint32_t)) +
         n * (sizeof(Eigen::Vector3d) + sizeof(std::uint16_t) + 1);
}

}  // namespace sparse_nav::core
