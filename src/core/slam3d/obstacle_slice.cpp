#include "sparse_nav/core/slam3d/obstacle_slice.hpp"

#include <cmath>
#include <stdexcept>

namespace sparse_nav::core {

std::string ObstacleSliceConfig::validate() const {
  if (!std::isfinite(min_height) || !std::isfinite(max_height))
    return "min_height and max_height must be finite, got " + std::to_string(min_height) + " and " +
           std::to_string(max_height);
  if (!(max_height > min_height))
    return "max_height (" + std::to_string(max_height) + ") must be above min_height (" +
           std::to_string(min_height) + ")";
  SparsePointMap2::Config c;
  c.eps_d = eps_d;
  if (std::string problem = c.validate(); !problem.empty()) return "slice " + problem;
  return {};
}

namespace {
SparsePointMap2::Config sliceMapConfig(const ObstacleSliceConfig& config) {
  if (const std::string problem = config.validate(); !problem.empty())
    throw std::invalid_argument("ObstacleSliceConfig: " + problem);
  SparsePointMap2::Config c;
  c.eps_d = config.eps_d;
  return c;
}
}  // namespace

ObstacleSlice::ObstacleSlice(const ObstacleSliceConfig& config)
    : config_(config), slice_(sliceMapConfig(config)) {}

std::size_t ObstacleSlice::update(const SparsePointMap3& map) {
  // A map smaller than what was seen was replaced: start over rather than skip its points.
  if (map.size() < seen_) reset();
  std::size_t added = 0;
  const Eigen::Vector2d zero = Eigen::Vector2d::Zero();
  for (; seen_ < map.size(); ++seen_) {
    const auto& p = map.point(static_cast<std::uint32_t>(seen_));
    const double z = p.position.z();
    if (z < config_.min_height || z > config_.max_height) continue;
    if (slice_.insert(p.position.head<2>(), zero, zero, p.keyframe)) ++added;
  }
  return added;
}

void ObstacleSlice::reset() {
  slice_.clear();
  seen_ = 0;
}

std::vector<Eigen::Vector2d> ObstacleSlice::points() const {
  std::vector<Eigen::Vector2d> out;
  out.reserve(slice_.size());
  for (const auto& p : slice_.points()) out.push_back(p.position);
  return out;
}

}  // namespace sparse_nav::core
