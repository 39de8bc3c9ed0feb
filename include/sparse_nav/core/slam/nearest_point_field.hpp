#pragma once
// A dense lookup of "which map point is nearest to this cell, and how far" within a fixed radius
// of the map points, plus a smooth match score per cell for the correlative search.
//
// It is updated incrementally when a point is inserted (a disc of cells is stamped), so a scan
// matcher's correspondence query is one array read instead of a hash-grid search. This is the
// 2D fast path; SparsePointMap's own nearest() stays the exact, dimension-generic query.
//
// The grids are tiled (tiled_grid.hpp): a tile exists only where some point's disc reaches, so
// the field's memory follows the map's points, not its bounding box. The coarse grid keeps the
// bounding-box view of a dense grid (the relocalizer's search extent).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "sparse_nav/core/common/tiled_grid.hpp"
#include "sparse_nav/core/slam/nearest_index_grid.hpp"

namespace sparse_nav::core {

struct NearestPointFieldConfig {
  double resolution = 0.05;   ///< cell edge (m)
  double radius = 0.6;        ///< cells farther than this from every point stay empty (m)
  double score_sigma = 0.12;  ///< score = exp(-d^2 / (2 sigma^2)), scaled to 0..255
  /// A point added with a normal scores as a piece of wall of +-this length along the wall (d is
  /// the distance to that segment), so that a sparse wall (points eps_D apart) scores as a
  /// continuous line rather than a row of bumps whose period a search can alias on. 0: points.
  double segment_half_length = 0.0;
  /// false: the nearest-point lookup only (for ICP), without the score grids of the
  /// correlative search, which are most of the cost of adding a point.
  bool with_scores = true;
  /// false: no field at all (addPoint changes nothing; needs with_scores false). For a map
  /// built at known poses and only written out (the offline tool's rebuilt map): the eps_D
  /// insertion rule is the point map's own hash grid, nothing there reads the field (the
  /// campus log's rebuilt map: 27 MB of nearest indices). The Mapper then refuses scans to
  /// register (Mapper::registerPoints).
  bool with_nearest = true;
  std::string validate() const;
};

class NearestPointField {
 public:
  using Config = NearestPointFieldConfig;

  explicit NearestPointField(const Config& config = Config());

  const Config& config() const { return config_; }
  /// Records map point `index` at position p. `positions` holds every point added so far,
  /// by index (the map's storage), to compare distances against the current nearest. `normal`
  /// (unit, or zero when unknown) shapes its score (see segment_half_length).
  template <typename PositionOf>
  void addPoint(const Eigen::Vector2d& p, std::int32_t index, PositionOf&& position_of,
                const Eigen::Vector2d& normal = Eigen::Vector2d::Zero());
  void clear();
  /// Forgets map point `index` at p: cells whose nearest it was become empty, and every score
  /// within config().radius of p is zeroed. The caller then re-adds the map points within
  /// 2 * radius + 2 * resolution of p (addPoint), which restores exactly what others gave there.
  void clearDisc(const Eigen::Vector2d& p, std::int32_t index);
  /// Cells within radius of p whose nearest point is `from` now name `to` (the map moved the
  /// point at p from index `from` to `to`).
  void renameIndex(const Eigen::Vector2d& p, std::int32_t from, std::int32_t to);

  /// Nearest map point index for the cell containing p, or -1.
  std::int32_t nearestIndex(const Eigen::Vector2d& p) const {
    return nearest_.atGlobal(TiledGrid<std::int32_t>::globalCell(p.x(), inv_res_),
                             TiledGrid<std::int32_t>::globalCell(p.y(), inv_res_));
  }

  /// The nearest point index per cell (2 bytes a cell: nearest_index_grid.hpp).
  const NearestIndexGrid& nearest() const { return nearest_; }
  /// Match score per cell (0..255) for the fine correlative search.
  const TiledGrid<std::uint8_t>& scores() const { return scores_; }
  /// Scores max-pooled over `kCoarseFactor` x `kCoarseFactor` fine cells, for the coarse search.
  const TiledGrid<std::uint8_t>& coarseScores() const { return coarse_scores_; }
  static constexpr int kCoarseFactor = 2;
  std::size_t memoryBytes() const {
    return nearest_.memoryBytes() + scores_.memoryBytes() + coarse_scores_.memoryBytes();
  }

 private:
  /// p's cell (gx, gy); false when addPoint would have refused p (nothing to change).
  bool cellOfPoint(const Eigen::Vector2d& p, int& gx, int& gy) const;
  static int floorDiv(int v) {
    return v >= 0 ? v / kCoarseFactor : -((-v + kCoarseFactor - 1) / kCoarseFactor);
  }
  /// Calls f(x, y, cx, cy, dx, dy, d2) for every cell (x, y) whose centre (cx, cy) lies within
  /// config().radius of p (dx, dy, d2: centre minus p, squared distance); (gx, gy) is p's cell.
  template <typename F>
  void forEachCellInDisc(const Eigen::Vector2d& p, int gx, int gy, F&& f) const {
    const double res = config_.resolution;
    const double r2max = config_.radius * config_.radius;
    const int r = radius_cells_;
    for (int y = gy - r; y <= gy + r; ++y) {
      const double cy = (y + 0.5) * res;
      const double dy = cy - p.y();
      for (int x = gx - r; x <= gx + r; ++x) {
        const double cx = (x + 0.5) * res;
        const double dx = cx - p.x();
        const double d2 = dx * dx + dy * dy;
        if (d2 <= r2max) f(x, y, cx, cy, dx, dy, d2);
      }
    }
  }
  /// Cell (x, y) at centre (cx, cy) takes point `index` (d2 from the centre) unless its current
  /// nearest point is at least as close.
  template <typename PositionOf>
  static void claimCell(NearestIndexGrid::Cursor& nearest, int x, int y, double cx, double cy,
                        double d2, std::int32_t index, PositionOf& position_of) {
    const std::int32_t n = nearest.get(x, y);
    if (n >= 0) {
      const Eigen::Vector2d q = position_of(n);
      if ((q.x() - cx) * (q.x() - cx) + (q.y() - cy) * (q.y() - cy) <= d2) return;
    }
    nearest.set(x, y, index);
  }
  std::uint8_t scoreOf(double squared_distance) const {
    return static_cast<std::uint8_t>(
        std::lround(255.0 * std::exp(-squared_distance * inv_two_sigma2_)));
  }

  Config config_;
  double inv_res_;
  int radius_cells_;
  double inv_two_sigma2_;
  NearestIndexGrid nearest_;  ///< nearest map point per cell, -1 when none
  TiledGrid<std::uint8_t> scores_;
  TiledGrid<std::uint8_t> coarse_scores_;
};

template <typename PositionOf>
void NearestPointField::addPoint(const Eigen::Vector2d& p, std::int32_t index,
                                 PositionOf&& position_of, const Eigen::Vector2d& normal) {
  if (!config_.with_nearest || !p.allFinite() || std::abs(p.x()) * inv_res_ > 1e8 ||
      std::abs(p.y()) * inv_res_ > 1e8)
    return;
  const int gx = TiledGrid<std::int32_t>::globalCell(p.x(), inv_res_);
  const int gy = TiledGrid<std::int32_t>::globalCell(p.y(), inv_res_);
  const int r = radius_cells_;
  nearest_.ensureGlobal(gx - r, gy - r, gx + r, gy + r);  // the bounding-box views only
  NearestIndexGrid::Cursor nearest(nearest_);
  if (!config_.with_scores) {  // the nearest-point lookup alone
    forEachCellInDisc(p, gx, gy,
                      [&](int x, int y, double cx, double cy, double, double, double d2) {
                        claimCell(nearest, x, y, cx, cy, d2, index, position_of);
                      });
    return;
  }
  scores_.setWindow(nearest_.window());
  coarse_scores_.ensureGlobal(floorDiv(gx - r), floorDiv(gy - r), floorDiv(gx + r),
                              floorDiv(gy + r));
  TileWriter<std::uint8_t> fine_scores(scores_), coarse_scores(coarse_scores_);
  const double half_length = config_.segment_half_length;
  const bool segment = half_length > 0.0 && normal.allFinite() && normal.squaredNorm() > 0.5;
  // The front end's hot path: the loop written out (as a lambda it measured ~5 % slower).
  const double res = config_.resolution;
  const double r2max = config_.radius * config_.radius;
  for (int y = gy - r; y <= gy + r; ++y) {
    const double cy = (y + 0.5) * res;
    const double dy = cy - p.y();
    for (int x = gx - r; x <= gx + r; ++x) {
      const double cx = (x + 0.5) * res;
      const double dx = cx - p.x();
      const double d2 = dx * dx + dy * dy;
      if (d2 > r2max) continue;
      double score_d2 = d2;
      if (segment) {
        const double across = normal.x() * dx + normal.y() * dy;
        const double along = std::abs(normal.x() * dy - normal.y() * dx);
        const double beyond = std::max(0.0, along - half_length);
        score_d2 = across * across + beyond * beyond;
      }
      const std::uint8_t score = scoreOf(score_d2);
      std::uint8_t& fine = fine_scores.ref(x, y);
      if (score > fine) fine = score;
      std::uint8_t& coarse = coarse_scores.ref(floorDiv(x), floorDiv(y));
      if (score > coarse) coarse = score;
      claimCell(nearest, x, y, cx, cy, d2, index, position_of);
    }
  }
}

}  // namespace sparse_nav::core
