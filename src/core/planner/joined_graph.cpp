#include "core/planner/joined_graph.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

namespace sparse_nav::core {

JoinedGraph::JoinedGraph(const PlannerGraph& graph, const ChainGraph& chains,
                         const SiteIndex& site_index, const LiveAvoid& avoid,
                         const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                         const std::vector<GraphJoin>& start_links,
                         const std::vector<GraphJoin>& goal_links)
    : graph_(graph),
      chains_(chains),
      site_index_(site_index),
      avoid_(avoid),
      start_(start),
      goal_(goal),
      n_(static_cast<int>(chains.graph().vertexCount())),
      positions_{start, goal} {
  std::vector<int> start_splits, goal_splits;
  for (const auto& c : start_links) link(n_, c, start_splits);
  for (const auto& c : goal_links) link(n_ + 1, c, goal_splits);
  for (int i : start_splits)
    for (int j : goal_splits)
      if (splits_[i].chain == splits_[j].chain &&
          (avoid_.empty() ||
           !avoid_.blockedBetween(splits_[i].chain, std::min(splits_[i].index, splits_[j].index),
                                  std::max(splits_[i].index, splits_[j].index))))
        addExtra(splits_[i].node, splits_[j].node, std::abs(splits_[i].arc - splits_[j].arc),
                 {Meta::kAlong, i, j});
}

void JoinedGraph::addExtra(int u, int v, double length, Meta info) {
  extra_.push_back({u, v, length});
  meta_.push_back(info);
}

void JoinedGraph::link(int end_node, const GraphJoin& c, std::vector<int>& list) {
  const ChainGraph& chains = chains_;
  const int chain = chains.chainOf(c.edge), index = chains.indexInChain(c.edge);
  const auto& ch = chains.chains()[chain];
  const double arc = ch.prefix[index] + (c.point - graph_.vertices()[ch.vertices[index]]).norm();
  const int node = n_ + static_cast<int>(positions_.size());
  positions_.push_back(c.point);
  const int id = static_cast<int>(splits_.size());
  splits_.push_back({node, chain, index, arc});
  list.push_back(id);
  addExtra(end_node, node, (positions_[end_node - n_] - c.point).norm(), {Meta::kEnd, id, 0});
  // Along the chain to either end, unless a live obstacle blocks an edge on the way.
  const int last = static_cast<int>(ch.edges.size());
  if (avoid_.empty() || !avoid_.blockedBetween(chain, -1, index))
    addExtra(node, ch.a, arc, {Meta::kToFirst, id, 0});
  if (avoid_.empty() || !avoid_.blockedBetween(chain, index, last))
    addExtra(node, ch.b, std::max(0.0, ch.length() - arc), {Meta::kToLast, id, 0});
}

std::vector<double> JoinedGraph::blockedScale() const {
  std::vector<double> scale;
  if (avoid_.empty()) return scale;
  scale.assign(chainEdgeCount(), 1.0);
  for (std::size_t k = 0; k < scale.size(); ++k)
    if (avoid_.blocked.count(chains_.chainOfGraphEdge(static_cast<int>(k))))
      scale[k] = std::numeric_limits<double>::infinity();
  return scale;
}

GraphPath JoinedGraph::search(const std::vector<double>& scale) const {
  return aStar(chains_.graph(), n_, n_ + 1, extra_, positions_, scale);
}

double JoinedGraph::expand(const GraphPath& found, std::vector<Eigen::Vector2d>& out) const {
  const SiteIndex& site_index = site_index_;
  const auto& gv = graph_.vertices();
  const auto& ge = graph_.edges();
  double clearance =
      std::min(site_index.nearestDistance(start_), site_index.nearestDistance(goal_));
  out.clear();
  out.push_back(start_);
  const std::function<void(const Eigen::Vector2d&, int)> append = [&](const Eigen::Vector2d& p,
                                                                      int full_edge) {
    clearance = full_edge >= 0 ? std::min(clearance, ge[full_edge].clearance)
                               : site_index.segmentClearance(out.back(), p, clearance);
    out.push_back(p);
  };
  // Chain vertices from index `from` to index `to` (either direction).
  const std::function<void(const ChainGraph::Chain&, int, int)> walk =
      [&](const ChainGraph::Chain& ch, int from, int to) {
        const int step = to >= from ? 1 : -1;
        for (int i = from;; i += step) {
          const bool first = i == from;
          const int edge = step > 0 ? (i > 0 ? ch.edges[i - 1] : -1) : ch.edges[i];
          // The first step starts at the path's current end: a split point (partial edge) or,
          // when walking on from a junction, measured anyway (cheap, and exact either way).
          append(gv[ch.vertices[i]], first ? -1 : edge);
          if (i == to) break;
        }
      };
  const auto& chains = chains_.chains();
  for (std::size_t k = 0; k < found.edges.size(); ++k) {
    const int from = found.vertices[k], to = found.vertices[k + 1], e = found.edges[k];
    if (e < 0) {
      expandVirtual(meta_[-1 - e], from, to, append, walk);
      continue;
    }
    const auto& ch = chains[chains_.chainOfGraphEdge(e)];  // a whole chain
    const int last = static_cast<int>(ch.vertices.size()) - 1;
    if (from == ch.a)
      for (int i = 1; i <= last; ++i) append(gv[ch.vertices[i]], ch.edges[i - 1]);
    else
      for (int i = last - 1; i >= 0; --i) append(gv[ch.vertices[i]], ch.edges[i]);
  }
  // Drop repeated points (a split at a vertex, start on the graph).
  std::size_t kept = 0;
  for (std::size_t i = 0; i < out.size(); ++i)
    if (kept == 0 || (out[i] - out[kept - 1]).norm() > 1e-9) out[kept++] = out[i];
  out.resize(kept);
  if (out.size() == 1) out.push_back(goal_);  // start == goal
  return clearance;
}

void JoinedGraph::expandVirtual(
    const Meta& info, int from, int to,
    const std::function<void(const Eigen::Vector2d&, int)>& append,
    const std::function<void(const ChainGraph::Chain&, int, int)>& walk) const {
  const Split& sp = splits_[info.split];
  const auto& ch = chains_.chains()[sp.chain];
  const int last = static_cast<int>(ch.vertices.size()) - 1;
  switch (info.kind) {
    case Meta::kEnd:
      append(positions_[to - n_], -1);
      break;
    case Meta::kToFirst:  // split point <-> vertices[0]: edges index .. 0
      if (from == sp.node) {
        walk(ch, sp.index, 0);
      } else {
        if (sp.index >= 1) walk(ch, 1, sp.index);
        append(positions_[sp.node - n_], -1);
      }
      break;
    case Meta::kToLast:  // split point <-> vertices[last]
      if (from == sp.node) {
        walk(ch, sp.index + 1, last);
      } else {
        if (last - 1 >= sp.index + 1) walk(ch, last - 1, sp.index + 1);
        append(positions_[sp.node - n_], -1);
      }
      break;
    case Meta::kAlong: {  // start split -> goal split on one chain
      const Split& sg = splits_[info.other];
      if (sp.arc <= sg.arc) {
        if (sg.index > sp.index) walk(ch, sp.index + 1, sg.index);
      } else if (sp.index > sg.index) {
        walk(ch, sp.index, sg.index + 1);
      }
      append(positions_[sg.node - n_], -1);
      break;
    }
  }
}

}  // namespace sparse_nav::core
