#include "sparse_nav/core/slam/nearest_point_field.hpp"

#include <cmath>

namespace sparse_nav::core {

std::string NearestPointFieldConfig::validate() const {
  if (!(resolution > 0.0) || resolution > 1.0)
    return "field resolution must be in (0, 1] m, got " + std::to_string(resolution);
  if (!(radius >= resolution) || radius > 5.0)
    return "field radius must be in [resolution, 5] m, got " + std::to_string(radius);
  if (!(score_sigma > 0.0) || score_sigma > radius)
    return "score_sigma must be in (0, radius] m, got " + std::to_string(score_sigma);
  if (!(segment_half_length >= 0.0) || segment_half_length > radius)
    return "segment_half_length must be in [0, radius] m, got " +
           std::to_string(segment_half_length);
  if (with_scores && !with_nearest) return "field with_scores needs with_nearest";
  return {};
}

NearestPointField::NearestPointField(const Config& config)
    : config_(config),
      inv_res_(1.0 / config.resolution),
      radius_cells_(static_cast<int>(std::ceil(config.radius / config.resolution))),
      inv_two_sigma2_(1.0 / (2.0 * config.score_sigma * config.score_sigma)),
      nearest_(config.resolution, 128),
      scores_(config.resolution, 0, 0),
      coarse_scores_(config.resolution * kCoarseFactor, 0, 64) {}

bool NearestPointField::cellOfPoint(const Eigen::Vector2d& p, int& gx, int& gy) const {
  // The points addPoint refuses (never stamped) have nothing to change.
  if (!p.allFinite() || std::abs(p.x()) * inv_res_ > 1e8 || std::abs(p.y()) * inv_res_ > 1e8)
    return false;
  gx = TiledGrid<std::int32_t>::globalCell(p.x(), inv_res_);
  gy = TiledGrid<std::int32_t>::globalCell(p.y(), inv_res_);
  return true;
}

// Cells in no tile hold the empty values already: only existing tiles change.
void NearestPointField::clearDisc(const Eigen::Vector2d& p, std::int32_t index) {
  int gx = 0, gy = 0;
  if (!cellOfPoint(p, gx, gy)) return;
  forEachCellInDisc(p, gx, gy, [&](int x, int y, double, double, double, double, double) {
    nearest_.replaceIfHolds(x, y, index, -1);
    if (config_.with_scores) {
      if (std::uint8_t* s = scores_.findGlobal(x, y)) *s = 0;
      if (std::uint8_t* c = coarse_scores_.findGlobal(floorDiv(x), floorDiv(y))) *c = 0;
    }
  });
}

void NearestPointField::renameIndex(const Eigen::Vector2d& p, std::int32_t from, std::int32_t to) {
  int gx = 0, gy = 0;
  if (!cellOfPoint(p, gx, gy)) return;
  forEachCellInDisc(p, gx, gy, [&](int x, int y, double, double, double, double, double) {
    nearest_.replaceIfHolds(x, y, from, to);
  });
}

void NearestPointField::clear() {
  nearest_.clear();
  scores_.clear();
  coarse_scores_.clear();
}

}  // namespace sparse_nav::core
