#pragma once
// ICP targets over the 2D sparse map (see alignIcp's Target requirements in icp.hpp).

#include <Eigen/Core>
#include <cstdint>

#include "sparse_nav/core/slam/nearest_point_field.hpp"
#include "sparse_nav/core/slam/sparse_point_map.hpp"

namespace sparse_nav::core {

/// The fast path: the field's nearest-point lookup (one array read), then the exact point and
/// normal from the map; farther than max_distance counts as no correspondence.
///
/// With a `viewpoint` (the sensor's position in the map frame, roughly), a map point whose
/// normal faces away from it is no correspondence: it is the other face of a thin wall. The
/// ε_D rule keeps only one face of a wall thinner than ε_D (the one seen first), so a scan from
/// the other side would otherwise be pulled onto the far face, by the wall's thickness.
struct FieldIcpTarget {
  const NearestPointField& field;
  const SparsePointMap2& map;
  const Eigen::Vector2d* viewpoint = nullptr;  ///< null: every face counts
  /// cos of the largest angle between a map normal and the direction to the viewpoint.
  /// cos of the largest angle between a map normal and the direction to the viewpoint (a
  /// little past 90 degrees: normals of grazing surfaces are noisy).
  static constexpr double kMinFacing = -0.2;
  bool nearest(const Eigen::Vector2d& q, double max_distance, Eigen::Vector2d& point,
               Eigen::Vector2d& normal) const {
    const std::int32_t i = field.nearestIndex(q);
    if (i < 0) return false;
    const auto& p = map.point(static_cast<std::uint32_t>(i));
    if ((p.position - q).squaredNorm() > max_distance * max_distance) return false;
    if (viewpoint && p.normal.squaredNorm() > 0.5) {
      const Eigen::Vector2d to_view = *viewpoint - p.position;
      if (p.normal.dot(to_view) < kMinFacing * to_view.norm()) return false;
    }
    point = p.position;
    normal = p.normal;
    return true;
  }
};

}  // namespace sparse_nav::core
