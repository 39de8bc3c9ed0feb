#include "sparse_nav/core/planner/live_obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace sparse_nav::core {
namespace {

bool finitePositive(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

std::string LiveObstaclesConfig::validate() const {
  if (!(unexplained_margin >= 0.0) || !std::isfinite(unexplained_margin))
    return "unexplained_margin must be >= 0 m, got " + std::to_string(unexplained_margin);
  if (!finitePositive(max_range))
    return "max_range must be > 0 m, got " + std::to_string(max_range);
  if (!(persistence >= 0.0) || !std::isfinite(persistence))
    return "persistence must be >= 0 s, got " + std::to_string(persistence);
  if (!finitePositive(cell)) return "cell must be > 0 m, got " + std::to_string(cell);
  if (!(see_through_margin >= 0.0) || !std::isfinite(see_through_margin))
    return "see_through_margin must be >= 0 m, got " + std::to_string(see_through_margin);
  if (!(time_jump_tolerance >= 0.0) || !std::isfinite(time_jump_tolerance))
    return "time_jump_tolerance must be >= 0 s, got " + std::to_string(time_jump_tolerance);
  if (!(moving_age >= 0.0) || !std::isfinite(moving_age))
    return "moving_age must be >= 0 s, got " + std::to_string(moving_age);
  if (!(moving_radius >= 0.0) || !std::isfinite(moving_radius))
    return "moving_radius must be >= 0 m, got " + std::to_string(moving_radius);
  return {};
}

LiveObstacles::LiveObstacles(const LiveObstaclesConfig& config) : config_(config) {
  if (const std::string error = config.validate(); !error.empty())
    throw std::invalid_argument("LiveObstaclesConfig: " + error);
}

std::int64_t LiveObstacles::keyOf(const Eigen::Vector2d& p) const {
  const auto x = static_cast<std::int64_t>(std::floor(p.x() / config_.cell));
  const auto y = static_cast<std::int64_t>(std::floor(p.y() / config_.cell));
  // Shifted as unsigned: a left shift of a negative value is undefined (UBSan found it on the
  // fault suite, a robot at x < 0).
  return static_cast<std::int64_t>((static_cast<std::uint64_t>(x) << 32) ^
                                   (static_cast<std::uint64_t>(y) & 0xFFFFFFFFULL));
}

void LiveObstacles::clear() {
  cells_.clear();
  vacated_.clear();
}

int LiveObstacles::expire(double time) {
  int dropped = 0;
  for (auto it = cells_.begin(); it != cells_.end();) {
    if (it->second.last_seen < time - config_.persistence) {
      it = cells_.erase(it);
      ++dropped;
    } else {
      ++it;
    }
  }
  return dropped;
}

int LiveObstacles::clearSeenThrough(const Eigen::Vector2d& origin,
                                    const std::vector<Eigen::Vector2d>& returns) {
  if (cells_.empty() || returns.size() < 2) return 0;
  // The returns by bearing from the sensor. An obstacle is seen through when the two returns
  // that bracket its bearing (no farther apart than a few beam spacings: a gap is no evidence)
  // both lie beyond it by the margin.
  std::vector<std::pair<double, double>> beams;  // (bearing, range)
  beams.reserve(returns.size());
  for (const auto& r : returns) {
    const Eigen::Vector2d d = r - origin;
    if (std::isfinite(d.x()) && std::isfinite(d.y()))
      beams.emplace_back(std::atan2(d.y(), d.x()), d.norm());
  }
  if (beams.size() < 2) return 0;
  std::sort(beams.begin(), beams.end());
  const double spacing = (beams.back().first - beams.front().first) / (beams.size() - 1);
  const double max_gap = 2.5 * spacing;
  int dropped = 0;
  for (auto it = cells_.begin(); it != cells_.end();) {
    const Eigen::Vector2d d = it->second.point - origin;
    const double bearing = std::atan2(d.y(), d.x()), range = d.norm();
    auto hi = std::lower_bound(beams.begin(), beams.end(), std::make_pair(bearing, -1.0));
    // Bracketing returns, wrapping round at +-pi for a full circle.
    const auto& right = hi == beams.end() ? beams.front() : *hi;
    const auto& left = hi == beams.begin() ? beams.back() : *(hi - 1);
    double gap = right.first - left.first;
    if (gap < 0.0) gap += 2.0 * M_PI;
    const double beyond = range + config_.see_through_margin;
    if (gap <= max_gap && left.second > beyond && right.second > beyond) {
      vacated_.push_back({it->second.point, last_time_});
      it = cells_.erase(it);
      ++dropped;
    } else {
      ++it;
    }
  }
  return dropped;
}

LiveObstacles::UpdateStats LiveObstacles::update(
    const Eigen::Vector2d& origin, const std::vector<Eigen::Vector2d>& returns, double time,
    const std::function<double(const Eigen::Vector2d&)>& map_distance) {
  UpdateStats stats;
  if (!std::isfinite(time) || !std::isfinite(origin.x()) || !std::isfinite(origin.y()))
    return stats;
  if (time < last_time_ - config_.time_jump_tolerance) {
    stats.cleared = !cells_.empty();
    clear();
  }
  last_time_ = time;
  vacated_.erase(
      std::remove_if(vacated_.begin(), vacated_.end(),
                     [&](const Vacated& v) { return v.time < time - config_.moving_age; }),
      vacated_.end());
  stats.expired = expire(time);
  stats.seen_through = clearSeenThrough(origin, returns);
  const double max_range2 = config_.max_range * config_.max_range;
  for (const auto& r : returns) {
    if (!std::isfinite(r.x()) || !std::isfinite(r.y())) continue;
    if ((r - origin).squaredNorm() > max_range2) continue;
    if (map_distance(r) <= config_.unexplained_margin) continue;
    const auto [it, created] = cells_.try_emplace(keyOf(r));
    Cell& cell = it.value();
    if (created) cell.first_seen = time;
    cell.point = r;
    cell.last_seen = time;
    ++stats.unexplained;
  }
  return stats;
}

std::vector<Eigen::Vector2d> LiveObstacles::points() const {
  std::vector<Eigen::Vector2d> out;
  out.reserve(cells_.size());
  for (const auto& [key, cell] : cells_) out.push_back(cell.point);
  // A hash map's order is arbitrary: sorted, the same obstacles give the same sites.
  std::sort(out.begin(), out.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  return out;
}

std::vector<Eigen::Vector2d> LiveObstacles::movingPoints() const {
  std::vector<Eigen::Vector2d> out;
  if (vacated_.empty()) return out;
  const double r2 = config_.moving_radius * config_.moving_radius;
  for (const auto& [key, cell] : cells_) {
    if (cell.first_seen < last_time_ - config_.moving_age) continue;
    for (const Vacated& v : vacated_)
      if ((v.point - cell.point).squaredNorm() <= r2) {
        out.push_back(cell.point);
        break;
      }
  }
  std::sort(out.begin(), out.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  return out;
}

}  // namespace sparse_nav::core
