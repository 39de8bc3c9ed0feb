#pragma once
// A door of the simulated world: a segment that is open for `open_s` seconds, then closed for
// `closed_s`, repeating, shifted by `phase_s` (so doors need not all move at once). Closed, it is
// a wall of cells (OccupancyWorld::addSegment) for the laser, the base and the walking people.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace sparse_nav::core::sim {

struct Door {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();  ///< one end (map frame, m)
  Eigen::Vector2d b = Eigen::Vector2d::Zero();  ///< the other end
  double open_s = 30.0;
  double closed_s = 30.0;
  double phase_s = 0.0;
  /// Whether the schedule has the door open at time t (s).
  bool openAt(double t) const;
  std::string validate() const;  ///< "" or what is wrong
};

/// Doors from a flat list [x1, y1, x2, y2, open_s, closed_s, phase_s, ...] (7 numbers each), as a
/// ROS parameter gives them. Empty with `error` set when the list is malformed.
std::vector<Door> doorsFromList(const std::vector<double>& values, std::string& error);

}  // namespace sparse_nav::core::sim
