#include "core/planner/chain_graph.hpp"

#include <algorithm>
#include <limits>

namespace sparse_nav::core {

ChainGraph::ChainGraph(const PlannerGraph& full) {
  const int n = static_cast<int>(full.vertexCount());
  const auto& edges = full.edges();
  std::vector<int> junction(n, -1);
  std::vector<Eigen::Vector2d> junction_positions;
  const auto degree = [&](int v) {
    return static_cast<int>(full.neighboursEnd(v) - full.neighboursBegin(v));
  };
  const auto makeJunction = [&](int v) {
    junction[v] = static_cast<int>(junction_positions.size());
    junction_positions.push_back(full.vertices()[v]);
  };
  for (int v = 0; v < n; ++v)
    if (degree(v) != 2) makeJunction(v);

  chain_of_.assign(edges.size(), -1);
  index_of_.assign(edges.size(), -1);
  // Walks from junction vertex `from` along edge `first` to the next junction.
  const auto walk = [&](int from, int first) {
    Chain c;
    c.vertices.push_back(from);
    c.prefix.push_back(0.0);
    int v = from, e = first;
    const int id = static_cast<int>(chains_.size());
    while (true) {
      chain_of_[e] = id;
      index_of_[e] = static_cast<int>(c.edges.size());
      c.edges.push_back(e);
      v = edges[e].u == v ? edges[e].v : edges[e].u;
      c.vertices.push_back(v);
      c.prefix.push_back(c.prefix.back() + edges[e].length);
      if (junction[v] >= 0) break;
      int next = -1;  // the other edge of a degree-2 vertex
      for (const auto* it = full.neighboursBegin(v); it != full.neighboursEnd(v); ++it)
        if (it->edge != e) next = it->edge;
      e = next;
    }
    c.a = junction[from];
    c.b = junction[v];
    chains_.push_back(std::move(c));
  };
  for (int v = 0; v < n; ++v) {
    if (junction[v] < 0) continue;
    for (const auto* it = full.neighboursBegin(v); it != full.neighboursEnd(v); ++it)
      if (chain_of_[it->edge] < 0) walk(v, it->edge);
  }
  // Pure cycles of degree-2 vertices: one of their vertices becomes a junction.
  for (std::size_t e = 0; e < edges.size(); ++e)
    if (chain_of_[e] < 0) {
      makeJunction(edges[e].u);
      walk(edges[e].u, static_cast<int>(e));
    }

  std::vector<PlannerGraph::Edge> graph_edges;
  for (std::size_t k = 0; k < chains_.size(); ++k) {
    const Chain& c = chains_[k];
    if (c.a == c.b) continue;  // a loop never shortens a path; it stays for connections only
    double clearance = std::numeric_limits<double>::infinity();
    for (int e : c.edges) clearance = std::min(clearance, edges[e].clearance);
    graph_edges.push_back({c.a, c.b, c.length(), clearance});
    graph_edge_chain_.push_back(static_cast<int>(k));
  }
  graph_ = PlannerGraph(std::move(junction_positions), graph_edges);
}

}  // namespace sparse_nav::core
