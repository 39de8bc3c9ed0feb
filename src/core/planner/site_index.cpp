#include "core/planner/site_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sparse_nav/core/planner/voronoi_diagram.hpp"

namespace sparse_nav::core {
namespace {
constexpr double kMaxCells = 4.0e6;
}

SiteIndex::SiteIndex(const std::vector<Eigen::Vector2d>& sites, double cell) {
  if (sites.empty()) return;
  double x0 = sites[0].x(), y0 = sites[0].y(), x1 = x0, y1 = y0;
  for (const auto& p : sites) {
    x0 = std::min(x0, p.x());
    y0 = std::min(y0, p.y());
    x1 = std::max(x1, p.x());
    y1 = std::max(y1, p.y());
  }
  cell_ = cell > 0.0 ? cell : 1.0;
  while (((x1 - x0) / cell_ + 1.0) * ((y1 - y0) / cell_ + 1.0) > kMaxCells) cell_ *= 2.0;
  inv_cell_ = 1.0 / cell_;
  origin_x_ = x0;
  origin_y_ = y0;
  width_ = static_cast<int>(std::floor((x1 - x0) * inv_cell_)) + 1;
  height_ = static_cast<int>(std::floor((y1 - y0) * inv_cell_)) + 1;
  const std::size_t cells = static_cast<std::size_t>(width_) * height_;
  std::vector<std::uint32_t> cell_of(sites.size());
  offsets_.assign(cells + 1, 0);
  for (std::size_t i = 0; i < sites.size(); ++i) {
    const int cx = std::min(width_ - 1, static_cast<int>((sites[i].x() - x0) * inv_cell_));
    const int cy = std::min(height_ - 1, static_cast<int>((sites[i].y() - y0) * inv_cell_));
    cell_of[i] = static_cast<std::uint32_t>(cy) * width_ + cx;
    ++offsets_[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) offsets_[c + 1] += offsets_[c];
  sites_.resize(sites.size());
  std::vector<std::uint32_t> fill(offsets_.begin(), offsets_.end() - 1);
  for (std::size_t i = 0; i < sites.size(); ++i) sites_[fill[cell_of[i]]++] = sites[i];
}

template <typename Visit>
void SiteIndex::forCellsInBox(double x0, double y0, double x1, double y1, Visit&& visit) const {
  const double fx0 = std::floor((x0 - origin_x_) * inv_cell_);
  const double fy0 = std::floor((y0 - origin_y_) * inv_cell_);
  const double fx1 = std::floor((x1 - origin_x_) * inv_cell_);
  const double fy1 = std::floor((y1 - origin_y_) * inv_cell_);
  if (!(fx1 >= 0.0 && fy1 >= 0.0 && fx0 < width_ && fy0 < height_)) return;
  const int cx0 = static_cast<int>(std::max(fx0, 0.0));
  const int cy0 = static_cast<int>(std::max(fy0, 0.0));
  const int cx1 = static_cast<int>(std::min(fx1, width_ - 1.0));
  const int cy1 = static_cast<int>(std::min(fy1, height_ - 1.0));
  for (int cy = cy0; cy <= cy1; ++cy)
    for (int cx = cx0; cx <= cx1; ++cx) {
      const std::size_t c = static_cast<std::size_t>(cy) * width_ + cx;
      for (std::uint32_t k = offsets_[c]; k < offsets_[c + 1]; ++k)
        if (!visit(sites_[k])) return;
    }
}

double SiteIndex::nearestDistance(const Eigen::Vector2d& p) const {
  if (sites_.empty()) return std::numeric_limits<double>::infinity();
  // Rings of cells around p's cell; ring k's cells are all farther than (k - 1) cells from p.
  const double fx = std::floor((p.x() - origin_x_) * inv_cell_);
  const double fy = std::floor((p.y() - origin_y_) * inv_cell_);
  const double gap_x = std::max({0.0, -fx, fx - (width_ - 1)});
  const double gap_y = std::max({0.0, -fy, fy - (height_ - 1)});
  if (!std::isfinite(gap_x) || !std::isfinite(gap_y))
    return std::numeric_limits<double>::infinity();
  double best2 = std::numeric_limits<double>::infinity();
  const int k0 = static_cast<int>(std::max(gap_x, gap_y));
  const int k_max = k0 + width_ + height_ + 1;
  for (int k = k0; k <= k_max; ++k) {
    const double reach = std::max(0, k - 1) * cell_;
    if (best2 <= reach * reach) break;
    const double r = k * cell_;
    const double cx = origin_x_ + (fx + 0.5) * cell_, cy = origin_y_ + (fy + 0.5) * cell_;
    // The ring as four strips of the box of half-size k cells (the box minus ring k-1).
    const auto visit = [&](const Eigen::Vector2d& s) {
      best2 = std::min(best2, (s - p).squaredNorm());
      return true;
    };
    const double h = 0.25 * cell_;  // keeps box edges inside the intended cells
    if (k == 0) {
      forCellsInBox(cx - h, cy - h, cx + h, cy + h, visit);
      continue;
    }
    forCellsInBox(cx - r - h, cy + r - h, cx + r + h, cy + r + h, visit);  // top row
    forCellsInBox(cx - r - h, cy - r - h, cx + r + h, cy - r + h, visit);  // bottom row
    forCellsInBox(cx - r - h, cy - r + cell_ - h, cx - r + h, cy + r - cell_ + h, visit);  // left
    forCellsInBox(cx + r - h, cy - r + cell_ - h, cx + r + h, cy + r - cell_ + h, visit);  // right
  }
  return std::sqrt(best2);
}

template <typename Reach, typename Visit>
void SiteIndex::forCellsNearSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                    Reach&& reach, Visit&& visit) const {
  // The box around the segment, minus the cells whose centre is farther from the segment than
  // reach + half a cell diagonal: a long diagonal segment then costs cells along it, not its
  // whole bounding box. `reach` may shrink during the visit (segmentClearance).
  const double r0 = reach();
  const double half_diagonal = 0.7072 * cell_;
  const double fx0 = std::floor((std::min(a.x(), b.x()) - r0 - origin_x_) * inv_cell_);
  const double fy0 = std::floor((std::min(a.y(), b.y()) - r0 - origin_y_) * inv_cell_);
  const double fx1 = std::floor((std::max(a.x(), b.x()) + r0 - origin_x_) * inv_cell_);
  const double fy1 = std::floor((std::max(a.y(), b.y()) + r0 - origin_y_) * inv_cell_);
  if (!(fx1 >= 0.0 && fy1 >= 0.0 && fx0 < width_ && fy0 < height_)) return;
  const int cx0 = static_cast<int>(std::max(fx0, 0.0));
  const int cy0 = static_cast<int>(std::max(fy0, 0.0));
  const int cx1 = static_cast<int>(std::min(fx1, width_ - 1.0));
  const int cy1 = static_cast<int>(std::min(fy1, height_ - 1.0));
  const Eigen::Vector2d d = b - a;
  for (int cy = cy0; cy <= cy1; ++cy) {
    // The part of the segment within reach of this row, widened by reach: its x range.
    const double band0 = origin_y_ + cy * cell_ - r0, band1 = origin_y_ + (cy + 1) * cell_ + r0;
    double t0 = 0.0, t1 = 1.0;
    if (std::abs(d.y()) > 1e-12) {
      const double ta = (band0 - a.y()) / d.y(), tb = (band1 - a.y()) / d.y();
      t0 = std::max(0.0, std::min(ta, tb));
      t1 = std::min(1.0, std::max(ta, tb));
      if (t0 > t1) continue;
    } else if (a.y() < band0 || a.y() > band1) {
      continue;
    }
    const double xa = a.x() + t0 * d.x(), xb = a.x() + t1 * d.x();
    const int rx0 = std::max(
        cx0, static_cast<int>(std::floor((std::min(xa, xb) - r0 - origin_x_) * inv_cell_)));
    const int rx1 = std::min(
        cx1, static_cast<int>(std::floor((std::max(xa, xb) + r0 - origin_x_) * inv_cell_)));
    for (int cx = rx0; cx <= rx1; ++cx) {
      const std::size_t c = static_cast<std::size_t>(cy) * width_ + cx;
      if (offsets_[c] == offsets_[c + 1]) continue;
      const Eigen::Vector2d centre(origin_x_ + (cx + 0.5) * cell_, origin_y_ + (cy + 0.5) * cell_);
      if (pointSegmentDistance(centre, a, b) > reach() + half_diagonal) continue;
      for (std::uint32_t k = offsets_[c]; k < offsets_[c + 1]; ++k)
        if (!visit(sites_[k])) return;
    }
  }
}

double SiteIndex::segmentClearance(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                   double upper) const {
  if (sites_.empty() || !(upper > 0.0)) return std::max(upper, 0.0);
  double best = upper;
  forCellsNearSegment(
      a, b, [&] { return best; },
      [&](const Eigen::Vector2d& s) {
        best = std::min(best, pointSegmentDistance(s, a, b));
        return true;
      });
  return best;
}

double SiteIndex::nearestSiteToSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                       double upper, Eigen::Vector2d* site) const {
  if (sites_.empty() || !(upper > 0.0)) return std::max(upper, 0.0);
  double best = upper;
  forCellsNearSegment(
      a, b, [&] { return best; },
      [&](const Eigen::Vector2d& s) {
        const double d = pointSegmentDistance(s, a, b);
        if (d < best) {
          best = d;
          if (site) *site = s;
        }
        return true;
      });
  return best;
}

bool SiteIndex::segmentIsClear(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double r) const {
  bool clear = true;
  const double r2 = r * r;
  forCellsNearSegment(
      a, b, [r] { return r; },
      [&](const Eigen::Vector2d& s) {
        if ((s - closestPointOnSegment(s, a, b)).squaredNorm() < r2) clear = false;
        return clear;
      });
  return clear;
}

}  // namespace sparse_nav::core
