#pragma once
// A map_server map as the simulator's world (core::sim::OccupancyWorld).

#include "sparse_nav/core/sim/occupancy_world.hpp"
#include "sparse_nav/io/map_server_map.hpp"

namespace sparse_nav::io {

/// Occupancy >= 50 is an obstacle, 0..49 free; unknown (-1) is an obstacle when
/// `unknown_is_occupied` (the robot cannot drive into space nobody has seen), else free.
/// Throws core::InputError for a rotated origin (origin yaw != 0 is not supported).
core::sim::OccupancyWorld toSimWorld(const MapServerMap& map, bool unknown_is_occupied = true);

}  // namespace sparse_nav::io
