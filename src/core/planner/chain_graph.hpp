#pragma once
// The planning graph with its chains contracted, for search. 95 % of a Voronoi graph's vertices
// have degree 2 (on a map_server maze 14,284 of 14,992): they only trace a corridor's midline.
// Contracting every chain of degree-2 vertices between two junctions or dead ends into one edge
// leaves a graph of junctions ~20 times smaller on which A* pops 20 times fewer vertices; the
// chains are expanded back into Voronoi vertices for the path. Shortest paths are unchanged:
// a path can only leave a chain at its ends.

#include <Eigen/Core>
#include <vector>

#include "sparse_nav/core/planner/planner_graph.hpp"

namespace sparse_nav::core {

class ChainGraph {
 public:
  struct Chain {
    std::vector<int> vertices;   ///< full-graph vertices, first and last are junctions
    std::vector<int> edges;      ///< full-graph edges, edges[i] joins vertices[i], vertices[i + 1]
    std::vector<double> prefix;  ///< prefix[i] = length from vertices[0] to vertices[i]
    int a = 0, b = 0;            ///< junction ids (vertices of graph()) of the two ends
    double length() const { return prefix.back(); }
  };

  ChainGraph() = default;
  explicit ChainGraph(const PlannerGraph& full);

  /// Junctions (vertices of degree != 2, plus one vertex per pure cycle) and one edge per chain
  /// whose ends differ; graph().edges()[k] is chain chainOfGraphEdge(k).
  const PlannerGraph& graph() const { return graph_; }
  const std::vector<Chain>& chains() const { return chains_; }
  int chainOfGraphEdge(int k) const { return graph_edge_chain_[k]; }
  /// The chain holding full-graph edge e and e's index in it.
  int chainOf(int e) const { return chain_of_[e]; }
  int indexInChain(int e) const { return index_of_[e]; }

 private:
  PlannerGraph graph_;
  std::vector<Chain> chains_;
  std::vector<int> graph_edge_chain_;
  std::vector<int> chain_of_, index_of_;
};

}  // namespace sparse_nav::core
