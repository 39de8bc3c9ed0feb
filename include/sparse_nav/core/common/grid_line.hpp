#pragma once
// The one line rasteriser (Bresenham) of the project: the free-space grid's rays and the
// pictures' lines.

#include <cstdlib>

namespace sparse_nav::core {

/// Visits the cells of the 8-connected line from (x0, y0) to (x1, y1) in order, calling
/// visit(x, y); the end cell too when `include_end` (a ray stops before its obstacle). The
/// caller keeps the coordinates small enough that their differences fit an int.
template <typename Visit>
void forEachLineCell(int x0, int y0, int x1, int y1, bool include_end, Visit&& visit) {
  const int dx = std::abs(x1 - x0), sx = x0 < x1 ? 1 : -1;
  const int dy = -std::abs(y1 - y0), sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  while (x0 != x1 || y0 != y1) {
    visit(x0, y0);
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x0 += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y0 += sy;
    }
  }
  if (include_end) visit(x1, y1);
}

}  // namespace sparse_nav::core
