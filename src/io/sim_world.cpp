#include "sparse_nav/io/sim_world.hpp"

#include <cmath>
#include <cstdint>

#include "sparse_nav/core/common/input_error.hpp"

namespace sparse_nav::io {

core::sim::OccupancyWorld toSimWorld(const MapServerMap& map, bool unknown_is_occupied) {
  if (std::abs(map.origin_yaw) > 1e-9)
    throw core::InputError(map.image_path + ": a rotated map origin (yaw " +
                           std::to_string(map.origin_yaw) + ") is not supported");
  core::sim::OccupancyWorld w;
  w.width = map.width;
  w.height = map.height;
  w.resolution = map.resolution;
  w.origin_x = map.origin_x;
  w.origin_y = map.origin_y;
  w.occupied.resize(map.occupancy.size());
  for (std::size_t i = 0; i < map.occupancy.size(); ++i) {
    const std::int8_t v = map.occupancy[i];  // -1 unknown, 0..100
    w.occupied[i] = v < 0 ? (unknown_is_occupied ? 1 : 0) : (v >= 50 ? 1 : 0);
  }
  if (const std::string e = w.validate(); !e.empty())
    throw core::InputError(map.image_path + ": " + e);
  return w;
}

}  // namespace sparse_nav::io
