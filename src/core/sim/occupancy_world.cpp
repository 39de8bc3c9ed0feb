#include "sparse_nav/core/sim/occupancy_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sparse_nav::core::sim {

std::string OccupancyWorld::validate() const {
  if (width <= 0 || height <= 0) return "width and height must be > 0";
  if (!(std::isfinite(resolution) && resolution > 0.0)) return "resolution must be > 0";
  if (!std::isfinite(origin_x) || !std::isfinite(origin_y)) return "origin must be finite";
  if (occupied.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height))
    return "occupied has " + std::to_string(occupied.size()) + " cells, expected width * height";
  return "";
}

bool OccupancyWorld::cellOccupied(int cx, int cy) const {
  if (cx < 0 || cy < 0 || cx >= width || cy >= height) return true;
  return occupied[static_cast<std::size_t>(cy) * static_cast<std::size_t>(width) + cx] != 0;
}

bool OccupancyWorld::occupiedAt(double x, double y) const {
  return cellOccupied(static_cast<int>(std::floor((x - origin_x) / resolution)),
                      static_cast<int>(std::floor((y - origin_y) / resolution)));
}

double OccupancyWorld::castRay(double x, double y, double angle, double max_range) const {
  const double inf = std::numeric_limits<double>::infinity();
  // Grid coordinates (cells), so a cell is the unit square.
  const double gx = (x - origin_x) / resolution, gy = (y - origin_y) / resolution;
  int cx = static_cast<int>(std::floor(gx)), cy = static_cast<int>(std::floor(gy));
  if (cellOccupied(cx, cy)) return 0.0;  // also outside the grid
  const double dx = std::cos(angle), dy = std::sin(angle);
  const int step_x = dx > 0 ? 1 : -1, step_y = dy > 0 ? 1 : -1;
  // Ray parameter (in cells) at the next vertical / horizontal cell boundary, and per cell.
  const double t_delta_x = std::abs(dx) > 1e-15 ? 1.0 / std::abs(dx) : inf;
  const double t_delta_y = std::abs(dy) > 1e-15 ? 1.0 / std::abs(dy) : inf;
  double t_max_x = std::abs(dx) > 1e-15 ? (dx > 0 ? cx + 1 - gx : gx - cx) * t_delta_x : inf;
  double t_max_y = std::abs(dy) > 1e-15 ? (dy > 0 ? cy + 1 - gy : gy - cy) * t_delta_y : inf;
  const double t_limit = max_range / resolution;
  while (true) {
    double t;
    if (t_max_x < t_max_y) {
      t = t_max_x;
      t_max_x += t_delta_x;
      cx += step_x;
    } else {
      t = t_max_y;
      t_max_y += t_delta_y;
      cy += step_y;
    }
    if (t > t_limit) return inf;
    // Outside the grid is an obstacle, as for collisions: the world's border is a wall.
    if (cx < 0 || cy < 0 || cx >= width || cy >= height) return t * resolution;
    if (occupied[static_cast<std::size_t>(cy) * static_cast<std::size_t>(width) + cx] != 0)
      return t * resolution;
  }
}

bool OccupancyWorld::discCollides(double x, double y, double radius) const {
  const double gx = (x - origin_x) / resolution, gy = (y - origin_y) / resolution;
  const double r = radius / resolution, r2 = r * r;
  const int x0 = static_cast<int>(std::floor(gx - r)), x1 = static_cast<int>(std::floor(gx + r));
  const int y0 = static_cast<int>(std::floor(gy - r)), y1 = static_cast<int>(std::floor(gy + r));
  for (int cy = y0; cy <= y1; ++cy) {
    for (int cx = x0; cx <= x1; ++cx) {
      if (!cellOccupied(cx, cy)) continue;
      // Closest point of the cell square to the centre.
      const double px = std::clamp(gx, static_cast<double>(cx), cx + 1.0);
      const double py = std::clamp(gy, static_cast<double>(cy), cy + 1.0);
      if ((px - gx) * (px - gx) + (py - gy) * (py - gy) < r2) return true;
    }
  }
  return false;
}

void OccupancyWorld::addDisc(double x, double y, double radius) {
  const double gx = (x - origin_x) / resolution, gy = (y - origin_y) / resolution;
  const double r = std::max(0.0, radius) / resolution;
  const auto mark = [&](int cx, int cy) {
    if (cx >= 0 && cy >= 0 && cx < width && cy < height)
      occupied[static_cast<std::size_t>(cy) * static_cast<std::size_t>(width) + cx] = 1;
  };
  mark(static_cast<int>(std::floor(gx)), static_cast<int>(std::floor(gy)));
  for (int cy = static_cast<int>(std::floor(gy - r)); cy <= static_cast<int>(std::floor(gy + r));
       ++cy)
    for (int cx = static_cast<int>(std::floor(gx - r)); cx <= static_cast<int>(std::floor(gx + r));
         ++cx) {
      const double dx = cx + 0.5 - gx, dy = cy + 0.5 - gy;
      if (dx * dx + dy * dy <= r * r) mark(cx, cy);
    }
}

void OccupancyWorld::addSegment(double x1, double y1, double x2, double y2) {
  // Steps of a quarter cell mark every cell the segment touches (4-connected: no diagonal gap
  // a ray could slip through).
  const double length = std::hypot(x2 - x1, y2 - y1);
  const int steps = std::max(1, static_cast<int>(std::ceil(4.0 * length / resolution)));
  for (int i = 0; i <= steps; ++i) {
    const double t = static_cast<double>(i) / steps;
    const int cx = static_cast<int>(std::floor((x1 + t * (x2 - x1) - origin_x) / resolution));
    const int cy = static_cast<int>(std::floor((y1 + t * (y2 - y1) - origin_y) / resolution));
    if (cx >= 0 && cy >= 0 && cx < width && cy < height)
      occupied[static_cast<std::size_t>(cy) * static_cast<std::size_t>(width) + cx] = 1;
  }
}

}  // namespace sparse_nav::core::sim
