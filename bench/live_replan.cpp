// Live-obstacle benchmark: the cost of one scan's live-obstacle update plus a replan round a box
// the map does not know (core/planner/live_obstacles.hpp, core/planner/live_obstacle_planner.hpp),
// on the shared maps and the demo flat.
//   Usage: live_replan [--maps DIR] [--flat MAP.yaml] [--cases 100] [--seed 1] [--along 1.5]
// Per case: a seeded start/goal pair in free space (clearance >= 0.5 m, >= 4 m apart) that the
// map planner plans; a 0.15 m disc on that path `--along` m from the start (cases whose disc
// would touch the start or goal are redrawn). The scan is the disc's half facing the robot (0.02 m
// apart) plus the map points within 4 m (the walls it sees, explained by the map). Timed: the
// layer's update and LiveObstaclePlanner::plan, with the nodelet's defaults (config/planner.yaml:
// radius 0.25 m, safety margin 0.15 m, shortcut margin 0.1 m). Printed: how each case was
// planned (map route / window beside the box / another way / none), the time per case (median,
// p90) and the window's size, and that every path keeps robot_radius + safety_margin from the
// disc. Each case's map planner is the same immutable one (as in the nodelet).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench_util.hpp"
#include "core/planner/path_shortcut.hpp"
#include "core/planner/site_index.hpp"
#include "sparse_nav/core/planner/live_obstacle_planner.hpp"
#include "sparse_nav/core/planner/live_obstacles.hpp"
#include "sparse_nav/core/planner/voronoi_diagram.hpp"
#include "sparse_nav/io/planner_map.hpp"

namespace core = sparse_nav::core;
namespace io = sparse_nav::io;
namespace bench = sparse_nav::bench;

namespace {

using bench::Clock;
using bench::msSince;
using bench::quantile;

Eigen::Vector2d alongPath(const std::vector<Eigen::Vector2d>& path, double distance) {
  double along = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double length = (path[i] - path[i - 1]).norm();
    if (along + length >= distance && length > 0.0)
      return path[i - 1] + (path[i] - path[i - 1]) * ((distance - along) / length);
    along += length;
  }
  return path.back();
}

/// The baseline: 8-connected free cells whose centre keeps robot_radius + safety_margin from the
/// map points and from the disc (centre + radius), breadth first from start's cell to goal's.
bool gridConnects(const core::FreeMask& mask, const std::vector<float>& clearance, double bound,
                  const Eigen::Vector2d& disc, double disc_r, const Eigen::Vector2d& start,
                  const Eigen::Vector2d& goal) {
  const int w = mask.width, h = mask.height;
  const auto cellOf = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d c = mask.cellCoordinates(p);
    return static_cast<int>(std::floor(c.y())) * w + static_cast<int>(std::floor(c.x()));
  };
  const auto usable = [&](int i) {
    if (!mask.free[i] || clearance[i] < bound) return false;
    const Eigen::Vector2d p(mask.origin_x + (i % w + 0.5) * mask.resolution,
                            mask.origin_y + (i / w + 0.5) * mask.resolution);
    return (p - disc).norm() - disc_r >= bound;
  };
  const int s = cellOf(start), g = cellOf(goal);
  std::vector<char> seen(mask.free.size(), 0);
  std::vector<int> queue{s};
  seen[s] = 1;
  for (std::size_t k = 0; k < queue.size(); ++k) {
    const int v = queue[k];
    if (v == g) return true;
    const int x = v % w, y = v / w;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = x + dx, ny = y + dy;
        if ((!dx && !dy) || nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
        const int u = ny * w + nx;
        if (seen[u] || !usable(u)) continue;
        if (dx && dy && (!usable(y * w + nx) || !usable(ny * w + x))) continue;
        seen[u] = 1;
        queue.push_back(u);
      }
  }
  return false;
}

struct Row {
  std::string name;
  std::size_t sites = 0;
  int cases = 0, planned = 0, by_map = 0, by_window = 0, by_other = 0, too_close = 0;
  int grid_connected = 0, misses = 0;  ///< the grid check with the box (below)
  double ms_median = 0, ms_p90 = 0, update_median = 0, window_build_median = 0;
  double window_sites_median = 0, plan_static_median = 0;
};

Row benchmark(const std::string& name, const io::PlannerMap& map, int cases, unsigned seed,
              double along) {
  core::VoronoiPlannerConfig config;
  config.robot_radius = 0.25;
  config.safety_margin = 0.15;
  config.shortcut_margin = 0.1;
  const auto planner = std::make_shared<const core::VoronoiPlanner>(map.sites, config, map.free);
  // A way round or none: the benchmark counts the ways found, not the fallback through them.
  core::LiveObstaclePlannerConfig live_config;
  live_config.through_when_blocked = false;
  const core::LiveObstaclePlanner live_planner(planner, live_config);
  Row row;
  row.name = name;
  row.sites = planner->sites().size();
  std::vector<std::size_t> free_cells;
  for (std::size_t i = 0; i < map.free.free.size(); ++i)
    if (map.free.free[i]) free_cells.push_back(i);
  const auto centre = [&](std::size_t i) {
    return Eigen::Vector2d(map.free.origin_x + (i % map.free.width + 0.5) * map.free.resolution,
                           map.free.origin_y + (i / map.free.width + 0.5) * map.free.resolution);
  };
  // Static clearance of every cell centre, for the grid check.
  const core::SiteIndex site_index(planner->sites(), 0.5);
  std::vector<float> clearance(map.free.free.size(), 0.0f);
  for (std::size_t i : free_cells)
    clearance[i] = static_cast<float>(site_index.nearestDistance(centre(i)));
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, free_cells.size() - 1);
  std::vector<double> total_ms, update_ms, build_ms, window_sites, static_ms;
  const double disc_r = 0.15;
  for (int attempt = 0; row.cases < cases && attempt < 100 * cases; ++attempt) {
    const Eigen::Vector2d start = centre(free_cells[pick(rng)]);
    const Eigen::Vector2d goal = centre(free_cells[pick(rng)]);
    if ((goal - start).norm() < 4.0 || planner->clearanceAt(start) < 0.5 ||
        planner->clearanceAt(goal) < 0.5)
      continue;
    const core::PlanResult direct = planner->plan(start, goal);
    if (!direct.ok() || direct.length < along + 1.0) continue;
    const Eigen::Vector2d box = alongPath(direct.path, along);
    if ((box - goal).norm() < 1.0) continue;
    ++row.cases;
    static_ms.push_back(direct.total_ms);
    // The scan: the disc's near half, and the walls within 4 m.
    std::vector<Eigen::Vector2d> returns, disc;
    const Eigen::Vector2d towards = (start - box).normalized();
    const double a0 = std::atan2(towards.y(), towards.x());
    for (double a = -M_PI / 2; a <= M_PI / 2 + 1e-9; a += 0.02 / disc_r)
      returns.push_back(box + disc_r * Eigen::Vector2d(std::cos(a0 + a), std::sin(a0 + a)));
    for (int i = 0; i < 32; ++i) {
      const double a = 2.0 * M_PI * i / 32;
      disc.push_back(box + disc_r * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    for (const auto& s : planner->sites())
      if ((s - start).norm() < 4.0) returns.push_back(s);
    core::LiveObstacles layer{core::LiveObstaclesConfig()};
    const auto t0 = Clock::now();
    layer.update(start, returns, 0.0,
                 [&](const Eigen::Vector2d& p) { return planner->clearanceAt(p); });
    const std::vector<Eigen::Vector2d> obstacles = layer.points();
    update_ms.push_back(msSince(t0));
    core::LivePlanInfo info;
    const core::PlanResult r = live_planner.plan(start, goal, obstacles, &info);
    total_ms.push_back(msSince(t0));
    if (info.window_sites > 0) {
      build_ms.push_back(info.window_build_ms);
      window_sites.push_back(static_cast<double>(info.window_sites));
    }
    const bool grid =
        gridConnects(map.free, clearance, config.edgeClearance(), box, disc_r, start, goal);
    row.grid_connected += grid;
    if (grid && !r.ok()) {
      ++row.misses;
      std::fprintf(stderr, "# %s miss: (%.2f, %.2f) -> (%.2f, %.2f), box (%.2f, %.2f): %s\n",
                   name.c_str(), start.x(), start.y(), goal.x(), goal.y(), box.x(), box.y(),
                   r.reason.c_str());
    }
    if (!r.ok()) continue;
    ++row.planned;
    row.by_map += info.route == core::LivePlanInfo::Route::kMap;
    row.by_window += info.route == core::LivePlanInfo::Route::kWindow;
    row.by_other += info.route == core::LivePlanInfo::Route::kOtherWay;
    const double d = core::pathDistance(r.path, disc);
    if (d < config.edgeClearance() - 0.02) {  // the disc's sampled outline, 32 points
      ++row.too_close;
      std::fprintf(stderr, "# %s: path %.3f m from the disc at (%.2f, %.2f)\n", name.c_str(), d,
                   box.x(), box.y());
    }
  }
  row.ms_median = quantile(total_ms, 0.5);
  row.ms_p90 = quantile(total_ms, 0.9);
  row.update_median = quantile(update_ms, 0.5);
  row.window_build_median = quantile(build_ms, 0.5);
  row.window_sites_median = quantile(window_sites, 0.5);
  row.plan_static_median = quantile(static_ms, 0.5);
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  std::string maps_dir = "../shared/maps", flat = "data/worlds/flat.yaml";
  int cases = 100;
  unsigned seed = 1;
  double along = 1.5;
  bench::forEachOption(argc, argv, "live_replan", [&](const std::string& a, const std::string& v) {
    if (a == "--maps")
      maps_dir = v;
    else if (a == "--flat")
      flat = v;
    else if (a == "--cases")
      cases = std::max(1, std::atoi(v.c_str()));
    else if (a == "--seed")
      seed = static_cast<unsigned>(std::atoi(v.c_str()));
    else if (a == "--along")
      along = std::atof(v.c_str());
    else
      return false;
    return true;
  });
  try {
    std::vector<Row> rows;
    std::vector<std::pair<std::string, std::string>> maps;
    for (const char* name : {"cave", "maze", "warehouse008", "hall"})
      maps.emplace_back(name, maps_dir + "/" + name + ".yaml");
    maps.emplace_back("flat (demo)", flat);
    for (const auto& [name, path] : maps) {
      if (!std::filesystem::exists(path)) {
        std::printf("# skipping %s: %s not found\n", name.c_str(), path.c_str());
        continue;
      }
      rows.push_back(benchmark(name, io::loadPlannerMap(path), cases, seed, along));
    }
    std::printf(
        "\n| map | sites | cases | planned | grid connects | misses | map route / beside (window) "
        "/ other way | paths "
        "closer than the bound to the box | update + replan ms median / p90 | update ms median | "
        "window build ms median | window sites median | map plan ms median (no box) |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const auto& r : rows)
      std::printf(
          "| %s | %zu | %d | %d | %d | %d | %d / %d / %d | %d | %.2f / %.2f | %.3f | %.2f | %.0f | "
          "%.2f |\n",
          r.name.c_str(), r.sites, r.cases, r.planned, r.grid_connected, r.misses, r.by_map,
          r.by_window, r.by_other, r.too_close, r.ms_median, r.ms_p90, r.update_median,
          r.window_build_median, r.window_sites_median, r.plan_static_median);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "live_replan: %s\n", e.what());
    return 1;
  }
  return 0;
}
