#pragma once
// simmap's diagnostic of the map points where no wall is (issue 13 item 4): per such point,
// when it joined the map, how close the walking people came to it and when, and what the
// forgetting and the hold knew of it at the end, so that why it stayed can be read off
// (DIR/phantoms.csv).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sparse_nav/core/sim/occupancy_world.hpp"
#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/io/tum.hpp"

namespace sparse_nav::offline {

/// Per scan (aligned with the truth poses): the people's centres then.
using PeopleTrack = std::vector<std::vector<Eigen::Vector2d>>;

struct PhantomSummary {
  int points = 0;       ///< map points where no wall is
  int near_person = 0;  ///< of which a person's centre came within 0.5 m
};

/// Writes `path` (CSV, one row per point farther than 0.3 m from every wall of `world`) and
/// returns the counts. `truth` and `people` hold one entry per scan, in scan order.
PhantomSummary writePhantomReport(const std::string& path, const core::Mapper& map,
                                  const core::sim::OccupancyWorld& world,
                                  const std::vector<io::StampedPose>& truth,
                                  const PeopleTrack& people);

}  // namespace sparse_nav::offline
