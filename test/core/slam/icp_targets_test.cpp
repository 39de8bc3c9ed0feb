// Back-face rejection of FieldIcpTarget: a wall thinner than eps_D keeps
// only the face seen first in the sparse map; a scan of the other face must not be pulled onto it.
#include "sparse_nav/core/slam/icp_targets.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "sparse_nav/core/slam/icp.hpp"
#include "sparse_nav/core/slam/nearest_point_field.hpp"
#include "sparse_nav/core/slam/sparse_point_map.hpp"

namespace sparse_nav::core {
namespace {

/// The map: the south face (y = 0) of a 0.1 m thick wall along x, seen from the south (normals
/// -y), plus a wall along y at x = 0 seen from the east (normals +x), so that x is constrained.
struct ThinWallMap {
  SparsePointMap2 map;
  NearestPointField field;
  ThinWallMap() {
    const auto add = [this](const Eigen::Vector2d& p, const Eigen::Vector2d& n) {
      const auto i = map.insert(p, p, n, 0);
      if (i)
        field.addPoint(p, static_cast<std::int32_t>(*i), [this](std::int32_t j) {
          return map.point(static_cast<std::uint32_t>(j)).position;
        });
    };
    for (double x = 0.2; x <= 6.0; x += 0.2) add({x, 0.0}, {0.0, -1.0});
    for (double y = -3.0; y <= 3.0; y += 0.2) add({0.0, y}, {1.0, 0.0});
  }
};

TEST(FieldIcpTarget, BackFacesAreNoCorrespondenceWithAViewpoint) {
  const ThinWallMap m;
  Eigen::Vector2d point, normal;
  const Eigen::Vector2d north(3.0, 2.0), south(3.0, -2.0);
  const Eigen::Vector2d on_north_face(3.0, 0.1);  // the wall's other face, 0.1 m away
  // Without a viewpoint every face counts (the nearest point of the south face).
  EXPECT_TRUE((FieldIcpTarget{m.field, m.map}.nearest(on_north_face, 0.3, point, normal)));
  // Seen from the south the stored face faces the robot: a correspondence.
  EXPECT_TRUE((FieldIcpTarget{m.field, m.map, &south}.nearest(on_north_face, 0.3, point, normal)));
  // Seen from the north it faces away: none.
  EXPECT_FALSE((FieldIcpTarget{m.field, m.map, &north}.nearest(on_north_face, 0.3, point, normal)));
  // The wall along y faces east: seen from the north-east still a correspondence.
  EXPECT_TRUE((FieldIcpTarget{m.field, m.map, &north}.nearest({0.05, 1.0}, 0.3, point, normal)));
}

TEST(FieldIcpTarget, ScanOfTheFarFaceIsNotPulledOntoTheStoredFace) {
  const ThinWallMap m;
  // The robot at (3, 2), heading 0, sees the north face (y = 0.1) and the x = 0 wall.
  const Eigen::Vector2d robot(3.0, 2.0);
  std::vector<Eigen::Vector2d> scan;  // robot frame
  for (double x = 0.2; x <= 6.0; x += 0.1) scan.emplace_back(x - robot.x(), 0.1 - robot.y());
  for (double y = 0.3; y <= 3.0; y += 0.1) scan.emplace_back(0.0 - robot.x(), y - robot.y());
  Eigen::Isometry2d start = Eigen::Isometry2d::Identity();
  start.translation() = robot;
  const IcpConfig config;
  const IcpResult<2> with =
      alignIcp<2>(scan, FieldIcpTarget{m.field, m.map, &robot}, start, config);
  const IcpResult<2> without = alignIcp<2>(scan, FieldIcpTarget{m.field, m.map}, start, config);
  // Without the check ICP drags the robot 0.1 m south onto the stored face; with it the pose
  // stays (the north face has no correspondence, the x = 0 wall holds x).
  EXPECT_NEAR(without.transform.translation().y(), robot.y() - 0.1, 0.03);
  EXPECT_NEAR(with.transform.translation().y(), robot.y(), 0.03);
  EXPECT_NEAR(with.transform.translation().x(), robot.x(), 0.03);
}

}  // namespace
}  // namespace sparse_nav::core
