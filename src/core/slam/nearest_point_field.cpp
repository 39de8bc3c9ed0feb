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
  return {};
}

NearestPointField::NearestPointField(const Config& config)
    : config_(config),
      inv_res_(1.0 / config.resolution),
      radius_cells_(static_cast<int>(std::ceil(config.radius / config.resolution))),
      inv_two_sigma2_(1.0 / (2.0 * config.score_sigma * config.score_sigma)),
      nearest_(config.resolution, -1, 128),
      scores_(config.resolution, 0, 0),
      coarse_scores_(config.resolution * kCoarseFactor, 0, 64) {}

void NearestPointField::reserve(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  if (!lo.allFinite() || !hi.allFinite() || (hi - lo).minCoeff() < 0.0 ||
      (hi - lo).maxCoeff() * inv_res_ > 1e5)
    return;
  const int r = radius_cells_;
  const int x0 = GrowingGrid<std::int32_t>::globalCell(lo.x(), inv_res_) - r;
  const int y0 = GrowingGrid<std::int32_t>::globalCell(lo.y(), inv_res_) - r;
  const int x1 = GrowingGrid<std::int32_t>::globalCell(hi.x(), inv_res_) + r;
  const int y1 = GrowingGrid<std::int32_t>::globalCell(hi.y(), inv_res_) + r;
  nearest_.ensureGlobal(x0, y0, x1, y1);
  if (!config_.with_scores) return;
  scores_.ensureGlobal(nearest_.minX(), nearest_.minY(), nearest_.minX() + nearest_.width() - 1,
                       nearest_.minY() + nearest_.height() - 1);
  coarse_scores_.ensureGlobal(floorDiv(x0), floorDiv(y0), floorDiv(x1), floorDiv(y1));
}

bool NearestPointField::discInGrid(const Eigen::Vector2d& p, int& gx, int& gy) const {
  if (!p.allFinite() || nearest_.width() == 0) return false;
  gx = GrowingGrid<std::int32_t>::globalCell(p.x(), inv_res_);
  gy = GrowingGrid<std::int32_t>::globalCell(p.y(), inv_res_);
  const int r = radius_cells_;
  // addPoint grew the grids over a point's disc when the point came; a disc outside them (never
  // added) has nothing to change.
  return gx - r >= nearest_.minX() && gy - r >= nearest_.minY() &&
         gx + r < nearest_.minX() + nearest_.width() &&
         gy + r < nearest_.minY() + nearest_.height();
}

void NearestPointField::clearDisc(const Eigen::Vector2d& p, std::int32_t index) {
  int gx = 0, gy = 0;
  if (!discInGrid(p, gx, gy)) return;
  forEachCellInDisc(p, gx, gy, [&](int x, int y, double, double, double, double, double) {
    std::int32_t& n = nearest_.refGlobalUnchecked(x, y);
    if (n == index) n = -1;
    if (config_.with_scores) {
      scores_.refGlobalUnchecked(x, y) = 0;
      coarse_scores_.refGlobalUnchecked(floorDiv(x), floorDiv(y)) = 0;
    }
  });
}

void NearestPointField::renameIndex(const Eigen::Vector2d& p, std::int32_t from, std::int32_t to) {
  int gx = 0, gy = 0;
  if (!discInGrid(p, gx, gy)) return;
  forEachCellInDisc(p, gx, gy, [&](int x, int y, double, double, double, double, double) {
    std::int32_t& n = nearest_.refGlobalUnchecked(x, y);
    if (n == from) n = to;
  });
}

void NearestPointField::clear() {
  nearest_.clear();
  scores_.clear();
  coarse_scores_.clear();
}

}  // namespace sparse_nav::core
