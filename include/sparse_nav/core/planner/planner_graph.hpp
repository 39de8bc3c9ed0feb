#pragma once
// The planning graph of the Voronoi planner: merged Voronoi vertices and the kept edges in
// compressed adjacency form, plus A* (f = g + h, Hart, Nilsson & Raphael 1968) on a binary heap.
// Built once per map version; searches take extra virtual nodes (start, goal and the points where
// they join split edges) without touching the graph, so they can run concurrently.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace sparse_nav::core {

class PlannerGraph {
 public:
  struct Edge {
    int u = 0, v = 0;
    double length = 0.0;     ///< Euclidean (m)
    double clearance = 0.0;  ///< exact minimum clearance along the edge (m)
  };
  struct Neighbour {
    int vertex = 0;
    int edge = 0;
  };

  PlannerGraph() = default;
  /// `edges` index into `vertices`; self-loops are dropped, parallel edges kept.
  PlannerGraph(std::vector<Eigen::Vector2d> vertices, const std::vector<Edge>& edges);

  const std::vector<Eigen::Vector2d>& vertices() const { return vertices_; }
  const std::vector<Edge>& edges() const { return edges_; }
  std::size_t vertexCount() const { return vertices_.size(); }
  std::size_t edgeCount() const { return edges_.size(); }
  /// Neighbours of v: [begin, end) of the adjacency array.
  const Neighbour* neighboursBegin(int v) const { return adjacency_.data() + offsets_[v]; }
  const Neighbour* neighboursEnd(int v) const { return adjacency_.data() + offsets_[v + 1]; }
  /// Connected-component label of each vertex (0, 1, ...).
  int component(int v) const { return component_[v]; }

 private:
  std::vector<Eigen::Vector2d> vertices_;
  std::vector<Edge> edges_;
  std::vector<std::uint32_t> offsets_;  ///< size vertexCount() + 1
  std::vector<Neighbour> adjacency_;
  std::vector<int> component_;
};

/// An edge to or between virtual nodes (ids >= graph.vertexCount()) for one search.
struct VirtualEdge {
  int u = 0, v = 0;
  double length = 0.0;
};

struct GraphPath {
  bool found = false;
  double cost = 0.0;          ///< sum of edge lengths (m)
  std::vector<int> vertices;  ///< source, ..., target (graph or virtual ids)
  /// edges[i] took vertices[i] to vertices[i + 1]: a graph edge index k >= 0, or -1 - j for
  /// extra[j].
  std::vector<int> edges;
};

/// A* from `source` to `target` over the graph plus `extra` edges. `positions` gives the
/// coordinates of virtual node graph.vertexCount() + i; the heuristic is the Euclidean distance
/// to the target (admissible and consistent because every edge length is at least the Euclidean
/// distance of its ends), so the first time the target is popped its cost is optimal.
/// `edge_scale`, when not empty (one factor >= 1 per graph edge), multiplies the graph edges'
/// lengths: the search for an alternative route penalises the edges of the first one. Factors
/// >= 1 keep the heuristic consistent; GraphPath::cost is then the scaled cost.
GraphPath aStar(const PlannerGraph& graph, int source, int target,
                const std::vector<VirtualEdge>& extra = {},
                const std::vector<Eigen::Vector2d>& positions = {},
                const std::vector<double>& edge_scale = {});

}  // namespace sparse_nav::core
