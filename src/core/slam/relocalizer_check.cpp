#include "sparse_nav/core/slam/relocalizer_check.hpp"

#include <algorithm>
#include <cmath>

namespace sparse_nav::core {

std::string ViewCheckConfig::validate() const {
  if (!(max_range > 0.0) || !std::isfinite(max_range)) return "view check max_range must be > 0";
  if (!(margin > 0.0) || !(hit_tolerance > 0.0) || !std::isfinite(margin) ||
      !std::isfinite(hit_tolerance))
    return "view check margin and hit_tolerance must be > 0";
  if (!(min_incidence >= 0.0 && min_incidence < 1.0))
    return "view check min_incidence must be in [0, 1)";
  return {};
}

namespace {

struct Beam {
  double bearing;
  double range;
};

}  // namespace

ViewCheck checkView(const SparsePointMap2& map, const Pose2& pose,
                    const std::vector<ScanPoints>& parts, const ViewCheckConfig& config) {
  ViewCheck out;
  std::vector<std::uint32_t> near;
  std::vector<Beam> beams;
  for (const ScanPoints& sp : parts) {
    const Eigen::Vector2d origin = pose.transform(sp.sensor_origin);
    // Every return by bearing in the map frame. Not the no-return beams: a dropout (a dark or
    // shiny surface, glass) is not evidence that nothing is there (on the Intel log, 15
    // dropouts of one scan at the right place "passed" 29 map points).
    beams.clear();
    beams.reserve(sp.points.size());
    for (const auto& p : sp.points) {
      const Eigen::Vector2d d = pose.transform(p) - origin;
      beams.push_back({std::atan2(d.y(), d.x()), d.norm()});
    }
    if (beams.size() < 3) continue;
    std::sort(beams.begin(), beams.end(),
              [](const Beam& a, const Beam& b) { return a.bearing < b.bearing; });
    // The beam spacing: the median gap between neighbouring bearings (a scan with a blind
    // sector must not count as sparse everywhere).
    std::vector<double> gaps;
    gaps.reserve(beams.size());
    for (std::size_t k = 1; k < beams.size(); ++k)
      gaps.push_back(beams[k].bearing - beams[k - 1].bearing);
    std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
    const double max_gap = 2.5 * std::max(gaps[gaps.size() / 2], 1e-4);
    near.clear();
    map.radiusSearch(origin, config.max_range, near);
    for (const std::uint32_t i : near) {
      const auto& point = map.point(i);
      const Eigen::Vector2d d = point.position - origin;
      const double range = d.norm();
      if (range < 1e-6) continue;
      // A surface met at a grazing angle is no evidence either way; nor is its back (its
      // front is nearer the laser and answers for it).
      if (point.normal.squaredNorm() > 0.5) {
        const double cos_incidence = point.normal.dot(-d / range);
        if (cos_incidence < config.min_incidence) continue;
      }
      const double bearing = std::atan2(d.y(), d.x());
      auto hi = std::lower_bound(beams.begin(), beams.end(), bearing,
                                 [](const Beam& b, double v) { return b.bearing < v; });
      const Beam& right = hi == beams.end() ? beams.front() : *hi;
      const Beam& left = hi == beams.begin() ? beams.back() : *(hi - 1);
      double gap = right.bearing - left.bearing;
      if (gap < 0.0) gap += 2.0 * M_PI;
      if (gap > max_gap) continue;  // a gap in the scan is no evidence
      if (std::abs(left.range - range) < config.hit_tolerance ||
          std::abs(right.range - range) < config.hit_tolerance) {
        ++out.hit;
        continue;
      }
      const double beyond = range + config.margin;
      if (left.range > beyond && right.range > beyond) ++out.seen_through;
    }
  }
  return out;
}

}  // namespace sparse_nav::core
