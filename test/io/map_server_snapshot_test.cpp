// io::snapshotFromMapServer: a map_server map (occupied / free / unknown cells) as a sparse map
// the Mapper localizes in.
#include "sparse_nav/io/map_server_snapshot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../core/synthetic_world.hpp"
#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/core/slam/mapper.hpp"

namespace sparse_nav::io {
namespace {

/// An 8 x 6 m room (walls 0.1 m thick) with a 1 x 1 m pillar, 0.05 m cells, unknown outside.
MapServerMap roomMap() {
  MapServerMap m;
  m.resolution = 0.05;
  m.width = 200;
  m.height = 160;
  m.origin_x = -1.0;
  m.origin_y = -1.0;
  m.occupancy.assign(static_cast<std::size_t>(m.width) * m.height, -1);
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      const double wx = m.origin_x + (x + 0.5) * m.resolution;
      const double wy = m.origin_y + (y + 0.5) * m.resolution;
      const bool inside = wx > 0.0 && wx < 8.0 && wy > 0.0 && wy < 6.0;
      const bool wall = !inside && wx > -0.1 && wx < 8.1 && wy > -0.1 && wy < 6.1;
      const bool pillar = wx > 5.0 && wx < 6.0 && wy > 2.0 && wy < 3.0;
      std::int8_t& v = m.occupancy[static_cast<std::size_t>(y) * m.width + x];
      if (wall || pillar)
        v = 100;
      else if (inside)
        v = 0;
    }
  m.image_path = "room.pgm";
  return m;
}

TEST(MapServerSnapshot, WallSurfaceThinnedWithInwardNormalsAndFreeSpace) {
  const core::MapSnapshot s = snapshotFromMapServer(roomMap(), 0.2, 0.1);
  // Wall surfaces: the room's 28 m and the pillar's 4 m, at most one point per 0.2 m.
  EXPECT_GT(s.points.size(), 100u);
  EXPECT_LT(s.points.size(), 260u);
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    for (std::size_t j = i + 1; j < s.points.size(); ++j)
      ASSERT_GE(std::hypot(s.points[i].x - s.points[j].x, s.points[i].y - s.points[j].y), 0.2);
    const auto& p = s.points[i];
    const bool on_pillar = p.x > 4.9 && p.x < 6.1 && p.y > 1.9 && p.y < 3.1;
    ASSERT_NEAR(std::hypot(p.normal_x, p.normal_y), 1.0, 1e-5) << i;
    const bool corner = (p.x < 0.5 || p.x > 7.5) && (p.y < 0.5 || p.y > 5.5);
    if (corner) continue;  // 45 degrees there
    if (!on_pillar && p.x < 0.0) {
      EXPECT_GT(p.normal_x, 0.9) << "west wall faces east";
    }
    if (!on_pillar && p.y > 6.0) {
      EXPECT_LT(p.normal_y, -0.9) << "north wall faces south";
    }
  }
  ASSERT_EQ(s.keyframes.size(), 1u);
  // Free space: the room's cells, not the unknown outside nor the pillar.
  const auto cell = [&](double x, double y) {
    const auto i = static_cast<std::size_t>(std::floor((x - s.free_origin_x) / s.free_resolution));
    const auto j = static_cast<std::size_t>(std::floor((y - s.free_origin_y) / s.free_resolution));
    return s.free_cells.at(j * s.free_width + i);
  };
  EXPECT_GT(cell(2.0, 2.0), 0);
  EXPECT_EQ(cell(5.5, 2.5), 0);
  EXPECT_EQ(cell(-0.5, 3.0), 0);
}

TEST(MapServerSnapshot, TheMapperLocalizesInIt) {
  core::MapperConfig config;
  config.localization_only = true;
  core::Mapper mapper(config);
  mapper.loadSnapshot(
      snapshotFromMapServer(roomMap(), config.map.eps_d, config.free_space.resolution));
  std::vector<core::testing::Segment> world;
  core::testing::addBox(world, {0.0, 0.0}, {8.0, 6.0});
  core::testing::addBox(world, {5.0, 2.0}, {6.0, 3.0});
  std::mt19937 rng(5);
  const core::Pose2 truth(2.0, 3.0, 0.3);
  mapper.setPose(core::Pose2(2.15, 2.9, 0.25));  // 0.18 m, 3 degrees off
  core::ScanUpdate up;
  for (int k = 0; k < 3; ++k)
    up = mapper.processScan(core::testing::scanAt(world, truth, 0.1 * k, rng), std::nullopt);
  EXPECT_EQ(up.status, core::ScanUpdate::Status::kRegistered);
  EXPECT_LT(std::hypot(up.pose.x - truth.x, up.pose.y - truth.y), 0.05);
  EXPECT_LT(std::abs(core::normalizeAngle(up.pose.yaw - truth.yaw)), 0.02);
  EXPECT_EQ(mapper.map().size(), snapshotFromMapServer(roomMap(), 0.2, 0.1).points.size());
}

TEST(MapServerSnapshot, NoWallIsAnInputError) {
  MapServerMap m = roomMap();
  for (auto& v : m.occupancy)
    if (v == 100) v = 0;
  EXPECT_THROW(snapshotFromMapServer(m, 0.2, 0.1), core::InputError);
}

}  // namespace
}  // namespace sparse_nav::io
