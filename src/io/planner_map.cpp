#include "sparse_nav/io/planner_map.hpp"

#include <cmath>
#include <cstring>
#include <fstream>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/map_file.hpp"

namespace sparse_nav::io {
PlannerMap plannerMapFromSnapshot(const core::MapSnapshot& snapshot) {
  PlannerMap out;
  out.source = "sparse_map";
  out.sites.reserve(snapshot.points.size());
  for (const auto& p : snapshot.points) out.sites.emplace_back(p.x, p.y);
  out.free = core::freeMaskFromSnapshot(snapshot);
  return out;
}

core::FreeMask freeMaskFromMapServer(const MapServerMap& map) {
  core::FreeMask mask;
  const int w = map.width, h = map.height;
  mask.resolution = map.resolution;
  mask.origin_x = map.origin_x;
  mask.origin_y = map.origin_y;
  mask.origin_yaw = map.origin_yaw;
  mask.width = w;
  mask.height = h;
  mask.free.assign(static_cast<std::size_t>(w) * h, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      mask.free[static_cast<std::size_t>(y) * w + x] = isFreeOccupancy(map.at(x, y));
  return mask;
}

PlannerMap plannerMapFromMapServer(const MapServerMap& map) {
  PlannerMap out;
  out.source = "map_server";
  const int w = map.width, h = map.height;
  out.free = freeMaskFromMapServer(map);
  const auto& mask = out.free;
  const double c = std::cos(map.origin_yaw), s = std::sin(map.origin_yaw);
  const auto addSite = [&](int x, int y) {
    const double lx = (x + 0.5) * map.resolution, ly = (y + 0.5) * map.resolution;
    out.sites.emplace_back(map.origin_x + c * lx - s * ly, map.origin_y + s * lx + c * ly);
  };
  const auto isFree = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < w && y < h && mask.free[static_cast<std::size_t>(y) * w + x];
  };
  const auto touchesFree = [&](int x, int y) {
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if ((dx || dy) && isFree(x + dx, y + dy)) return true;
    return false;
  };
  // Every cell that is not free and has a free 8-neighbour, including the ring of cells just
  // outside the image (the end of the known world).
  for (int y = -1; y <= h; ++y)
    for (int x = -1; x <= w; ++x) {
      if (isFree(x, y) || !touchesFree(x, y)) continue;
      const bool inside = x >= 0 && y >= 0 && x < w && y < h;
      addSite(x, y);
      if (!inside || !isOccupiedOccupancy(map.at(x, y))) ++out.frontier_sites;
    }
  return out;
}

PlannerMap loadPlannerMap(const std::string& path) {
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw core::InputError("cannot open map '" + path + "': " + std::strerror(errno));
  }
  if (isMapFile(path)) return plannerMapFromSnapshot(loadMap(path));
  return plannerMapFromMapServer(readMapServerMap(path));
}

}  // namespace sparse_nav::io
