// The map keeps up: map points that the laser repeatedly sees through leave the map (a person
// who stood still, a door since opened). See MapperConfig::forget_seen_through.
#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "sparse_nav/core/slam/map_point_removal.hpp"
#include "sparse_nav/core/slam/mapper.hpp"

namespace sparse_nav::core {

namespace {

/// Rays through a point's cell beyond its returns (the hold's balance) for the point to leave
/// at a view that sees through it: more than two scans' rays through a cell 0.4 m from the
/// laser (about 14 each), a dozen scans' at 3 m.
constexpr int kLeaveMargin = 32;

struct Beam {
  double bearing;
  double range;
  bool no_return;  ///< no return up to the laser's range: no evidence either way
};

}  // namespace

int Mapper::forgetSeenThrough(const Pose2& pose, const std::vector<ScanPoints>& parts) {
  see_through_.resize(map_.size());
  std::vector<bool> remove;
  std::vector<std::uint32_t> near;
  int removing = 0;
  for (const ScanPoints& sp : parts) {
    const Eigen::Vector2d origin = pose.transform(sp.sensor_origin);
    // Every beam by bearing: returns, and no-return beams. A no-return beam keeps its place in
    // the bearing order (it is no gap in the scan) but is no evidence that the laser saw
    // through a point: glass, a dark or glossy surface, a face met at a steep angle return
    // nothing as well. On edmonton (35 % of the beams beyond the range or without a return)
    // such beams took wall points out, and the hold (below, mapper_hold.cpp) then kept them
    // out: the map thinned where the robot had to register next (bench/RESULTS.md, session 17,
    // "no-return beams").
    std::vector<Beam> beams;
    beams.reserve(sp.points.size() + sp.no_return_ends.size());
    for (const auto* set : {&sp.points, &sp.no_return_ends})
      for (const auto& p : *set) {
        const Eigen::Vector2d d = pose.transform(p) - origin;
        beams.push_back({std::atan2(d.y(), d.x()), d.norm(), set == &sp.no_return_ends});
      }
    if (beams.size() < 3) continue;
    std::sort(beams.begin(), beams.end(),
              [](const Beam& a, const Beam& b) { return a.bearing < b.bearing; });
    const double spacing = (beams.back().bearing - beams.front().bearing) / (beams.size() - 1);
    const double max_gap = 2.5 * spacing;  // a gap in the scan is no evidence
    near.clear();
    map_.radiusSearch(origin, config_.forget_max_range, near);
    for (const std::uint32_t i : near) {
      const auto& point = map_.point(i);
      const Eigen::Vector2d d = point.position - origin;
      const double range = d.norm();
      if (range < 1e-6) continue;
      const double bearing = std::atan2(d.y(), d.x());
      auto hi = std::lower_bound(beams.begin(), beams.end(), bearing,
                                 [](const Beam& b, double v) { return b.bearing < v; });
      const Beam& right = hi == beams.end() ? beams.front() : *hi;
      const Beam& left = hi == beams.begin() ? beams.back() : *(hi - 1);
      double gap = right.bearing - left.bearing;
      if (gap < 0.0) gap += 2.0 * M_PI;
      if (gap > max_gap) continue;
      if (left.no_return || right.no_return) continue;
      const double hit_tolerance = 0.5 * config_.map.eps_d;
      if (std::abs(left.range - range) < hit_tolerance ||
          std::abs(right.range - range) < hit_tolerance) {
        see_through_[i] = SeeThrough();  // seen: it is there
        continue;
      }
      const double beyond = range + config_.forget_margin;
      if (!(left.range > beyond && right.range > beyond)) continue;
      // A surface met at a grazing angle is no evidence (the beams slide along the wall).
      if (point.normal.squaredNorm() > 0.5 &&
          std::abs(point.normal.dot(d / range)) < config_.forget_min_incidence)
        continue;
      // With the hold, a point seen through now whose cell has been seen through by
      // kLeaveMargin more rays than it returned goes at once: the hold would not let it in now
      // (it joins at a balance >= 0 and leaves below -kLeaveMargin: hysteresis on many rays,
      // never one beam). A person who stood beside the robot long enough to join, and was then
      // seen through from afar, leaves no wall even when the robot never comes back near.
      if (config_.hold_in_free_space && holdBalance(point.position) < -kLeaveMargin) {
        if (remove.empty()) remove.assign(map_.size(), false);
        if (!remove[i]) ++removing;
        remove[i] = true;
        continue;
      }
      SeeThrough& st = see_through_[i];
      const Eigen::Vector2f here = origin.cast<float>();
      if (st.count > 0 && (here - st.from).norm() < config_.forget_view_spacing) continue;
      st.from = here;
      if (st.count < 255) ++st.count;
      if (st.count >= config_.forget_after) {
        if (remove.empty()) remove.assign(map_.size(), false);
        if (!remove[i]) ++removing;
        remove[i] = true;
      }
    }
  }
  if (removing > 0) removePoints(remove);
  return removing;
}

void removeMapPoints(SparsePointMap2& map, NearestPointField& field,
                     const std::vector<bool>& remove,
                     const std::function<void(std::uint32_t, std::uint32_t)>& moved) {
  // Highest index first: the last point, which takes a removed one's index, is then never one
  // still to be removed.
  std::vector<Eigen::Vector2d> removed;
  for (std::size_t k = remove.size(); k-- > 0;) {
    if (!remove[k] || k >= map.size()) continue;
    const auto i = static_cast<std::uint32_t>(k);
    const Eigen::Vector2d p = map.point(i).position;
    removed.push_back(p);
    const std::optional<std::uint32_t> from = map.removeSwap(i);
    field.clearDisc(p, static_cast<std::int32_t>(i));
    if (from) {
      field.renameIndex(map.point(i).position, static_cast<std::int32_t>(*from),
                        static_cast<std::int32_t>(i));
      if (moved) moved(*from, i);
    }
  }
  // What the removed points' neighbours gave their cells, back (addPoint keeps the nearest and
  // the highest score per cell).
  const double reach = 2.0 * field.config().radius + 2.0 * field.config().resolution;
  std::vector<std::uint32_t> near;
  for (const Eigen::Vector2d& p : removed) map.radiusSearch(p, reach, near);
  std::sort(near.begin(), near.end());
  near.erase(std::unique(near.begin(), near.end()), near.end());
  for (const std::uint32_t j : near) {
    const auto& q = map.point(j);
    field.addPoint(
        q.position, static_cast<std::int32_t>(j),
        [&map](std::int32_t k) { return map.point(static_cast<std::uint32_t>(k)).position; },
        q.normal);
  }
}

void Mapper::removePoints(const std::vector<bool>& remove) {
  removeMapPoints(map_, field_, remove, [this](std::uint32_t from, std::uint32_t to) {
    see_through_[to] = see_through_[from];
  });
  see_through_.resize(map_.size());
  pyramid_ = ScorePyramid();  // the relocalizer's view of the map changed
}

}  // namespace sparse_nav::core
