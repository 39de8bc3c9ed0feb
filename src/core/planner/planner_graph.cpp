#include "sparse_nav/core/planner/planner_graph.hpp"

#include <algorithm>
#include <limits>
#include <queue>
#include <stdexcept>

namespace sparse_nav::core {

PlannerGraph::PlannerGraph(std::vector<Eigen::Vector2d> vertices, const std::vector<Edge>& edges)
    : vertices_(std::move(vertices)) {
  const int n = static_cast<int>(vertices_.size());
  edges_.reserve(edges.size());
  for (const auto& e : edges) {
    if (e.u < 0 || e.v < 0 || e.u >= n || e.v >= n)
      throw std::invalid_argument("PlannerGraph: edge vertex out of range");
    if (e.u != e.v) edges_.push_back(e);
  }
  offsets_.assign(vertices_.size() + 1, 0);
  for (const auto& e : edges_) {
    ++offsets_[e.u + 1];
    ++offsets_[e.v + 1];
  }
  for (std::size_t i = 0; i < vertices_.size(); ++i) offsets_[i + 1] += offsets_[i];
  adjacency_.resize(offsets_.back());
  std::vector<std::uint32_t> fill(offsets_.begin(), offsets_.end() - 1);
  for (std::size_t k = 0; k < edges_.size(); ++k) {
    const auto& e = edges_[k];
    adjacency_[fill[e.u]++] = {e.v, static_cast<int>(k)};
    adjacency_[fill[e.v]++] = {e.u, static_cast<int>(k)};
  }
  // Components by an iterative flood fill.
  component_.assign(vertices_.size(), -1);
  int label = 0;
  std::vector<int> stack;
  for (int s = 0; s < n; ++s) {
    if (component_[s] >= 0) continue;
    component_[s] = label;
    stack.push_back(s);
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (const Neighbour* it = neighboursBegin(v); it != neighboursEnd(v); ++it)
        if (component_[it->vertex] < 0) {
          component_[it->vertex] = label;
          stack.push_back(it->vertex);
        }
    }
    ++label;
  }
}

GraphPath aStar(const PlannerGraph& graph, int source, int target,
                const std::vector<VirtualEdge>& extra,
                const std::vector<Eigen::Vector2d>& positions,
                const std::vector<double>& edge_scale) {
  const int n = static_cast<int>(graph.vertexCount());
  const int total = n + static_cast<int>(positions.size());
  GraphPath result;
  if (source < 0 || target < 0 || source >= total || target >= total) return result;
  const bool scaled = !edge_scale.empty();
  if (scaled && edge_scale.size() != graph.edgeCount())
    throw std::invalid_argument("aStar: edge_scale needs one factor per graph edge");
  const auto position = [&](int v) -> const Eigen::Vector2d& {
    return v < n ? graph.vertices()[v] : positions[v - n];
  };
  const Eigen::Vector2d goal = position(target);
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> g(total, inf);
  std::vector<int> parent(total, -1), parent_edge(total, 0);
  std::vector<char> closed(total, 0);
  // Only the few vertices an extra edge touches scan the extra list.
  std::vector<char> touched(total, 0);
  for (const auto& e : extra) {
    if (e.u < 0 || e.v < 0 || e.u >= total || e.v >= total) return result;
    touched[e.u] = touched[e.v] = 1;
  }

  // Binary heap of (f, vertex) with lazy deletion: a vertex may be queued several times; stale
  // entries (already closed) are skipped when popped.
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  g[source] = 0.0;
  open.emplace((position(source) - goal).norm(), source);
  const auto relax = [&](int from, int to, double length, int edge) {
    const double candidate = g[from] + length;
    if (candidate < g[to]) {
      g[to] = candidate;
      parent[to] = from;
      parent_edge[to] = edge;
      open.emplace(candidate + (position(to) - goal).norm(), to);
    }
  };
  while (!open.empty()) {
    const int v = open.top().second;
    open.pop();
    if (closed[v]) continue;
    closed[v] = 1;
    if (v == target) break;
    if (v < n)
      for (const auto* it = graph.neighboursBegin(v); it != graph.neighboursEnd(v); ++it)
        if (!closed[it->vertex])
          relax(v, it->vertex,
                graph.edges()[it->edge].length * (scaled ? edge_scale[it->edge] : 1.0), it->edge);
    if (!touched[v]) continue;
    for (std::size_t j = 0; j < extra.size(); ++j) {
      const auto& e = extra[j];
      const int id = -1 - static_cast<int>(j);
      if (e.u == v && !closed[e.v]) relax(v, e.v, e.length, id);
      if (e.v == v && !closed[e.u]) relax(v, e.u, e.length, id);
    }
  }
  if (!closed[target]) return result;
  result.found = true;
  result.cost = g[target];
  for (int v = target; v >= 0; v = parent[v]) {
    result.vertices.push_back(v);
    if (v != source) result.edges.push_back(parent_edge[v]);
  }
  std::reverse(result.vertices.begin(), result.vertices.end());
  std::reverse(result.edges.begin(), result.edges.end());
  return result;
}

}  // namespace sparse_nav::core
