#include "sparse_nav/core/planner/voronoi_diagram.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <utility>

namespace sparse_nav::core {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
using FaceBase = CGAL::Triangulation_face_base_with_info_2<int, Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel, Tds>;

/// splitmix64's finaliser: a well-mixed 64-bit hash.
std::uint64_t mix(std::uint64_t h) {
  h ^= h >> 30;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 27;
  h *= 0x94D049BB133111EBull;
  return h ^ (h >> 31);
}

/// The site moved by at most kJitter in x and y, by a hash of its coordinates' bits: the same
/// point always moves the same way (equal points stay equal and are merged), and the result does
/// not depend on the input order.
Kernel::Point_2 jittered(const Eigen::Vector2d& p) {
  std::uint64_t bx, by;
  std::memcpy(&bx, &p.x(), sizeof bx);
  std::memcpy(&by, &p.y(), sizeof by);
  const std::uint64_t h = mix(bx ^ mix(by));
  const double ux = static_cast<double>(h >> 40) * 0x1p-24 - 0.5;  // [-0.5, 0.5)
  const double uy = static_cast<double>((h >> 16) & 0xFFFFFF) * 0x1p-24 - 0.5;
  return {p.x() + 2.0 * kVoronoiJitter * ux, p.y() + 2.0 * kVoronoiJitter * uy};
}

/// Position of (x, y) on the Hilbert curve of a 2^16 x 2^16 grid.
std::uint32_t hilbertIndex(std::uint32_t x, std::uint32_t y) {
  constexpr std::uint32_t n = 1u << 16;
  std::uint32_t d = 0;
  for (std::uint32_t s = n / 2; s > 0; s /= 2) {
    const std::uint32_t rx = (x & s) ? 1 : 0, ry = (y & s) ? 1 : 0;
    d += s * s * ((3 * rx) ^ ry);
    if (ry == 0) {
      if (rx == 1) {
        x = n - 1 - x;
        y = n - 1 - y;
      }
      std::swap(x, y);
    }
  }
  return d;
}

/// Indices of `points` in Hilbert-curve order (LSD radix sort on the 32-bit curve position).
std::vector<std::uint32_t> hilbertOrder(const std::vector<Eigen::Vector2d>& points) {
  double x0 = points[0].x(), y0 = points[0].y(), x1 = x0, y1 = y0;
  for (const auto& p : points) {
    x0 = std::min(x0, p.x());
    y0 = std::min(y0, p.y());
    x1 = std::max(x1, p.x());
    y1 = std::max(y1, p.y());
  }
  const double extent = std::max({x1 - x0, y1 - y0, 1e-300});
  const double scale = 65535.0 / extent;
  const std::size_t n = points.size();
  std::vector<std::uint64_t> keys(n), tmp(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto qx = static_cast<std::uint32_t>((points[i].x() - x0) * scale);
    const auto qy = static_cast<std::uint32_t>((points[i].y() - y0) * scale);
    keys[i] = (static_cast<std::uint64_t>(hilbertIndex(qx, qy)) << 32) | i;
  }
  for (int shift = 32; shift < 64; shift += 8) {
    std::size_t count[257] = {};
    for (const auto k : keys) ++count[((k >> shift) & 0xFF) + 1];
    for (int b = 0; b < 256; ++b) count[b + 1] += count[b];
    for (const auto k : keys) tmp[count[(k >> shift) & 0xFF]++] = k;
    keys.swap(tmp);
  }
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(keys[i]);
  return order;
}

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

namespace {

/// Inserts the finite points along a Hilbert curve, each located from the face of the previous
/// one, so each location walk is short (what CGAL's range insert does with its spatial_sort,
/// cheaper). out.sites gets the distinct points; each vertex's info is its site id.
void triangulate(const std::vector<Eigen::Vector2d>& finite, Delaunay& dt, VoronoiDiagram& out) {
  out.sites.reserve(finite.size());
  Delaunay::Face_handle hint;
  for (const std::uint32_t i : hilbertOrder(finite)) {
    const std::size_t before = dt.number_of_vertices();
    const Delaunay::Vertex_handle v = dt.insert(jittered(finite[i]), hint);
    if (dt.number_of_vertices() > before) {  // else a duplicate of an earlier point
      v->info() = static_cast<int>(out.sites.size());
      out.sites.push_back(finite[i]);
    }
    hint = v->face();
  }
}

/// The circumcentres of the (jittered) triangles, and mesh id -> circumcentre id (-1 when far).
struct Circumcentres {
  std::vector<Eigen::Vector2d> centres;
  std::vector<int> centre_of;
};

/// Numbers the finite faces (info = mesh id from here on; infinite faces get -1), records their
/// corners for the triangle mesh and computes the circumcentres. Triangles whose circumcentre
/// lies beyond the sites' bounding box by more than its size are treated like infinite ones:
/// the jitter turns collinear sites on a straight stretch of the hull into slivers with centres
/// up to ~spacing^2 / kVoronoiJitter away, and every edge there leaves the convex hull, which the
/// planner prunes anyway.
Circumcentres numberFaces(Delaunay& dt, VoronoiDiagram& out) {
  const Delaunay::Face_circulator first = dt.incident_faces(dt.infinite_vertex());
  Delaunay::Face_circulator fc = first;
  do fc->info() = -1;
  while (++fc != first);
  Eigen::Vector2d lo = out.sites[0], hi = out.sites[0];
  for (const auto& p : out.sites) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double reach = (hi - lo).norm();
  lo.array() -= reach;
  hi.array() += reach;
  const std::size_t finite_faces = dt.number_of_faces();
  TriangleMesh& mesh = out.mesh;
  mesh.corners.resize(finite_faces);
  mesh.neighbours.resize(finite_faces);
  Circumcentres c;
  c.centres.reserve(finite_faces);
  c.centre_of.assign(finite_faces, -1);
  int mesh_count = 0;
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    const int t = mesh_count++;
    f->info() = t;
    for (int i = 0; i < 3; ++i) mesh.corners[t][i] = f->vertex(i)->info();
    const Kernel::Point_2 centre = dt.circumcenter(f);
    if (!(centre.x() >= lo.x() && centre.y() >= lo.y() && centre.x() <= hi.x() &&
          centre.y() <= hi.y()))
      continue;
    c.centre_of[t] = static_cast<int>(c.centres.size());
    c.centres.emplace_back(centre.x(), centre.y());
  }
  return c;
}

/// Union-find with path halving over the circumcentres.
struct CentreSets {
  std::vector<int> parent;
  explicit CentreSets(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

/// Dual edges, each once (from its lower-id face), into out.edges (u, v = circumcentre ids), and
/// the mesh's neighbours (read anyway). Circumcentres closer than kVoronoiMerge are one vertex
/// (cocircular sites, split apart by the jitter): they are united in `sets` instead.
void dualEdges(const Delaunay& dt, const Circumcentres& c, CentreSets& sets, VoronoiDiagram& out) {
  out.edges.reserve(3 * out.sites.size());
  const double merge2 = kVoronoiMerge * kVoronoiMerge;
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    auto& around = out.mesh.neighbours[f->info()];
    for (int i = 0; i < 3; ++i) around[i] = f->neighbor(i)->info();
    const int fi = c.centre_of[f->info()];
    if (fi < 0) continue;
    for (int i = 0; i < 3; ++i) {
      const int gi = around[i] < 0 ? -1 : c.centre_of[around[i]];
      if (gi < fi) continue;  // a ray (neighbour id -1) or seen from the other face
      if ((c.centres[fi] - c.centres[gi]).squaredNorm() <= merge2) {
        sets.unite(fi, gi);
        continue;
      }
      VoronoiDiagram::Edge edge;
      edge.u = fi;
      edge.v = gi;
      edge.site_a = f->vertex(Delaunay::cw(i))->info();
      edge.site_b = f->vertex(Delaunay::ccw(i))->info();
      out.edges.push_back(edge);
    }
  }
}

/// Vertex ids (a merged vertex sits at its lowest face's circumcentre) into out.vertices, then
/// the edges renumbered with their clearances on the stored segments, against the true (not
/// jittered) sites; see the header for why subtracting the slack (jitter, plus twice how far
/// the merge moved an end's own centre) makes them a lower bound for every site.
void mergeAndMeasure(const Circumcentres& c, CentreSets& sets, VoronoiDiagram& out) {
  const int face_count = static_cast<int>(c.centres.size());
  std::vector<int> id(face_count);
  std::vector<double> shift(face_count, 0.0);
  out.vertices.reserve(face_count);
  for (int f = 0; f < face_count; ++f) {
    const int root = sets.find(f);
    if (root == f) {
      id[f] = static_cast<int>(out.vertices.size());
      out.vertices.push_back(c.centres[f]);
    } else {
      id[f] = id[root];
      shift[f] = (c.centres[f] - c.centres[root]).norm();
    }
  }
  std::size_t kept = 0;
  for (auto edge : out.edges) {
    const double slack =
        2.0 * kVoronoiJitter * std::sqrt(2.0) + 2.0 * std::max(shift[edge.u], shift[edge.v]);
    edge.u = id[edge.u];
    edge.v = id[edge.v];
    if (edge.u == edge.v) continue;
    const Eigen::Vector2d& a = out.vertices[edge.u];
    const Eigen::Vector2d& b = out.vertices[edge.v];
    const double da = pointSegmentDistance(out.sites[edge.site_a], a, b);
    const double db = pointSegmentDistance(out.sites[edge.site_b], a, b);
    edge.clearance = std::max(0.0, std::min(da, db) - slack);
    out.edges[kept++] = edge;
  }
  out.edges.resize(kept);
}

}  // namespace

VoronoiDiagram computeVoronoiDiagram(const std::vector<Eigen::Vector2d>& points) {
  VoronoiDiagram out;
  std::vector<Eigen::Vector2d> finite;
  finite.reserve(points.size());
  for (const auto& p : points)
    if (std::isfinite(p.x()) && std::isfinite(p.y())) finite.push_back(p);
  if (finite.empty()) return out;
  Delaunay dt;
  triangulate(finite, dt, out);
  if (dt.dimension() < 2) return out;
  const Circumcentres centres = numberFaces(dt, out);
  CentreSets sets(static_cast<int>(centres.centres.size()));
  dualEdges(dt, centres, sets, out);
  mergeAndMeasure(centres, sets, out);
  return out;
}

}  // namespace sparse_nav::core
