#include "core/planner/edge_index.hpp"

#include <tsl/robin_set.h>

#include <algorithm>
#include <cmath>
#include <queue>

#include "sparse_nav/core/planner/voronoi_diagram.hpp"

namespace sparse_nav::core {
namespace {
constexpr double kMaxCells = 4.0e6;
}

EdgeIndex::EdgeIndex(const PlannerGraph& graph) {
  const auto& vs = graph.vertices();
  const auto& es = graph.edges();
  if (es.empty()) return;
  double x0 = vs[es[0].u].x(), y0 = vs[es[0].u].y(), x1 = x0, y1 = y0, total = 0.0;
  for (const auto& e : es) {
    for (int v : {e.u, e.v}) {
      x0 = std::min(x0, vs[v].x());
      y0 = std::min(y0, vs[v].y());
      x1 = std::max(x1, vs[v].x());
      y1 = std::max(y1, vs[v].y());
    }
    total += e.length;
  }
  // A few mean edge lengths per cell keeps both the cell lists and the per-edge cell count small.
  cell_ = std::clamp(3.0 * total / es.size(), 0.05, 5.0);
  while (((x1 - x0) / cell_ + 1.0) * ((y1 - y0) / cell_ + 1.0) > kMaxCells) cell_ *= 2.0;
  inv_cell_ = 1.0 / cell_;
  origin_x_ = x0;
  origin_y_ = y0;
  width_ = static_cast<int>(std::floor((x1 - x0) * inv_cell_)) + 1;
  height_ = static_cast<int>(std::floor((y1 - y0) * inv_cell_)) + 1;
  // The cells an edge passes through: the boxes of pieces no longer than a cell (so a long
  // diagonal edge costs cells along it, not its whole bounding box), deduplicated.
  std::vector<std::uint32_t> cells;
  const auto cellsOf = [&](const PlannerGraph::Edge& e) {
    cells.clear();
    const Eigen::Vector2d& a = vs[e.u];
    const Eigen::Vector2d& b = vs[e.v];
    const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() * inv_cell_)));
    for (int i = 0; i < pieces; ++i) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / pieces);
      const Eigen::Vector2d q = a + (b - a) * (static_cast<double>(i + 1) / pieces);
      const auto cell = [&](double v, double origin, int size) {
        return std::clamp(static_cast<int>(std::floor((v - origin) * inv_cell_)), 0, size - 1);
      };
      const int cx0 = cell(std::min(p.x(), q.x()), x0, width_);
      const int cx1 = cell(std::max(p.x(), q.x()), x0, width_);
      const int cy0 = cell(std::min(p.y(), q.y()), y0, height_);
      const int cy1 = cell(std::max(p.y(), q.y()), y0, height_);
      for (int cy = cy0; cy <= cy1; ++cy)
        for (int cx = cx0; cx <= cx1; ++cx)
          cells.push_back(static_cast<std::uint32_t>(cy) * width_ + cx);
    }
    if (pieces > 1) {  // neighbouring pieces share cells
      std::sort(cells.begin(), cells.end());
      cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    }
  };
  // (cell, edge) pairs in one pass, then a counting sort by cell.
  std::vector<std::pair<std::uint32_t, int>> pairs;
  pairs.reserve(2 * es.size());
  offsets_.assign(static_cast<std::size_t>(width_) * height_ + 1, 0);
  for (std::size_t k = 0; k < es.size(); ++k) {
    cellsOf(es[k]);
    for (std::uint32_t c : cells) {
      ++offsets_[c + 1];
      pairs.emplace_back(c, static_cast<int>(k));
    }
  }
  for (std::size_t c = 0; c + 1 < offsets_.size(); ++c) offsets_[c + 1] += offsets_[c];
  edges_.resize(offsets_.back());
  std::vector<std::uint32_t> fill(offsets_.begin(), offsets_.end() - 1);
  for (const auto& [c, k] : pairs) edges_[fill[c]++] = k;
}

void EdgeIndex::visitByDistance(
    const PlannerGraph& graph, const Eigen::Vector2d& p, double max_distance,
    const std::function<bool(int, double, const Eigen::Vector2d&)>& visit) const {
  if (edges_.empty() || !std::isfinite(p.x()) || !std::isfinite(p.y())) return;
  const auto& vs = graph.vertices();
  const auto& es = graph.edges();
  const double fx = std::floor((p.x() - origin_x_) * inv_cell_);
  const double fy = std::floor((p.y() - origin_y_) * inv_cell_);
  const double gap = std::max({0.0, -fx, fx - (width_ - 1), -fy, fy - (height_ - 1)});
  if ((gap - 1.0) * cell_ > max_distance) return;
  const int k0 = static_cast<int>(gap);
  // The ring that reaches the grid's farthest cell is the last one; in doubles first, since
  // max_distance may be +inf (no cap).
  const double far_x = std::max(fx, (width_ - 1) - fx), far_y = std::max(fy, (height_ - 1) - fy);
  const int k_max = static_cast<int>(
      std::min(std::max(far_x, far_y) + 1.0, std::ceil(max_distance * inv_cell_) + 1.0));

  struct Candidate {
    double distance;
    int edge;
    Eigen::Vector2d point;
    bool operator>(const Candidate& o) const { return distance > o.distance; }
  };
  std::priority_queue<Candidate, std::vector<Candidate>, std::greater<Candidate>> heap;
  tsl::robin_set<int> seen;
  const auto addCell = [&](long cx, long cy) {
    if (cx < 0 || cy < 0 || cx >= width_ || cy >= height_) return;
    const std::size_t c = static_cast<std::size_t>(cy) * width_ + cx;
    for (std::uint32_t k = offsets_[c]; k < offsets_[c + 1]; ++k) {
      const int e = edges_[k];
      if (!seen.insert(e).second) continue;
      const Eigen::Vector2d q = closestPointOnSegment(p, vs[es[e].u], vs[es[e].v]);
      const double d = (q - p).norm();
      if (d <= max_distance) heap.push({d, e, q});
    }
  };
  const long ix = static_cast<long>(fx), iy = static_cast<long>(fy);
  for (int k = 0; k <= k_max; ++k) {
    if (k >= k0) {
      if (k == 0) {
        addCell(ix, iy);
      } else {
        // The ring's cells inside the grid only (a ring can be mostly outside it).
        const long x0 = std::max(ix - k, 0L), x1 = std::min<long>(ix + k, width_ - 1);
        const long y0 = std::max(iy - k + 1, 0L), y1 = std::min<long>(iy + k - 1, height_ - 1);
        for (long x = x0; x <= x1; ++x) {
          addCell(x, iy - k);
          addCell(x, iy + k);
        }
        for (long y = y0; y <= y1; ++y) {
          addCell(ix - k, y);
          addCell(ix + k, y);
        }
      }
    }
    // Every edge within k cells of p has now been seen: hand those over, nearest first.
    const double settled = k == k_max ? max_distance : k * cell_;
    while (!heap.empty() && heap.top().distance <= settled) {
      const Candidate c = heap.top();
      heap.pop();
      if (!visit(c.edge, c.distance, c.point)) return;
    }
  }
}

}  // namespace sparse_nav::core
