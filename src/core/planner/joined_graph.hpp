#pragma once
// One query's search graph: the contracted planning graph (chain_graph.hpp) plus virtual nodes
// for the start, the goal and the points where they join graph edges. Private to the planner.

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "core/planner/planner_impl.hpp"

namespace sparse_nav::core {

/// Virtual nodes: S = n, G = n + 1 (n = junctions of the contracted graph), then one split point
/// per join; a split point on chain c at arc length s links to c's two ends (s and length - s
/// away) unless a live obstacle blocks an edge on the way, and start and goal split points on one
/// chain link to each other.
class JoinedGraph {
 public:
  /// `graph` is the full planning graph, `chains` its contraction, `site_index` its sites.
  JoinedGraph(const PlannerGraph& graph, const ChainGraph& chains, const SiteIndex& site_index,
              const LiveAvoid& avoid, const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
              const std::vector<GraphJoin>& start_links, const std::vector<GraphJoin>& goal_links);

  /// A* from S to G, each chain edge's length multiplied by scale[k] (empty: by 1).
  GraphPath search(const std::vector<double>& scale) const;
  /// 1 per chain edge, +inf for the chains with a blocked edge; empty without live obstacles.
  std::vector<double> blockedScale() const;
  std::size_t chainEdgeCount() const { return chains_.graph().edgeCount(); }
  /// The route as start, Voronoi vertices, ..., goal (repeated points dropped). Returns its
  /// clearance: whole Voronoi edges bring their exact clearance, the pieces to and from split
  /// points are measured.
  double expand(const GraphPath& found, std::vector<Eigen::Vector2d>& out) const;

 private:
  struct Split {
    int node, chain, index;  ///< virtual node id; chain; index of the split edge in the chain
    double arc;              ///< arc length along the chain from its first vertex
  };
  struct Meta {
    enum Kind { kEnd, kToFirst, kToLast, kAlong } kind;
    int split = 0, other = 0;  ///< indices into splits_
  };
  void addExtra(int u, int v, double length, Meta info);
  void link(int end_node, const GraphJoin& c, std::vector<int>& list);
  /// Appends the vertices of a route's virtual edge `info` from node `from` to node `to`.
  void expandVirtual(const Meta& info, int from, int to,
                     const std::function<void(const Eigen::Vector2d&, int)>& append,
                     const std::function<void(const ChainGraph::Chain&, int, int)>& walk) const;

  const PlannerGraph& graph_;
  const ChainGraph& chains_;
  const SiteIndex& site_index_;
  const LiveAvoid& avoid_;
  Eigen::Vector2d start_, goal_;
  int n_ = 0;
  std::vector<Eigen::Vector2d> positions_;
  std::vector<VirtualEdge> extra_;
  std::vector<Split> splits_;
  std::vector<Meta> meta_;
};

}  // namespace sparse_nav::core
