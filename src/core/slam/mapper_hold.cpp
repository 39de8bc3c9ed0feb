// Mapper: new things in known free space wait (MapperConfig::hold_in_free_space). The evidence
// is counted per free-space cell, per ray: returns from the cell minus the rays of returns
// through it (hold_balance_; no-return beams are no evidence). A wall the robot explores towards
// lies in cells no ray crossed, so it joins at once; something that appears where the robot has
// seen through many times (a person walking by) has to be seen there as often before it becomes
// map.
//
// The balance is its own signed 16-bit count, not the free-space grid's 8-bit free count against
// an 8-bit return count: both of those saturate at 255 within seconds near the robot (a cell
// 0.4 m away is crossed by about 14 of the 360 rays in every scan), after which the comparison
// read 255 >= 255 and a person who had stood or walked there long enough in all joined the map
// (session 16's diagnostic, bench/RESULTS.md).
#include <algorithm>
#include <cmath>

#include "sparse_nav/core/common/grid_line.hpp"
#include "sparse_nav/core/slam/mapper.hpp"

namespace sparse_nav::core {

namespace {

/// The balance's bound either way: far above what a person standing beside the robot for
/// several seconds returns, and bounded, so that a place seen open for a long time is not held
/// against a door that closed there for ever (it joins after at most this many more returns).
constexpr int kBalanceBound = 4095;

void addClamped(std::int16_t& c, int step) {
  c = static_cast<std::int16_t>(std::clamp(c + step, -kBalanceBound, kBalanceBound));
}

}  // namespace

void Mapper::countReturns(const Pose2& pose, const std::vector<ScanPoints>& parts,
                          const std::vector<std::vector<Eigen::Vector2d>>& ends) {
  using Grid = TiledGrid<std::int16_t>;
  const double inv_res = 1.0 / config_.free_space.resolution;
  const double max_len = config_.free_space.max_ray_length;
  TileWriter<std::int16_t> writer(hold_balance_);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const Eigen::Vector2d origin = pose.transform(parts[k].sensor_origin);
    const int ox = Grid::globalCell(origin.x(), inv_res);
    const int oy = Grid::globalCell(origin.y(), inv_res);
    // Returns only: a no-return beam (ends[k][i] for i >= points.size()) still clears the
    // free-space grid, but is no evidence against a cell here (mapper_forget.cpp says why).
    for (std::size_t i = 0; i < parts[k].points.size(); ++i) {
      Eigen::Vector2d d = ends[k][i] - origin;
      const double len = d.norm();
      if (!std::isfinite(len)) continue;
      // The rays as the free-space grid casts them (cut at its ray length, end cell excluded).
      if (len > max_len) d *= max_len / len;
      const Eigen::Vector2d end = origin + d;
      const int ex = Grid::globalCell(end.x(), inv_res);
      const int ey = Grid::globalCell(end.y(), inv_res);
      forEachLineCell(ox, oy, ex, ey, false,
                      [&writer](int x, int y) { addClamped(writer.ref(x, y), -1); });
      // The return counts for its own cell.
      const Eigen::Vector2d& w = ends[k][i];
      addClamped(writer.ref(Grid::globalCell(w.x(), inv_res), Grid::globalCell(w.y(), inv_res)), 1);
    }
  }
}

int Mapper::holdBalance(const Eigen::Vector2d& w) const {
  using Grid = TiledGrid<std::int16_t>;
  const double inv_res = 1.0 / config_.free_space.resolution;
  return hold_balance_.atGlobal(Grid::globalCell(w.x(), inv_res), Grid::globalCell(w.y(), inv_res));
}

bool Mapper::heldBack(const Eigen::Vector2d& w) const {
  if (free_.freeCount(w) == 0) return false;  // never seen free: exploring
  return holdBalance(w) < 0;
}

}  // namespace sparse_nav::core
