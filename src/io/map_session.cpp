#include "sparse_nav/io/map_session.hpp"

#include <memory>
#include <utility>

namespace sparse_nav::io {

MapFile mapFileOf(const core::Mapper& mapper, const core::BatchPass* record,
                  const std::vector<core::BatchLoop>& loops) {
  return mapFileOf(mapper.snapshot(), mapper.pose(), record, loops);
}

MapFile mapFileOf(core::MapSnapshot map, const core::Pose2& pose, const core::BatchPass* record,
                  const std::vector<core::BatchLoop>& loops) {
  MapFile file;
  file.map = std::move(map);
  file.robot_pose = pose;
  if (record) {
    file.scans = record->recordedScans();
    for (const core::BatchLoop& l : loops)
      if (l.from >= 0 && l.from < l.to && static_cast<std::size_t>(l.to) < file.scans.size())
        file.loops.push_back(l);
  }
  return file;
}

MapFileView mapFileViewOf(const core::MapSnapshot& map, const core::Pose2& pose,
                          const core::BatchPass* record,
                          const std::vector<core::BatchLoop>& loops) {
  MapFileView view;
  view.map = &map;
  view.robot_pose = pose;
  if (record) {
    view.scan_count = record->size();
    // Scan k made when asked (its points are derived): held until the next one is asked for
    // (the encoder reads one scan at a time).
    view.scan_of = [record, held = std::make_shared<core::RecordedScan>()](
                       std::size_t k) -> const core::RecordedScan& {
      *held = record->recordedScan(k);
      return *held;
    };
    view.pose_of = [record](std::size_t k) { return record->poses()[k]; };
    for (const core::BatchLoop& l : loops)  // as mapFileOf keeps them
      if (l.from >= 0 && l.from < l.to && static_cast<std::size_t>(l.to) < view.scan_count)
        view.loops.push_back(l);
  }
  return view;
}

SessionStart sessionStart(const MapFile& file, const std::optional<core::Pose2>& initial_pose) {
  if (initial_pose) return {initial_pose, "initial_pose"};
  if (file.robot_pose) return {file.robot_pose, "saved pose"};
  return {std::nullopt, "global search"};
}

SessionStart continueMapping(const MapFile& file, const std::optional<core::Pose2>& initial_pose,
                             core::Mapper& mapper, core::BatchPass& record) {
  mapper.loadSnapshot(file.map);  // validates first; throws before replacing anything
  record.clear();
  record.restore(file.scans);
  record.restartOdometry();
  SessionStart start = sessionStart(file, initial_pose);
  if (start.pose) {
    mapper.setPose(*start.pose);
  } else if (!mapper.requestRelocalization(std::nullopt, 0.0, 0.0).empty()) {
    // An empty map: nothing to search; the first scan starts it at the origin.
    start.source = "origin (empty map)";
  }
  return start;
}

}  // namespace sparse_nav::io
