// Mapper::rewindTo: the scans from one on taken back out of the map, so that a correction can
// insert them again at their corrected poses (BatchPass::updateMap) instead of rebuilding the
// whole map: the cost follows the scans that moved, not the run.
#include <algorithm>

#include "sparse_nav/core/slam/map_point_removal.hpp"
#include "sparse_nav/core/slam/mapper.hpp"

namespace sparse_nav::core {

bool Mapper::rewindTo(std::size_t first, const ScanPartsOf& parts_of) {
  if (config_.forget_seen_through || config_.hold_in_free_space || trimmed_) return false;
  if (first >= trajectory_.size()) return true;
  // Keyframe ids count every processed scan since the reset (or from the loaded map's last).
  const auto base = static_cast<std::uint32_t>(next_keyframe_ - trajectory_.size());
  const auto first_keyframe = static_cast<std::uint32_t>(base + first);

  if (first_keyframe == 0) {
    // Everything goes: clearing is cheaper than taking it out piece by piece, and the grid's
    // window starts afresh as a rebuild's would.
    map_.clear();
    field_.clear();
    free_.clear();
    see_through_.clear();
    pyramid_ = ScorePyramid();
  } else {
    for (std::size_t k = first; k < trajectory_.size(); ++k)
      if (cast_[k]) uncastScan(trajectory_[k], parts_of(k));
    std::vector<bool> remove(map_.size(), false);
    bool any = false;
    for (std::uint32_t i = 0; i < map_.size(); ++i)
      if (map_.point(i).keyframe >= first_keyframe) any = remove[i] = true;
    if (any) {
      // Forgetting is off (see_through_ is unused); the relocalizer's view of the map changed.
      removeMapPoints(map_, field_, remove, nullptr);
      pyramid_ = ScorePyramid();
    }
  }

  keyframes_.erase(std::find_if(keyframes_.begin(), keyframes_.end(),
                                [first_keyframe](const MapSnapshot::Keyframe& kf) {
                                  return kf.id >= first_keyframe;
                                }),
                   keyframes_.end());
  trajectory_.resize(first);
  cast_.resize(first);
  next_keyframe_ = first_keyframe;
  initialized_ = !trajectory_.empty();
  if (initialized_) pose_ = trajectory_.back();
  last_delta_ = Pose2();
  return true;
}

void Mapper::uncastScan(const Pose2& pose, const std::vector<ScanPoints>& parts) {
  for (const ScanPoints& sp : parts)
    free_.removeScan(pose.transform(sp.sensor_origin), rayEnds(pose, sp));
}

}  // namespace sparse_nav::core
