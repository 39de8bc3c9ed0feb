// nav_benchmark's clearance of the true world (world_clearance.hpp).

#include "world_clearance.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace sparse_nav {
namespace {

/// Exact squared Euclidean distance transform, 1D pass (Felzenszwalb & Huttenlocher 2012).
void edt1d(const std::vector<double>& f, std::vector<double>& d, int n) {
  std::vector<int> v(n);
  std::vector<double> z(n + 1);
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  for (int q = 1; q < n; ++q) {
    auto meet = [&](int a) { return ((f[q] + q * q) - (f[a] + a * a)) / (2.0 * q - 2.0 * a); };
    double s = meet(v[k]);
    while (s <= z[k]) {  // z[0] = -inf ends the loop
      --k;
      s = meet(v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    d[q] = (q - v[k]) * (q - v[k]) + f[v[k]];
  }
}

}  // namespace

Clearance::Clearance(const io::MapServerMap& m)
    : w(m.width), h(m.height), res(m.resolution), ox(m.origin_x), oy(m.origin_y) {
  const double inf = 1e20;
  std::vector<double> grid(static_cast<std::size_t>(w) * h);
  free.resize(grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i) {
    free[i] = m.occupancy[i] >= 0 && m.occupancy[i] <= 25;
    grid[i] = free[i] ? inf : 0.0;
  }
  std::vector<double> f(std::max(w, h)), d(std::max(w, h));
  for (int x = 0; x < w; ++x) {
    for (int y = 0; y < h; ++y) f[y] = grid[static_cast<std::size_t>(y) * w + x];
    edt1d(f, d, h);
    for (int y = 0; y < h; ++y) grid[static_cast<std::size_t>(y) * w + x] = d[y];
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) f[x] = grid[static_cast<std::size_t>(y) * w + x];
    edt1d(f, d, w);
    for (int x = 0; x < w; ++x) grid[static_cast<std::size_t>(y) * w + x] = d[x];
  }
  // Outside the image is an obstacle (the simulator's world ends in a wall there): the nearest
  // outside cell centre bounds the clearance too.
  dist.resize(grid.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const int border = std::min(std::min(x + 1, w - x), std::min(y + 1, h - y));
      dist[i] = std::min(std::sqrt(grid[i]), static_cast<double>(border)) * res;
    }
}

bool Clearance::reachable(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double radius,
                          const Eigen::Vector2d* disc, double disc_radius) const {
  int ax, ay, bx, by;
  if (!cell(a.x(), a.y(), ax, ay) || !cell(b.x(), b.y(), bx, by)) return false;
  auto ok = [&](int x, int y) {
    if (!(x >= 0 && y >= 0 && x < w && y < h &&
          dist[static_cast<std::size_t>(y) * w + x] >= radius))
      return false;
    if (!disc) return true;
    const Eigen::Vector2d c(ox + (x + 0.5) * res, oy + (y + 0.5) * res);
    return (c - *disc).norm() - disc_radius >= radius;
  };
  if (!ok(ax, ay) || !ok(bx, by)) return false;
  std::vector<std::uint8_t> seen(dist.size(), 0);
  std::queue<std::pair<int, int>> q;
  q.push({ax, ay});
  seen[static_cast<std::size_t>(ay) * w + ax] = 1;
  while (!q.empty()) {
    const auto [x, y] = q.front();
    q.pop();
    if (x == bx && y == by) return true;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = x + dx, ny = y + dy;
        if ((dx || dy) && ok(nx, ny) && !seen[static_cast<std::size_t>(ny) * w + nx]) {
          seen[static_cast<std::size_t>(ny) * w + nx] = 1;
          q.push({nx, ny});
        }
      }
  }
  return false;
}

double Clearance::routeLength(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                              double radius) const {
  const double inf = std::numeric_limits<double>::infinity();
  int ax, ay, bx, by;
  if (!cell(a.x(), a.y(), ax, ay) || !cell(b.x(), b.y(), bx, by)) return inf;
  auto index = [&](int x, int y) { return static_cast<std::size_t>(y) * w + x; };
  if (dist[index(ax, ay)] < radius || dist[index(bx, by)] < radius) return inf;
  std::vector<double> cost(dist.size(), inf);
  using Entry = std::pair<double, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  cost[index(ax, ay)] = 0.0;
  open.push({0.0, index(ax, ay)});
  const std::size_t goal = index(bx, by);
  while (!open.empty()) {
    const auto [c, i] = open.top();
    open.pop();
    if (c > cost[i]) continue;
    if (i == goal) return c * res;
    const int x = static_cast<int>(i % w), y = static_cast<int>(i / w);
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = x + dx, ny = y + dy;
        if (!(dx || dy) || nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
        const std::size_t n = index(nx, ny);
        if (dist[n] < radius) continue;
        const double next = c + ((dx && dy) ? M_SQRT2 : 1.0);
        if (next < cost[n]) {
          cost[n] = next;
          open.push({next, n});
        }
      }
  }
  return inf;
}

}  // namespace sparse_nav
