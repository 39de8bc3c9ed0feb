// Planner benchmark: the Voronoi planner (core/planner/voronoi_planner.hpp) against an 8-connected
// grid A* baseline on the same maps, with the same robot radius.
//   Usage: planner_maps [--maps DIR] [--flat MAP.yaml] [--log LOG] [--pairs 100] [--repeats 15]
//                       [--seed 1] [--radius R] [--map-radius NAME=R ...] [--far 5]
// Maps: cave, maze, warehouse008, hall from DIR (default ../shared/maps; skipped with a message
// when absent), the demo flat (default data/worlds/flat.yaml) and the sparse map the SLAM builds
// from LOG (default data/intel-odom.log.gz, mapped here with the default MapperConfig). A map
// with usable cells farther than --far m from every site (the hall's open floor) gets a second
// row of as many pairs drawn only from those cells. Per map: build time per stage (median of
// --repeats, and the fastest build: the machine is shared, the minimum is the least disturbed run),
// then --pairs seeded random start/goal pairs drawn from the cells the grid baseline may use,
// planned by both. Prints Markdown tables (bench/RESULTS.md).
//
// The grid baseline lives here, not in the product: cells of the map's free mask at its
// resolution whose centre is at least R from every site (an exact distance transform: the
// nearest-site distance of each cell centre), 8 neighbours (diagonals only when both side cells
// are usable, so no corner is cut), octile heuristic, a binary heap.

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <queue>
#include <random>
#include <string>
#include <vector>

#include "bench_util.hpp"
#include "core/planner/site_index.hpp"
#include "sparse_nav/core/planner/voronoi_planner.hpp"
#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/io/log_reader.hpp"
#include "sparse_nav/io/planner_map.hpp"

namespace core = sparse_nav::core;
namespace io = sparse_nav::io;
namespace bench = sparse_nav::bench;

namespace {

using bench::Clock;
using bench::msSince;
using bench::quantile;

/// CPU time of this thread (ms): on a shared machine it leaves out the time spent waiting for a
/// core, which wall time includes.
double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

/// The baseline's grid: the free mask's cells (axis-aligned masks only).
struct Grid {
  const core::FreeMask* mask = nullptr;
  std::vector<char> usable;
  std::vector<double> clearance;
  Eigen::Vector2d centre(int i) const {
    return {mask->origin_x + (i % mask->width + 0.5) * mask->resolution,
            mask->origin_y + (i / mask->width + 0.5) * mask->resolution};
  }
};

Grid buildGrid(const core::FreeMask& mask, const core::SiteIndex& sites, double radius) {
  Grid g;
  g.mask = &mask;
  const std::size_t n = mask.free.size();
  g.usable.assign(n, 0);
  g.clearance.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!mask.free[i]) continue;
    g.clearance[i] = sites.nearestDistance(g.centre(static_cast<int>(i)));
    g.usable[i] = g.clearance[i] >= radius;
  }
  return g;
}

struct GridResult {
  bool found = false;
  double length = 0.0;
  std::vector<Eigen::Vector2d> path;
};

GridResult gridAStar(const Grid& g, int start, int goal) {
  const int w = g.mask->width, h = g.mask->height;
  const double res = g.mask->resolution;
  const std::size_t n = g.usable.size();
  std::vector<double> cost(n, std::numeric_limits<double>::infinity());
  std::vector<int> parent(n, -1);
  std::vector<char> closed(n, 0);
  const int gx = goal % w, gy = goal / w;
  const auto heuristic = [&](int i) {
    const int dx = std::abs(i % w - gx), dy = std::abs(i / w - gy);
    return res * (std::max(dx, dy) + (std::sqrt(2.0) - 1.0) * std::min(dx, dy));
  };
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  cost[start] = 0.0;
  open.emplace(heuristic(start), start);
  static const int dx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static const int dy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  while (!open.empty()) {
    const int v = open.top().second;
    open.pop();
    if (closed[v]) continue;
    closed[v] = 1;
    if (v == goal) break;
    const int x = v % w, y = v / w;
    for (int k = 0; k < 8; ++k) {
      const int nx = x + dx[k], ny = y + dy[k];
      if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
      const int u = ny * w + nx;
      if (!g.usable[u] || closed[u]) continue;
      if (k >= 4 && (!g.usable[y * w + nx] || !g.usable[ny * w + x])) continue;
      const double c = cost[v] + (k >= 4 ? std::sqrt(2.0) : 1.0) * res;
      if (c < cost[u]) {
        cost[u] = c;
        parent[u] = v;
        open.emplace(c + heuristic(u), u);
      }
    }
  }
  GridResult r;
  if (!closed[goal]) return r;
  r.found = true;
  r.length = cost[goal];
  for (int v = goal; v >= 0; v = parent[v]) r.path.push_back(g.centre(v));
  std::reverse(r.path.begin(), r.path.end());
  return r;
}

/// The cells of the largest 8-connected component of usable cells (same moves as gridAStar):
/// pairs drawn from it are all connected for the grid, so every Voronoi failure is a miss.
std::vector<int> largestComponent(const Grid& g) {
  const int w = g.mask->width, h = g.mask->height;
  std::vector<int> label(g.usable.size(), -1), best, current, stack;
  int next = 0;
  for (std::size_t s = 0; s < g.usable.size(); ++s) {
    if (!g.usable[s] || label[s] >= 0) continue;
    current.clear();
    label[s] = next;
    stack.push_back(static_cast<int>(s));
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      current.push_back(v);
      const int x = v % w, y = v / w;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if ((!dx && !dy) || nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
          const int u = ny * w + nx;
          if (!g.usable[u] || label[u] >= 0) continue;
          if (dx && dy && (!g.usable[y * w + nx] || !g.usable[ny * w + x])) continue;
          label[u] = next;
          stack.push_back(u);
        }
    }
    ++next;
    if (current.size() > best.size()) best.swap(current);
  }
  std::sort(best.begin(), best.end());
  return best;
}

double polylineClearance(const core::SiteIndex& sites, const std::vector<Eigen::Vector2d>& path) {
  if (path.empty()) return 0.0;
  double best = sites.nearestDistance(path.front());
  for (std::size_t i = 1; i < path.size(); ++i)
    best = sites.segmentClearance(path[i - 1], path[i], best);
  return best;
}

struct NamedMap {
  std::string name;
  io::PlannerMap map;
  double radius;
};

io::PlannerMap mapLog(const std::string& log) {
  core::Mapper mapper{core::MapperConfig()};
  auto reader = io::openLog(log);
  io::LogRecord r;
  while (reader->next(r))
    mapper.processScan(r.scan,
                       r.has_odometry ? std::optional<core::Pose2>(r.odometry) : std::nullopt);
  return io::plannerMapFromSnapshot(mapper.snapshot());
}

struct Row {
  std::string name;
  double radius = 0.0;
  std::size_t sites = 0, vertices = 0, edges = 0;
  double voronoi = 0, hull = 0, prune = 0, graph = 0, region = 0, total = 0, total_min = 0, cpu = 0;
  std::size_t component_cells = 0;
  double connect_median = 0, astar_median = 0;
  int pairs = 0, planned = 0, grid_planned = 0, misses = 0, extra = 0;
  int outside_free = 0;  ///< planned paths with a sample outside the free mask
  int long_paths = 0;    ///< planned paths longer than 1.1 x the grid path
  double query_median = 0, query_p90 = 0, full_median = 0, grid_median = 0, grid_p90 = 0;
  double ratio_short = 0, ratio_unshort = 0, ratio_short_p90 = 0, ratio_short_max = 0;
  double full_p90 = 0;
  double min_clearance = 0, grid_min_clearance = 0;
  double length_median = 0, grid_length_median = 0;  ///< over pairs both planned (m)
};

/// True when every sample of the polyline (at most half a cell apart) is in observed free space.
bool pathInFreeSpace(const core::FreeMask& mask, const std::vector<Eigen::Vector2d>& path) {
  const double step = 0.5 * mask.resolution;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector2d d = path[i] - path[i - 1];
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / step)));
    for (int k = 0; k <= n; ++k)
      if (!mask.isFree(path[i - 1] + d * (static_cast<double>(k) / n))) return false;
  }
  return true;
}

/// Build statistics of one map (median of `repeats` builds); the planner of the last build.
Row benchmarkBuild(const NamedMap& m, int repeats, std::optional<core::VoronoiPlanner>& planner) {
  Row row;
  row.name = m.name;
  row.radius = m.radius;
  core::VoronoiPlannerConfig config;
  config.robot_radius = m.radius;
  std::vector<double> vor, hull, prune, graph, region, total, cpu;
  for (int k = 0; k < repeats; ++k) {
    const double c0 = threadCpuMs();
    planner.emplace(m.map.sites, config, m.map.free);
    cpu.push_back(threadCpuMs() - c0);
    const auto& t = planner->buildTimings();
    vor.push_back(t.voronoi_ms);
    hull.push_back(t.hull_ms);
    prune.push_back(t.prune_ms);
    graph.push_back(t.graph_ms);
    region.push_back(t.region_ms);
    total.push_back(t.total_ms);
  }
  row.voronoi = quantile(vor, 0.5);
  row.hull = quantile(hull, 0.5);
  row.prune = quantile(prune, 0.5);
  row.graph = quantile(graph, 0.5);
  row.region = quantile(region, 0.5);
  row.total = quantile(total, 0.5);
  row.total_min = quantile(total, 0.0);
  row.cpu = quantile(cpu, 0.5);
  row.sites = planner->sites().size();
  row.vertices = planner->graph().vertexCount();
  row.edges = planner->graph().edgeCount();
  return row;
}

/// `pairs` seeded random start/goal pairs drawn from `cells` (grid cells that all connect),
/// planned by the Voronoi planner and the grid; the query columns of `row`.
void benchmarkQueries(const NamedMap& m, const core::VoronoiPlanner& planner, const Grid& grid,
                      const core::SiteIndex& sites, const std::vector<int>& cells, int pairs,
                      unsigned seed, Row& row) {
  row.component_cells = cells.size();
  if (cells.empty()) return;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, cells.size() - 1);
  std::vector<double> connect_ms, astar_ms, query_ms, full_ms, grid_ms, ratio_s, ratio_u;
  std::vector<double> lengths, grid_lengths;
  row.min_clearance = row.grid_min_clearance = std::numeric_limits<double>::infinity();
  row.pairs = pairs;
  for (int k = 0; k < pairs; ++k) {
    const int a = cells[pick(rng)], b = cells[pick(rng)];
    const Eigen::Vector2d start = grid.centre(a), goal = grid.centre(b);
    const core::PlanResult r = planner.plan(start, goal);
    auto t0 = Clock::now();
    const GridResult gr = gridAStar(grid, a, b);
    grid_ms.push_back(msSince(t0));
    query_ms.push_back(r.connect_ms + r.astar_ms);
    connect_ms.push_back(r.connect_ms);
    astar_ms.push_back(r.astar_ms);
    full_ms.push_back(r.total_ms);
    row.planned += r.ok();
    row.grid_planned += gr.found;
    if (r.ok()) {
      row.min_clearance = std::min(row.min_clearance, r.min_clearance);
      if (!pathInFreeSpace(m.map.free, r.path)) {
        ++row.outside_free;
        std::fprintf(stderr, "# %s path leaves free space: (%.3f, %.3f) -> (%.3f, %.3f)\n",
                     row.name.c_str(), start.x(), start.y(), goal.x(), goal.y());
      }
    }
    if (gr.found)
      row.grid_min_clearance = std::min(row.grid_min_clearance, polylineClearance(sites, gr.path));
    if (gr.found && !r.ok()) {
      ++row.misses;
      std::fprintf(stderr, "# %s miss: (%.3f, %.3f) -> (%.3f, %.3f), grid %.2f m: %s\n",
                   row.name.c_str(), start.x(), start.y(), goal.x(), goal.y(), gr.length,
                   r.reason.c_str());
    }
    if (!gr.found && r.ok()) ++row.extra;
    if (gr.found && r.ok() && gr.length > 0.0) {
      ratio_s.push_back(r.length / gr.length);
      lengths.push_back(r.length);
      grid_lengths.push_back(gr.length);
      if (r.length > 1.1 * gr.length) {
        ++row.long_paths;
        std::fprintf(stderr, "# %s long: (%.3f, %.3f) -> (%.3f, %.3f), %.2f m vs grid %.2f m\n",
                     row.name.c_str(), start.x(), start.y(), goal.x(), goal.y(), r.length,
                     gr.length);
      }
      ratio_u.push_back(r.length_unshortcut / gr.length);
    }
  }
  row.query_median = quantile(query_ms, 0.5);
  row.connect_median = quantile(connect_ms, 0.5);
  row.astar_median = quantile(astar_ms, 0.5);
  row.query_p90 = quantile(query_ms, 0.9);
  row.full_median = quantile(full_ms, 0.5);
  row.grid_median = quantile(grid_ms, 0.5);
  row.grid_p90 = quantile(grid_ms, 0.9);
  row.ratio_short = quantile(ratio_s, 0.5);
  row.ratio_short_p90 = quantile(ratio_s, 0.9);
  row.ratio_short_max = quantile(ratio_s, 1.0);
  row.length_median = quantile(lengths, 0.5);
  row.grid_length_median = quantile(grid_lengths, 0.5);
  row.full_p90 = quantile(full_ms, 0.9);
  row.ratio_unshort = quantile(ratio_u, 0.5);
}

/// The map's rows: its build and its pairs, then (where the component has cells farther than
/// `far` from every site) as many pairs drawn only from those cells.
std::vector<Row> benchmarkMap(const NamedMap& m, int pairs, int repeats, unsigned seed,
                              double far) {
  std::optional<core::VoronoiPlanner> planner;
  Row row = benchmarkBuild(m, repeats, planner);
  const core::SiteIndex sites(planner->sites(), std::max(0.1, m.radius));
  const Grid grid = buildGrid(m.map.free, sites, m.radius);
  const std::vector<int> usable = largestComponent(grid);
  benchmarkQueries(m, *planner, grid, sites, usable, pairs, seed, row);
  std::vector<Row> rows{row};
  std::vector<int> open;
  for (int c : usable)
    if (grid.clearance[c] > far) open.push_back(c);
  if (!open.empty()) {
    Row far_row = row;
    char label[64];
    std::snprintf(label, sizeof(label), " (ends > %.0f m from walls)", far);
    far_row.name += label;
    far_row.planned = far_row.grid_planned = far_row.misses = far_row.extra = 0;
    far_row.outside_free = far_row.long_paths = 0;
    benchmarkQueries(m, *planner, grid, sites, open, pairs, seed, far_row);
    rows.push_back(far_row);
  }
  return rows;
}

}  // namespace

int main(int argc, char** argv) {
  std::string maps_dir = "../shared/maps", log = "data/intel-odom.log.gz";
  std::string flat = "data/worlds/flat.yaml";
  int pairs = 100, repeats = 15;
  unsigned seed = 1;
  double radius = 0.25, far = 5.0;
  std::map<std::string, double> map_radius;
  bench::forEachOption(argc, argv, "planner_maps", [&](const std::string& a, const std::string& v) {
    if (a == "--maps")
      maps_dir = v;
    else if (a == "--flat")
      flat = v;
    else if (a == "--log")
      log = v;
    else if (a == "--pairs")
      pairs = std::atoi(v.c_str());
    else if (a == "--repeats")
      repeats = std::max(1, std::atoi(v.c_str()));
    else if (a == "--seed")
      seed = static_cast<unsigned>(std::atoi(v.c_str()));
    else if (a == "--far")
      far = std::atof(v.c_str());
    else if (a == "--radius")
      radius = std::atof(v.c_str());
    else if (a == "--map-radius" && v.find('=') != std::string::npos)
      map_radius[v.substr(0, v.find('='))] = std::atof(v.c_str() + v.find('=') + 1);
    else
      return false;
    return true;
  });
  try {
    std::vector<NamedMap> maps;
    const auto radiusFor = [&](const std::string& name) {
      return map_radius.count(name) ? map_radius[name] : radius;
    };
    if (std::filesystem::is_directory(maps_dir)) {
      for (const char* name : {"cave", "maze", "warehouse008", "hall"}) {
        const std::string path = maps_dir + "/" + name + ".yaml";
        if (!std::filesystem::exists(path)) {
          std::printf("# skipping %s: %s not found\n", name, path.c_str());
          continue;
        }
        maps.push_back({name, io::loadPlannerMap(path), radiusFor(name)});
      }
    } else {
      std::printf("# skipping cave, maze, warehouse008, hall: %s is absent\n", maps_dir.c_str());
    }
    if (std::filesystem::exists(flat))
      maps.push_back({"flat (demo)", io::loadPlannerMap(flat), radiusFor("flat")});
    else
      std::printf("# skipping the demo flat: %s not found\n", flat.c_str());
    if (std::filesystem::exists(log)) {
      const auto t0 = Clock::now();
      maps.push_back({"intel (SLAM)", mapLog(log), radiusFor("intel")});
      std::printf("# mapped %s in %.1f s\n", log.c_str(), msSince(t0) / 1000.0);
    } else {
      std::printf("# skipping the SLAM map: %s not found\n", log.c_str());
    }
    std::vector<Row> rows;
    std::vector<Row> builds;
    for (const auto& m : maps) {
      const std::vector<Row> map_rows = benchmarkMap(m, pairs, repeats, seed, far);
      builds.push_back(map_rows.front());
      rows.insert(rows.end(), map_rows.begin(), map_rows.end());
    }

    std::printf("\nBuild (median of %d builds, wall ms; CPU = this thread's CPU time, median):\n\n",
                repeats);
    std::printf(
        "| map | radius m | sites | graph vertices | graph edges | voronoi | hull | prune | "
        "graph | regions | total (min) | total per 1,000 sites (min) | CPU ms | CPU per 1,000 "
        "sites |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const auto& r : builds) {
      const double k = 1000.0 / std::max<std::size_t>(r.sites, 1);
      std::printf(
          "| %s | %.2f | %zu | %zu | %zu | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f (%.2f) | %.2f "
          "(%.2f) | %.2f | %.2f |\n",
          r.name.c_str(), r.radius, r.sites, r.vertices, r.edges, r.voronoi, r.hull, r.prune,
          r.graph, r.region, r.total, r.total_min, k * r.total, k * r.total_min, r.cpu, k * r.cpu);
    }
    std::printf(
        "\nQueries (%d seeded random pairs of cells in the largest connected component of "
        "grid-usable cells, seed %u):\n\n",
        pairs, seed);
    std::printf(
        "| map | pair cells | planned | grid planned | misses | outside free | > 1.1 x grid | "
        "query ms median / p90 "
        "(connect + A*) | connect / A* ms median | "
        "with shortcut ms median / p90 | grid A* ms median / p90 | length / grid (shortcut) "
        "median / p90 / max | length / grid (graph path) median | length m median, Voronoi / "
        "grid | min clearance m | grid min clearance m |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const auto& r : rows)
      std::printf(
          "| %s | %zu | %d/%d | %d/%d | %d | %d | %d | %.3f / %.3f | %.3f / %.3f | %.3f / %.3f | "
          "%.2f / %.2f "
          "| %.3f / %.3f / %.3f | %.3f | %.2f / %.2f | %.3f | %.3f |\n",
          r.name.c_str(), r.component_cells, r.planned, r.pairs, r.grid_planned, r.pairs, r.misses,
          r.outside_free, r.long_paths, r.query_median, r.query_p90, r.connect_median,
          r.astar_median, r.full_median, r.full_p90, r.grid_median, r.grid_p90, r.ratio_short,
          r.ratio_short_p90, r.ratio_short_max, r.ratio_unshort, r.length_median,
          r.grid_length_median, r.min_clearance, r.grid_min_clearance);
    bool clearance_ok = true;
    for (const auto& r : rows)
      if (r.planned > 0 && r.min_clearance < r.radius - 1e-9) clearance_ok = false;
    std::printf("\nVoronoi paths keep clearance >= radius on every map: %s\n",
                clearance_ok ? "yes" : "NO");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "planner_maps: %s\n", e.what());
    return 1;
  }
  return 0;
}
