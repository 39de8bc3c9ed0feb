#pragma once
// A map_server map (YAML + PGM: gmapping, slam_toolbox, a floor plan) as a sparse point map the
// Slam can localize in: map points = centres of occupied cells (>= 65, map_saver's threshold)
// that touch a free 8-neighbour (the wall surface), thinned by the eps_d rule; their normals by
// PCA over the points within normal_radius (a few eps_d: the thinned wall), facing
// the free side; free space = the free cells
// (0..25), as observed often (so the relocalization's free-space test trusts them); one keyframe
// at the origin. Unknown cells are neither: the frontier of an unexplored region is not a wall.
#include <string>

#include "sparse_nav/core/slam/map_snapshot.hpp"
#include "sparse_nav/io/map_server_map.hpp"

namespace sparse_nav::io {

/// Throws core::InputError when the map has no wall cell next to free space.
core::MapSnapshot snapshotFromMapServer(const MapServerMap& map, double eps_d,
                                        double free_resolution, double normal_radius = 0.5);

/// A map for localization: the sparse map file (io/map_file.hpp) when `path` starts with its
/// magic, else a map_server YAML converted as above. Throws core::InputError naming the file.
core::MapSnapshot loadLocalizationMap(const std::string& path, double eps_d,
                                      double free_resolution);

}  // namespace sparse_nav::io
