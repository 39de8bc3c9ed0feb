#include "sparse_nav/core/planner/live_obstacle_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "planner_fixtures.hpp"
#include "sparse_nav/core/planner/voronoi_diagram.hpp"

namespace sparse_nav::core {
namespace {

using test::addBox;
using test::addWall;

double distanceTo(const std::vector<Eigen::Vector2d>& path,
                  const std::vector<Eigen::Vector2d>& points) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < path.size(); ++i)
    for (const auto& q : points)
      best = std::min(best, pointSegmentDistance(q, path[i - 1], path[i]));
  return best;
}

std::vector<Eigen::Vector2d> disc(const Eigen::Vector2d& c, double r, int n = 16) {
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    out.push_back(c + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return out;
}

std::shared_ptr<const VoronoiPlanner> planner(const std::vector<Eigen::Vector2d>& sites) {
  VoronoiPlannerConfig c;
  c.robot_radius = 0.25;
  c.safety_margin = 0.1;
  return std::make_shared<const VoronoiPlanner>(sites, c);
}

// A 2 m wide, 20 m long corridor; its medial axis is the graph's only way along it.
std::vector<Eigen::Vector2d> corridor() {
  std::vector<Eigen::Vector2d> s;
  addBox(s, 0.0, 0.0, 20.0, 2.0, 0.05);
  return s;
}

TEST(LiveObstaclePlanner, PassesBesideADiscOnTheMedialAxis) {
  const auto map = planner(corridor());
  const LiveObstaclePlanner live(map, LiveObstaclePlannerConfig());
  const auto obstacle = disc({10.0, 1.0}, 0.15);
  // The map route runs through the disc; the map planner alone cannot pass it (the axis is its
  // only edge there).
  const PlanResult blind = map->plan({1.0, 1.0}, {19.0, 1.0});
  ASSERT_TRUE(blind.ok());
  EXPECT_LT(distanceTo(blind.path, obstacle), 0.1);
  EXPECT_FALSE(map->plan({1.0, 1.0}, {19.0, 1.0}, obstacle).ok());

  LivePlanInfo info;
  const PlanResult r = live.plan({1.0, 1.0}, {19.0, 1.0}, obstacle, &info);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_EQ(info.route, LivePlanInfo::Route::kWindow);
  EXPECT_GT(info.window_sites, 0u);
  EXPECT_GE(distanceTo(r.path, obstacle), 0.35 - 1e-6);  // robot_radius + safety_margin
  EXPECT_GE(distanceTo(r.path, map->sites()), 0.25 - 1e-6);
  EXPECT_EQ(r.path.front(), Eigen::Vector2d(1.0, 1.0));
  EXPECT_EQ(r.path.back(), Eigen::Vector2d(19.0, 1.0));
  EXPECT_LT(r.length, 18.0 * 1.05);
  for (std::size_t i = 1; i < r.path.size(); ++i)  // no step back and forth at the seam
    EXPECT_GT((r.path[i] - r.path[i - 1]).norm(), 0.0);
}

TEST(LiveObstaclePlanner, UnaffectedRouteIsTheMapRoute) {
  const auto map = planner(corridor());
  const LiveObstaclePlanner live(map, LiveObstaclePlannerConfig());
  LivePlanInfo info;
  const PlanResult r = live.plan({1.0, 1.0}, {8.0, 1.0}, disc({15.0, 1.0}, 0.15), &info);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(info.route, LivePlanInfo::Route::kMap);
  EXPECT_EQ(r.path, map->plan({1.0, 1.0}, {8.0, 1.0}).path);
  EXPECT_EQ(live.plan({1.0, 1.0}, {8.0, 1.0}, {}, &info).path, r.path);
  EXPECT_EQ(info.route, LivePlanInfo::Route::kMap);
}

TEST(LiveObstaclePlanner, ClosedCorridorTakesTheOtherWay) {
  // A ring corridor 2 m wide round a 6 x 6 m block: two ways from the left to the right side.
  std::vector<Eigen::Vector2d> sites;
  addBox(sites, 0.0, 0.0, 10.0, 10.0, 0.05);
  addBox(sites, 2.0, 2.0, 8.0, 8.0, 0.05);
  const auto map = planner(sites);
  const LiveObstaclePlanner live(map, LiveObstaclePlannerConfig());
  const Eigen::Vector2d start(1.0, 5.0), goal(9.0, 5.0);
  const PlanResult first = map->plan(start, goal);
  ASSERT_TRUE(first.ok());
  const bool over = [&] {
    for (const auto& p : first.path)
      if (p.y() > 8.0) return true;
    return false;
  }();
  // A line of obstacle points across the corridor that the map route takes, at x = 5.
  std::vector<Eigen::Vector2d> wall;
  for (double y = 0.0; y <= 2.0 + 1e-9; y += 0.05) wall.emplace_back(5.0, over ? 8.0 + y : y);
  LivePlanInfo info;
  const PlanResult r = live.plan(start, goal, wall, &info);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_EQ(info.route, LivePlanInfo::Route::kOtherWay);
  EXPECT_GE(distanceTo(r.path, wall), 0.35 - 1e-6);
  bool other_side = false;
  for (const auto& p : r.path) {
    EXPECT_FALSE(over ? p.y() > 8.0 : p.y() < 2.0) << "on the closed side: " << p.transpose();
    other_side = other_side || (over ? p.y() < 2.0 : p.y() > 8.0);
  }
  EXPECT_TRUE(other_side);

  // Both ways closed: by default the map route through them (the Controller waits in front),
  // with the reason; without that fallback, no path, and the reason says why.
  std::vector<Eigen::Vector2d> both = wall;
  for (double y = 0.0; y <= 2.0 + 1e-9; y += 0.05) both.emplace_back(5.0, over ? y : 8.0 + y);
  const PlanResult through = live.plan(start, goal, both, &info);
  ASSERT_TRUE(through.ok());
  EXPECT_EQ(info.route, LivePlanInfo::Route::kThrough);
  EXPECT_NEAR(through.length, map->plan(start, goal).length, 1e-9) << "the map route";
  EXPECT_NE(info.blocked_reason.find("live obstacles"), std::string::npos);
  LiveObstaclePlannerConfig strict;
  strict.through_when_blocked = false;
  const PlanResult none = LiveObstaclePlanner(map, strict).plan(start, goal, both, &info);
  EXPECT_EQ(none.status, PlanStatus::kNoPath);
  EXPECT_NE(none.reason.find("live obstacles"), std::string::npos) << none.reason;
  EXPECT_EQ(info.route, LivePlanInfo::Route::kNone);
}

// The map planner with `avoid` on its own: the blocked way is much the shorter one, so the
// alternative-route search (shortcut_alternatives) must respect the block as well.
TEST(VoronoiPlannerAvoid, BlockedShortWayIsNotTaken) {
  std::vector<Eigen::Vector2d> sites;
  addBox(sites, 0.0, 0.0, 10.0, 10.0, 0.05);
  addBox(sites, 2.0, 2.0, 8.0, 8.0, 0.05);
  const auto map = planner(sites);
  const Eigen::Vector2d start(1.0, 3.0), goal(1.0, 7.0);
  ASSERT_LT(map->plan(start, goal).length, 4.5);  // straight up the left side
  std::vector<Eigen::Vector2d> wall;
  for (double x = 0.0; x <= 2.0 + 1e-9; x += 0.05) wall.emplace_back(x, 5.0);
  const PlanResult r = map->plan(start, goal, wall);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_GT(r.length, 15.0);  // round the block
  EXPECT_GE(distanceTo(r.path, wall), 0.35 - 1e-6);
  EXPECT_NEAR(r.min_clearance, std::min(distanceTo(r.path, wall), distanceTo(r.path, map->sites())),
              1e-6);
}

TEST(LiveObstaclePlanner, GoalOnAnObstacleAndBadInput) {
  const auto map = planner(corridor());
  LiveObstaclePlannerConfig strict;
  strict.through_when_blocked = false;
  const LiveObstaclePlanner live(map, strict);
  EXPECT_EQ(live.plan({1.0, 1.0}, {10.0, 1.0}, disc({10.0, 1.0}, 0.15)).status,
            PlanStatus::kGoalInCollision);
  LivePlanInfo info;  // by default: the route to it, the Controller waits for the person to go
  EXPECT_TRUE(LiveObstaclePlanner(map, LiveObstaclePlannerConfig())
                  .plan({1.0, 1.0}, {10.0, 1.0}, disc({10.0, 1.0}, 0.15), &info)
                  .ok());
  EXPECT_EQ(info.route, LivePlanInfo::Route::kThrough);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(live.plan({nan, 1.0}, {10.0, 1.0}, disc({5.0, 1.0}, 0.15)).status,
            PlanStatus::kNonFiniteInput);
  // Non-finite obstacle points are ignored.
  EXPECT_TRUE(live.plan({1.0, 1.0}, {8.0, 1.0}, {{nan, nan}}).ok());
  LiveObstaclePlannerConfig bad;
  bad.exit_margin = 3.0;
  EXPECT_NE(bad.validate().find("exit_margin"), std::string::npos);
  EXPECT_THROW(LiveObstaclePlanner(map, bad), std::invalid_argument);
  EXPECT_THROW(LiveObstaclePlanner(nullptr, LiveObstaclePlannerConfig()), std::invalid_argument);
}

TEST(CropFreeMask, SameCellsInsideTheBox) {
  for (const double yaw : {0.0, 0.3}) {
    FreeMask m;
    m.resolution = 0.1;
    m.origin_x = -2.0;
    m.origin_y = 1.0;
    m.origin_yaw = yaw;
    m.width = 80;
    m.height = 60;
    std::mt19937 rng(3);
    m.free.resize(m.width * m.height);
    for (auto& f : m.free) f = rng() % 2;
    const Eigen::Vector2d lo(0.0, 2.0), hi(3.0, 4.5);
    const FreeMask c = cropFreeMask(m, lo, hi);
    EXPECT_EQ(c.validate(), "");
    EXPECT_LT(c.free.size(), m.free.size());
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int k = 0; k < 2000; ++k) {
      const Eigen::Vector2d p(lo.x() + u(rng) * (hi.x() - lo.x()),
                              lo.y() + u(rng) * (hi.y() - lo.y()));
      ASSERT_EQ(c.isFree(p), m.isFree(p)) << yaw << " " << p.transpose();
    }
    EXPECT_TRUE(cropFreeMask(m, {100.0, 100.0}, {101.0, 101.0}).empty());
  }
}

}  // namespace
}  // namespace sparse_nav::core
