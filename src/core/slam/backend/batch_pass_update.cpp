// BatchPass::updateMap / adoptInPlace: a correction's map by re-inserting the scans that moved
// (batch_pass.hpp), instead of rebuild()'s whole run.
#include <chrono>
#include <cmath>

#include "sparse_nav/core/common/scan_points.hpp"
#include "sparse_nav/core/slam/backend/batch_pass.hpp"

namespace sparse_nav::core {

std::string MapUpdateTolerance::validate() const {
  if (!(xy >= 0.0) || !std::isfinite(xy)) return "map update tolerance xy must be >= 0";
  if (!(yaw >= 0.0) || !std::isfinite(yaw)) return "map update tolerance yaw must be >= 0";
  return {};
}

std::vector<ScanPoints> BatchPass::parts(const Entry& e, const Mapper& mapper) {
  // As processScanAt / processPointsAt make them (insert()).
  std::vector<ScanPoints> out;
  if (e.scan) {
    out.push_back(scanToPoints(*e.scan, mapper.config().scan));
  } else {
    out.reserve(e.sensors.size());
    for (const SensorPoints& s : e.sensors) out.push_back(mapper.filterPoints(s));
  }
  return out;
}

MapUpdateStats BatchPass::updateMap(Mapper& map, const std::vector<Pose2>& poses,
                                    const MapUpdateTolerance& tolerance) const {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  MapUpdateStats st;
  const std::vector<Pose2>& now = map.trajectory();
  const std::size_t have = now.size();
  const std::size_t n = std::min(poses.size(), entries_.size());
  st.points_before = map.map().size();
  if (n < have || !tolerance.validate().empty()) return st;
  std::size_t first = have;
  for (std::size_t k = 0; k < have; ++k) {
    const double dxy = std::hypot(poses[k].x - now[k].x, poses[k].y - now[k].y);
    const double dyaw = std::abs(normalizeAngle(poses[k].yaw - now[k].yaw));
    if (!(dxy <= tolerance.xy) || !(dyaw <= tolerance.yaw)) {
      first = k;
      break;
    }
  }
  // Point-by-point removal costs about a quarter of an insertion (bench/RESULTS.md, session 13):
  // past three quarters of the scans, starting over is cheaper.
  constexpr double kFromScratchShare = 0.75;
  if (static_cast<double>(have - first) > kFromScratchShare * static_cast<double>(have)) first = 0;
  if (!map.rewindTo(first, [this, &map](std::size_t k) { return parts(*entries_[k], map); }))
    return st;
  st.points_removed = st.points_before - map.map().size();
  for (std::size_t k = first; k < n; ++k) insert(*entries_[k], poses[k], map);
  st.updated = true;
  st.from_scratch = first == 0 && have > 0;
  st.first = first;
  st.scans = n;
  st.reinserted = have - first;
  st.appended = n - have;
  st.points_after = map.map().size();
  st.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return st;
}

std::optional<Pose2> BatchPass::adoptInPlace(Mapper& map, const std::vector<Pose2>& poses,
                                             const MapUpdateTolerance& tolerance,
                                             MapUpdateStats* stats) {
  const std::size_t n = std::min(poses.size(), entries_.size());
  if (n == 0) return std::nullopt;
  // As adopt(): the scans after the corrected ones ride on the last corrected one.
  const Pose2 correction = poses[n - 1] * poses_[n - 1].inverse();
  std::vector<Pose2> all(poses.begin(), poses.begin() + static_cast<std::ptrdiff_t>(n));
  for (std::size_t k = n; k < entries_.size(); ++k) all.push_back(correction * poses_[k]);
  const Pose2 before = map.pose();
  const MapUpdateStats st = updateMap(map, all, tolerance);
  if (stats) *stats = st;
  if (!st.updated) return std::nullopt;
  poses_ = std::move(all);
  map.setPose(correction * before, entries_.back()->batch.odometry);
  return correction;
}

}  // namespace sparse_nav::core
