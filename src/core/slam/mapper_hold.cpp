// Mapper: new things in known free space wait (MapperConfig::hold_in_free_space). The evidence
// is counted per free-space cell: rays through it (FreeSpaceGrid) against returns from it
// (returns_). A wall the robot explores towards lies in cells no ray crossed, so it joins at
// once; something that appears where the robot has seen through many times (a person walking
// by) has to be seen there as often before it becomes map.
#include <algorithm>

#include "sparse_nav/core/slam/mapper.hpp"

namespace sparse_nav::core {

void Mapper::countReturns(const std::vector<ScanPoints>& parts,
                          const std::vector<std::vector<Eigen::Vector2d>>& ends) {
  using Grid = TiledGrid<std::uint8_t>;
  const double inv_res = 1.0 / config_.free_space.resolution;
  TileWriter<std::uint8_t> writer(returns_);
  for (std::size_t k = 0; k < parts.size(); ++k)
    for (std::size_t i = 0; i < parts[k].points.size(); ++i) {  // the returns, not no-return ends
      const Eigen::Vector2d& w = ends[k][i];
      std::uint8_t& c =
          writer.ref(Grid::globalCell(w.x(), inv_res), Grid::globalCell(w.y(), inv_res));
      c = static_cast<std::uint8_t>(std::min(255, c + 1));
    }
}

bool Mapper::heldBack(const Eigen::Vector2d& w) const {
  using Grid = TiledGrid<std::uint8_t>;
  const std::uint8_t seen_free = free_.freeCount(w);
  if (seen_free == 0) return false;
  const double inv_res = 1.0 / config_.free_space.resolution;
  return returns_.atGlobal(Grid::globalCell(w.x(), inv_res), Grid::globalCell(w.y(), inv_res)) <
         seen_free;
}

}  // namespace sparse_nav::core
