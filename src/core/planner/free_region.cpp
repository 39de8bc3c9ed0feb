#include "core/planner/free_region.hpp"

#include <tsl/robin_map.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>

namespace sparse_nav::core {
namespace {

/// The two sites of side i of triangle t (the side opposite corner i), in counter-clockwise
/// order: first, second.
struct Side {
  int first, second;
};
Side sideOf(const TriangleMesh& mesh, int t, int i) {
  const auto& c = mesh.corners[t];
  return {c[(i + 1) % 3], c[(i + 2) % 3]};
}

bool passable(const std::vector<Eigen::Vector2d>& sites, const Side& s, double gap2) {
  return (sites[s.first] - sites[s.second]).squaredNorm() >= gap2;
}

template <typename T>
using MinHeap = std::priority_queue<T, std::vector<T>, std::greater<T>>;

}  // namespace

FreeRegion::FreeRegion(const TriangleMesh& mesh, const std::vector<Eigen::Vector2d>& sites,
                       const PlannerGraph& graph, double radius)
    : gap2_(4.0 * radius * radius) {
  buildHints(mesh, sites);
  // Union-find over passable sides, each side once from its lower-numbered triangle: the
  // triangles are read in order (the flood fill's random walk over them cost twice as much).
  const int n = static_cast<int>(mesh.corners.size());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (int t = 0; t < n; ++t)
    for (int i = 0; i < 3; ++i) {
      const int next = mesh.neighbours[t][i];
      if (next <= t || !passable(sites, sideOf(mesh, t, i), gap2_)) continue;
      const int a = find(t), b = find(next);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  region_.assign(n, -1);
  int label = 0;
  for (int t = 0; t < n; ++t) {
    const int root = find(t);
    region_[t] = root == t ? label++ : region_[root];  // a root precedes its members
  }
  // One vertex per graph component decides its region.
  for (std::size_t v = 0; v < graph.vertexCount(); ++v) {
    const int c = graph.component(static_cast<int>(v));
    if (c >= static_cast<int>(component_region_.size())) component_region_.resize(c + 1, -2);
    if (component_region_[c] == -2)
      component_region_[c] = regionOf(mesh, sites, graph.vertices()[v]);
  }
  region_has_graph_.assign(label, 0);
  for (const int r : component_region_)
    if (r >= 0) region_has_graph_[r] = 1;
}

void FreeRegion::buildHints(const TriangleMesh& mesh, const std::vector<Eigen::Vector2d>& sites) {
  if (mesh.empty() || sites.empty()) return;
  Eigen::Vector2d lo = sites[0], hi = sites[0];
  for (const auto& p : sites) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // About eight triangles per cell: a walk from the hint crosses a few triangles at most.
  const double area = std::max((hi.x() - lo.x()) * (hi.y() - lo.y()), 1e-12);
  const double triangles = static_cast<double>(mesh.corners.size());
  double cell = std::sqrt(8.0 * area / triangles);
  // A near-degenerate box (sites along a line) must not get a grid finer than its triangles.
  while (((hi.x() - lo.x()) / cell + 1.0) * ((hi.y() - lo.y()) / cell + 1.0) >
         2.0 * triangles + 16.0)
    cell *= 2.0;
  hint_inv_cell_ = 1.0 / cell;
  hint_x0_ = lo.x();
  hint_y0_ = lo.y();
  hint_width_ = static_cast<int>((hi.x() - lo.x()) * hint_inv_cell_) + 1;
  hint_height_ = static_cast<int>((hi.y() - lo.y()) * hint_inv_cell_) + 1;
  hints_.assign(static_cast<std::size_t>(hint_width_) * hint_height_, -1);
  // A triangle's first corner stands for it (cheaper than its centroid, as good a start). The
  // sites lie in the box, so the cell needs no clamping.
  for (std::size_t t = 0; t < mesh.corners.size(); ++t) {
    const Eigen::Vector2d& p = sites[mesh.corners[t][0]];
    const auto x = static_cast<std::size_t>((p.x() - hint_x0_) * hint_inv_cell_);
    const auto y = static_cast<std::size_t>((p.y() - hint_y0_) * hint_inv_cell_);
    hints_[y * hint_width_ + x] = static_cast<int>(t);
  }
  int last = 0;
  for (int& h : hints_) {
    if (h < 0) h = last;
    last = h;
  }
}

std::size_t FreeRegion::hintCell(const Eigen::Vector2d& p) const {
  const int x = static_cast<int>(
      std::clamp(std::floor((p.x() - hint_x0_) * hint_inv_cell_), 0.0, hint_width_ - 1.0));
  const int y = static_cast<int>(
      std::clamp(std::floor((p.y() - hint_y0_) * hint_inv_cell_), 0.0, hint_height_ - 1.0));
  return static_cast<std::size_t>(y) * hint_width_ + x;
}

int FreeRegion::locate(const TriangleMesh& mesh, const std::vector<Eigen::Vector2d>& sites,
                       const Eigen::Vector2d& p) const {
  if (hints_.empty() || !std::isfinite(p.x()) || !std::isfinite(p.y())) return -1;
  return mesh.locate(sites, p, hints_[hintCell(p)]);
}

int FreeRegion::regionOf(const TriangleMesh& mesh, const std::vector<Eigen::Vector2d>& sites,
                         const Eigen::Vector2d& p) const {
  const int t = locate(mesh, sites, p);
  return t < 0 ? -1 : region_[t];
}

std::optional<std::vector<Portal>> FreeRegion::channel(const TriangleMesh& mesh,
                                                       const std::vector<Eigen::Vector2d>& sites,
                                                       const Eigen::Vector2d& a,
                                                       const Eigen::Vector2d& b) const {
  const int from = locate(mesh, sites, a);
  const int to = from < 0 ? -1 : locate(mesh, sites, b);
  if (from < 0 || to < 0 || region_[from] != region_[to]) return std::nullopt;
  if (from == to) return std::vector<Portal>{};
  // A* over triangles; a triangle's position is the midpoint of the side it was entered by
  // (a for the first), so the cost is the length of the polyline through the portals'
  // midpoints and the straight-line heuristic stays consistent.
  struct Node {
    double cost = 0.0;
    Eigen::Vector2d at = Eigen::Vector2d::Zero();
    int parent = -1, side = -1;  ///< the triangle before and the side of it crossed
    bool closed = false;
  };
  tsl::robin_map<int, Node> nodes;
  using Keyed = std::pair<double, int>;
  MinHeap<Keyed> open;
  nodes[from] = {0.0, a, -1, -1, false};
  open.push({(b - a).norm(), from});
  while (!open.empty()) {
    const int t = open.top().second;
    open.pop();
    Node& node = nodes[t];
    if (node.closed) continue;
    node.closed = true;
    if (t == to) break;
    const double cost = node.cost;
    const Eigen::Vector2d at = node.at;
    for (int i = 0; i < 3; ++i) {
      const int next = mesh.neighbours[t][i];
      const Side s = sideOf(mesh, t, i);
      if (next < 0 || !passable(sites, s, gap2_)) continue;
      const Eigen::Vector2d mid = 0.5 * (sites[s.first] + sites[s.second]);
      const double g = cost + (mid - at).norm();
      auto found = nodes.find(next);
      if (found != nodes.end() && (found->second.closed || found->second.cost <= g)) continue;
      nodes[next] = {g, mid, t, i, false};
      open.push({g + (b - mid).norm(), next});
    }
  }
  const auto reached = nodes.find(to);
  if (reached == nodes.end() || !reached->second.closed) return std::nullopt;
  std::vector<Portal> portals;
  for (int t = to; nodes[t].parent >= 0; t = nodes[t].parent) {
    const Node& n = nodes[t];
    // Leaving a counter-clockwise triangle through first -> second: second is on the left.
    const Side s = sideOf(mesh, n.parent, n.side);
    portals.push_back({s.second, s.first});
  }
  std::reverse(portals.begin(), portals.end());
  return portals;
}

}  // namespace sparse_nav::core
