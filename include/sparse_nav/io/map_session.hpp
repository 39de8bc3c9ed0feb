#pragma once
// Mapping sessions over map files: what a running map saves (the map, the record of scans the
// batch pass corrects, the robot's pose) and how a later session continues it, so that its
// batch pass (the Slam's ~optimize, core::BatchPass) covers every session.
//
// The frames of a continued session: the map frame is the saved map's. The new session's
// odometry starts anew (another odometry frame), so its first recorded scan is marked
// (BatchPass::restartOdometry): no odometry edge joins the sessions; the scans' registrations
// against the one map do. The robot's start pose in the saved map (sessionStart):
//   1. the initial pose given (the Slam's initial_pose parameter), if any;
//   2. else the robot's pose when the map was saved (a version 2 file): a robot restarted
//      where it stopped;
//   3. else (a version 1 file, a map_server map) none: the whole map is searched with the
//      next scans (Mapper::requestRelocalization), which the robot then maps from.
// A robot moved while off is placed with rviz's "2D Pose Estimate" or ~relocalize.

#include <optional>
#include <string>

#include "sparse_nav/core/slam/backend/batch_pass.hpp"
#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/io/map_file.hpp"

namespace sparse_nav::io {

/// What the map file of a running map holds: its map and the robot's pose, and `record`'s scans
/// with their poses when the record covers the map (`record` may be null: no record). `loops`:
/// the loop edges of the last correction (indices into the record; others are left out).
MapFile mapFileOf(core::MapSnapshot map, const core::Pose2& pose, const core::BatchPass* record,
                  const std::vector<core::BatchLoop>& loops = {});
/// The same of a mapper (its snapshot and pose).
MapFile mapFileOf(const core::Mapper& mapper, const core::BatchPass* record,
                  const std::vector<core::BatchLoop>& loops = {});

/// mapFileOf's content as a view (io/map_file.hpp), for saveMapFile without a copy of the map's
/// record: `map` and `record` must outlive it.
MapFileView mapFileViewOf(const core::MapSnapshot& map, const core::Pose2& pose,
                          const core::BatchPass* record,
                          const std::vector<core::BatchLoop>& loops = {});

struct SessionStart {
  std::optional<core::Pose2> pose;  ///< none: search the whole map
  std::string source;               ///< "initial_pose", "saved pose", "global search"
};
/// The rule in the header comment.
SessionStart sessionStart(const MapFile& file, const std::optional<core::Pose2>& initial_pose);

/// Continues `file` in `mapper` (mapping mode) and `record`: the map loaded, the record restored
/// (empty when the file has none), the next recorded scan marked as an odometry restart, and
/// tracking started by sessionStart. Throws std::invalid_argument (the mapper untouched) when
/// the map does not fit the mapper; returns the start.
SessionStart continueMapping(const MapFile& file, const std::optional<core::Pose2>& initial_pose,
                             core::Mapper& mapper, core::BatchPass& record);

}  // namespace sparse_nav::io
