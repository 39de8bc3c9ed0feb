#pragma once
// Taking points out of a sparse map and its nearest-point field as if they had never been added
// (the map keeps up with what the laser sees through; mapper_forget.cpp).

#include <cstdint>
#include <functional>
#include <vector>

#include "sparse_nav/core/slam/nearest_point_field.hpp"
#include "sparse_nav/core/slam/sparse_point_map.hpp"

namespace sparse_nav::core {

/// Removes the points flagged in `remove` (by index) from `map` and `field`. Indices stay dense:
/// a removed point's index is taken by the map's last point, and `moved(from, to)` is called for
/// each such move so that per-point data can follow. Cost: the removed points' discs, not the map.
void removeMapPoints(SparsePointMap2& map, NearestPointField& field,
                     const std::vector<bool>& remove,
                     const std::function<void(std::uint32_t from, std::uint32_t to)>& moved);

}  // namespace sparse_nav::core
