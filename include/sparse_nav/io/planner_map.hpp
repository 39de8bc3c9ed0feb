#pragma once
// The planner's inputs from a map on disk: the sites (points the Voronoi diagram is built from)
// and the observed-free-space mask. Two sources:
//  - the SLAM's sparse map file (io/map_file.hpp): sites = the map points, free = cells of its
//    free-space grid observed free at least once;
//  - a map_server YAML + PGM (io/map_server_map.hpp): sites = centres of occupied cells
//    (occupancy >= 65, map_saver's threshold) with at least one free 8-neighbour — the wall
//    surface; a wall's interior adds nothing to the diagram inside the free space but costs
//    time. Free = occupancy 0..25 (map_saver's free range); unknown (-1) is never free.
//    8 neighbours rather than 4 so that a wall cell touching free space only at a corner (a
//    diagonal wall) is still a site, and a diagonal chain of wall cells leaves no gap.
//    Unknown cells (and the cells just outside the image) with a free 8-neighbour are sites
//    too: the planner never enters unknown space, so for it a frontier is a wall. Without them
//    free space that reaches the image border or an unknown region has no Voronoi edges (they
//    leave the hull or the free mask), so start and goal there could not be joined to the graph.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sparse_nav/core/planner/free_mask.hpp"
#include "sparse_nav/core/slam/map_snapshot.hpp"
#include "sparse_nav/io/map_server_map.hpp"

namespace sparse_nav::io {

struct PlannerMap {
  std::vector<Eigen::Vector2d> sites;  ///< map frame (m)
  core::FreeMask free;                 ///< observed free space
  std::string source;                  ///< "sparse_map" or "map_server"
  std::size_t frontier_sites = 0;      ///< map_server: sites on unknown cells (see above)
};

PlannerMap plannerMapFromSnapshot(const core::MapSnapshot& snapshot);
PlannerMap plannerMapFromMapServer(const MapServerMap& map);
/// The free mask alone (free = occupancy 0..25), as plannerMapFromMapServer makes it.
core::FreeMask freeMaskFromMapServer(const MapServerMap& map);

/// Reads `path`: a sparse map file when it starts with the map file's magic, otherwise a
/// map_server YAML. Throws core::InputError naming the file and the problem.
PlannerMap loadPlannerMap(const std::string& path);

}  // namespace sparse_nav::io
