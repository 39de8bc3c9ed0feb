// The controller core closed around the simulator core in the demo flat (no ROS): the
// TwoStageController at 20 Hz drives the DiffDriveBase (100 Hz physics, its own limits) along a
// hand-made waypoint path from FrontDoor through the living-room and kitchen doors to the
// Fridge, seeing the true pose. It must arrive within tolerance without touching anything.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "sparse_nav/core/control/two_stage_controller.hpp"
#include "sparse_nav/core/sim/diff_drive_base.hpp"
#include "sparse_nav/io/sim_world.hpp"

namespace sparse_nav {
namespace {

using core::control::PathPoint;

std::vector<PathPoint> densify(const std::vector<Eigen::Vector2d>& waypoints, double spacing) {
  std::vector<PathPoint> path;
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
    const Eigen::Vector2d a = waypoints[i], b = waypoints[i + 1];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(k) / n);
      path.push_back({p.x(), p.y()});
    }
  }
  path.push_back({waypoints.back().x(), waypoints.back().y()});
  return path;
}

/// Free distance from `p` to the nearest obstacle cell centre, searched within 0.6 m.
double clearanceAt(const core::sim::OccupancyWorld& w, const Eigen::Vector2d& p) {
  const int r = static_cast<int>(std::ceil(0.6 / w.resolution));
  const int cx = static_cast<int>(std::floor((p.x() - w.origin_x) / w.resolution));
  const int cy = static_cast<int>(std::floor((p.y() - w.origin_y) / w.resolution));
  double best = 0.6;
  for (int y = cy - r; y <= cy + r; ++y)
    for (int x = cx - r; x <= cx + r; ++x)
      if (w.cellOccupied(x, y))
        best = std::min(best, std::hypot(w.origin_x + (x + 0.5) * w.resolution - p.x(),
                                         w.origin_y + (y + 0.5) * w.resolution - p.y()) -
                                  0.5 * w.resolution);
  return best;
}

TEST(ClosedLoopSim, FrontDoorToFridgeThroughTwoDoorsWithoutCollisions) {
  const auto world = std::make_shared<core::sim::OccupancyWorld>(io::toSimWorld(
      io::readMapServerMap(std::string(SPARSE_NAV_SOURCE_DIR) + "/data/worlds/flat.yaml")));
  const core::Pose2 start(0.7, 0.8, 3.14);  // FrontDoor, facing the door
  const core::Pose2 goal(6.25, 3.6, 1.57);  // Fridge
  core::sim::DiffDriveBase base(core::sim::DiffDriveConfig{}, world, start);
  // Waypoints through the living-room door (x 1.8..2.8 at y 1.65) and the living-room / kitchen
  // door (y 2.2..3.1 at x 5.05).
  const auto path =
      densify({{0.7, 0.8}, {2.3, 0.8}, {2.3, 2.65}, {5.6, 2.65}, {6.25, 3.0}, {6.25, 3.6}}, 0.05);
  const core::control::TwoStageControllerConfig cfg;
  core::control::TwoStageController controller(cfg);
  controller.setClearanceFunction(
      [&](const Eigen::Vector2d& p) { return clearanceAt(*world, p) - 0.2; });  // robot radius
  ASSERT_EQ(controller.reset(path, goal), "");
  core::control::ControllerOutput out;
  double t = 0.0, min_clearance = 1e9;
  bool stage2 = false;
  for (; t < 120.0; t += 0.05) {
    out = controller.compute(base.pose(), base.velocity(), 0.05);
    if (out.status == core::control::ControllerStatus::kSucceeded) break;
    ASSERT_EQ(out.status, core::control::ControllerStatus::kActive) << out.reason;
    if (out.phase != core::control::ControllerPhase::kFollowPath) stage2 = true;
    for (int i = 0; i < 5; ++i) base.step(out.command, 0.01);
    min_clearance =
        std::min(min_clearance, clearanceAt(*world, {base.pose().x, base.pose().y}) - 0.2);
  }
  std::printf(
      "FrontDoor -> Fridge: %.2f s, collisions %llu, min clearance %.3f m, final error "
      "%.3f m / %.2f deg\n",
      t, static_cast<unsigned long long>(base.collisions()), min_clearance,
      std::hypot(goal.x - base.pose().x, goal.y - base.pose().y),
      core::normalizeAngle(goal.yaw - base.pose().yaw) * 180.0 / M_PI);
  EXPECT_EQ(out.status, core::control::ControllerStatus::kSucceeded);
  EXPECT_TRUE(stage2);
  EXPECT_EQ(base.collisions(), 0u);
  EXPECT_LE(std::hypot(goal.x - base.pose().x, goal.y - base.pose().y), cfg.xy_tolerance);
  EXPECT_LE(std::abs(core::normalizeAngle(goal.yaw - base.pose().yaw)), cfg.yaw_tolerance);
}

}  // namespace
}  // namespace sparse_nav
