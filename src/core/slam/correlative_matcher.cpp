#include "sparse_nav/core/slam/correlative_matcher.hpp"

#include <algorithm>
#include <cmath>

namespace sparse_nav::core {
namespace {

struct Candidate {
  Pose2 pose;
  double mean = 0.0;   ///< mean score 0..1
  double value = 0.0;  ///< mean minus penalties
};

/// Scores every (yaw, cell shift) in the window on `grid`; keeps the `keep` best by value.
void scoreWindow(const std::vector<Eigen::Vector2d>& points, const TiledGrid<std::uint8_t>& grid,
                 const Pose2& center, int n, int n_yaw, double yaw_step, const Pose2& prior,
                 const CorrelativeConfig& config, std::size_t keep, std::vector<Candidate>& best,
                 long& evaluated) {
  using Grid = TiledGrid<std::uint8_t>;
  const double res = grid.resolution();
  const double inv_res = 1.0 / res;
  const int side = 2 * n + 1;
  const double norm = 1.0 / (255.0 * static_cast<double>(points.size()));
  std::vector<std::uint32_t> acc(static_cast<std::size_t>(side) * side);
  for (int k = -n_yaw; k <= n_yaw; ++k) {
    const double yaw = center.yaw + k * yaw_step;
    const double c = std::cos(yaw), s = std::sin(yaw);
    std::fill(acc.begin(), acc.end(), 0u);
    for (const auto& p : points) {
      const double wx = c * p.x() - s * p.y() + center.x;
      const double wy = s * p.x() + c * p.y() + center.y;
      const int gx = static_cast<int>(std::floor(wx * inv_res)) - n;  // the window's corner
      const int gy = static_cast<int>(std::floor(wy * inv_res)) - n;
      const int tx0 = Grid::tileOf(gx), ty0 = Grid::tileOf(gy);
      if (tx0 == Grid::tileOf(gx + side - 1) && ty0 == Grid::tileOf(gy + side - 1)) {
        // The whole window in one tile (mostly): contiguous rows of a fixed length.
        const std::uint8_t* tile = grid.tile(tx0, ty0);
        if (!tile) continue;  // no tile: adds 0
        const std::uint8_t* row = tile + Grid::offsetOf(gx, gy);
        std::uint32_t* a = acc.data();
        for (int sy = 0; sy < side; ++sy, row += Grid::kTileSize, a += side)
          for (int sx = 0; sx < side; ++sx) a[sx] += row[sx];
        continue;
      }
      // The window's part in each tile it spans: contiguous rows, no bounds checks; a part in
      // no tile adds 0.
      for (int ty = Grid::tileOf(gy); ty <= Grid::tileOf(gy + side - 1); ++ty) {
        const int y0 = std::max(gy, ty * Grid::kTileSize);
        const int y1 = std::min(gy + side, (ty + 1) * Grid::kTileSize);
        for (int tx = Grid::tileOf(gx); tx <= Grid::tileOf(gx + side - 1); ++tx) {
          const std::uint8_t* tile = grid.tile(tx, ty);
          if (!tile) continue;
          const int x0 = std::max(gx, tx * Grid::kTileSize);
          const int cols = std::min(gx + side, (tx + 1) * Grid::kTileSize) - x0;
          for (int y = y0; y < y1; ++y) {
            const std::uint8_t* row = tile + Grid::offsetOf(x0, y);
            std::uint32_t* a = acc.data() + static_cast<std::size_t>(y - gy) * side + (x0 - gx);
            for (int sx = 0; sx < cols; ++sx) a[sx] += row[sx];
          }
        }
      }
    }
    for (int sy = 0; sy < side; ++sy) {
      for (int sx = 0; sx < side; ++sx) {
        Candidate cand;
        cand.pose =
            Pose2(center.x + (sx - n) * res, center.y + (sy - n) * res, normalizeAngle(yaw));
        cand.mean = acc[static_cast<std::size_t>(sy) * side + sx] * norm;
        cand.value =
            cand.mean -
            config.translation_penalty * std::hypot(cand.pose.x - prior.x, cand.pose.y - prior.y) -
            config.rotation_penalty * std::abs(normalizeAngle(cand.pose.yaw - prior.yaw));
        if (best.size() < keep) {
          best.push_back(cand);
        } else {
          auto worst = std::min_element(
              best.begin(), best.end(),
              [](const Candidate& a, const Candidate& b) { return a.value < b.value; });
          if (cand.value > worst->value) *worst = cand;
        }
      }
    }
    evaluated += static_cast<long>(side) * side;
  }
}

}  // namespace

std::string CorrelativeConfig::validate() const {
  if (!(fine_yaw_step > 1e-5) || fine_yaw_step > 0.2)
    return "search fine_yaw_step must be in (1e-5, 0.2] rad";
  if (!(coarse_yaw_step >= fine_yaw_step) || coarse_yaw_step > 0.5)
    return "search coarse_yaw_step must be in [fine_yaw_step, 0.5] rad";
  if (coarse_candidates < 1 || coarse_candidates > 100)
    return "search coarse_candidates must be in [1, 100]";
  if (!(translation_penalty >= 0.0) || !(rotation_penalty >= 0.0))
    return "search penalties must be >= 0";
  return {};
}

CorrelativeResult correlativeSearch(const std::vector<Eigen::Vector2d>& coarse_points,
                                    const std::vector<Eigen::Vector2d>& fine_points,
                                    const NearestPointField& field, const Pose2& prior,
                                    const SearchWindow& window, const CorrelativeConfig& config) {
  CorrelativeResult result;
  result.pose = prior;
  if (coarse_points.empty() || fine_points.empty() || field.scores().empty()) return result;

  // Coarse level.
  const TiledGrid<std::uint8_t>& coarse = field.coarseScores();
  const double coarse_res = coarse.resolution();
  std::vector<Candidate> coarse_best;
  const int n_coarse = static_cast<int>(std::ceil(window.xy / coarse_res));
  const int n_yaw_coarse = static_cast<int>(std::ceil(window.yaw / config.coarse_yaw_step));
  // Coarse cells are aligned to the global grid, so shift the centre onto a cell corner of the
  // prior's own cell offset: candidates are prior + k * coarse_res.
  scoreWindow(coarse_points, coarse, prior, n_coarse, n_yaw_coarse, config.coarse_yaw_step, prior,
              config, static_cast<std::size_t>(config.coarse_candidates), coarse_best,
              result.candidates);

  // Fine level around each coarse maximum: +-1 coarse cell, +-1 coarse yaw step.
  const TiledGrid<std::uint8_t>& fine = field.scores();
  const int n_fine = static_cast<int>(std::ceil(coarse_res / fine.resolution()));
  const int n_yaw_fine = static_cast<int>(std::ceil(config.coarse_yaw_step / config.fine_yaw_step));
  std::vector<Candidate> fine_best;
  for (const Candidate& c : coarse_best)
    scoreWindow(fine_points, fine, c.pose, n_fine, n_yaw_fine, config.fine_yaw_step, prior, config,
                1, fine_best, result.candidates);
  const auto best =
      std::max_element(fine_best.begin(), fine_best.end(),
                       [](const Candidate& a, const Candidate& b) { return a.value < b.value; });
  if (best != fine_best.end()) {
    result.pose = best->pose;
    result.score = best->mean;
  }
  return result;
}

}  // namespace sparse_nav::core
