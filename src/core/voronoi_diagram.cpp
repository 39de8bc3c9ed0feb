#include "sparse_nav/core/voronoi_diagram.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

namespace sparse_nav::core {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
using FaceBase = CGAL::Triangulation_face_base_with_info_2<int, Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel, Tds>;

/// Union-find over faces, to merge circumcentres that coincide (four or more cocircular sites —
/// every square of a grid map — give several Delaunay triangles with one circumcentre).
struct DisjointSets {
  std::vector<int> parent;
  explicit DisjointSets(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

}  // namespace

double pointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                            const Eigen::Vector2d& b) {
  return (p - closestPointOnSegment(p, a, b)).norm();
}

Eigen::Vector2d closestPointOnSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                                      const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double len2 = d.squaredNorm();
  if (!(len2 > 0.0)) return a;
  const double t = std::clamp((p - a).dot(d) / len2, 0.0, 1.0);
  return a + t * d;
}

double voronoiClearance(const Eigen::Vector2d& c1, const Eigen::Vector2d& c2,
                        const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
  const Eigen::Vector2d m = 0.5 * (p + q);
  const double along = pointSegmentDistance(m, c1, c2);
  const double half = 0.5 * (p - q).norm();
  return std::sqrt(along * along + half * half);
}

VoronoiDiagram computeVoronoiDiagram(const std::vector<Eigen::Vector2d>& points) {
  VoronoiDiagram out;
  std::vector<std::pair<Kernel::Point_2, int>> input;
  input.reserve(points.size());
  for (const auto& p : points)
    if (std::isfinite(p.x()) && std::isfinite(p.y()))
      input.emplace_back(Kernel::Point_2(p.x(), p.y()), 0);
  Delaunay dt;
  dt.insert(input.begin(), input.end());  // spatially sorted insertion; duplicates merged

  out.sites.reserve(dt.number_of_vertices());
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v) {
    v->info() = static_cast<int>(out.sites.size());
    out.sites.emplace_back(v->point().x(), v->point().y());
  }
  if (dt.dimension() < 2) return out;

  std::vector<Eigen::Vector2d> centres;
  centres.reserve(dt.number_of_faces());
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    f->info() = static_cast<int>(centres.size());
    const Kernel::Point_2 c = dt.circumcenter(f);
    centres.emplace_back(c.x(), c.y());
  }

  // Dual edges; zero-length ones merge their two faces instead of becoming edges.
  DisjointSets sets(static_cast<int>(centres.size()));
  std::vector<VoronoiDiagram::Edge> raw;
  raw.reserve(3 * out.sites.size());
  for (auto e = dt.finite_edges_begin(); e != dt.finite_edges_end(); ++e) {
    const auto f = e->first;
    const int i = e->second;
    const auto g = f->neighbor(i);
    if (dt.is_infinite(f) || dt.is_infinite(g)) continue;  // a ray: leaves the hull
    const Eigen::Vector2d& c1 = centres[f->info()];
    const Eigen::Vector2d& c2 = centres[g->info()];
    const double scale = 1.0 + std::max(c1.cwiseAbs().maxCoeff(), c2.cwiseAbs().maxCoeff());
    if ((c1 - c2).norm() <= 1e-12 * scale) {
      sets.unite(f->info(), g->info());
      continue;
    }
    VoronoiDiagram::Edge edge;
    edge.u = f->info();
    edge.v = g->info();
    edge.site_a = f->vertex(Delaunay::cw(i))->info();
    edge.site_b = f->vertex(Delaunay::ccw(i))->info();
    edge.clearance = voronoiClearance(c1, c2, out.sites[edge.site_a], out.sites[edge.site_b]);
    raw.push_back(edge);
  }

  std::vector<int> id(centres.size(), -1);
  for (std::size_t f = 0; f < centres.size(); ++f) {
    const int root = sets.find(static_cast<int>(f));
    if (id[root] < 0) {
      id[root] = static_cast<int>(out.vertices.size());
      out.vertices.push_back(centres[root]);
    }
  }
  out.edges.reserve(raw.size());
  for (auto edge : raw) {
    edge.u = id[sets.find(edge.u)];
    edge.v = id[sets.find(edge.v)];
    if (edge.u != edge.v) out.edges.push_back(edge);
  }
  return out;
}

}  // namespace sparse_nav::core
