// The planner's queries end to end. Covers core/planner/voronoi_planner and its query steps
// (planner_joins, planner_funnel, joined_graph), free_mask and free_region.
#include "sparse_nav/core/planner/voronoi_planner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <random>
#include <stdexcept>
#include <thread>

#include "core/planner/chain_graph.hpp"
#include "planner_fixtures.hpp"
#include "sparse_nav/core/planner/convex_hull.hpp"
#include "sparse_nav/core/planner/voronoi_diagram.hpp"

namespace sparse_nav::core {
namespace {

using test::addBox;
using test::addWall;
using test::makeMask;
using test::room10;
using test::twoRooms;

using test::clutter;
VoronoiPlannerConfig config(double radius = 0.25) { return test::plannerConfig(radius); }

double bruteClearance(const std::vector<Eigen::Vector2d>& sites, const Eigen::Vector2d& a,
                      const Eigen::Vector2d& b) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& s : sites) best = std::min(best, pointSegmentDistance(s, a, b));
  return best;
}

double brutePathClearance(const std::vector<Eigen::Vector2d>& sites,
                          const std::vector<Eigen::Vector2d>& path) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < path.size(); ++i)
    best = std::min(best, bruteClearance(sites, path[i - 1], path[i]));
  return best;
}

TEST(VoronoiPlanner, TenByTenRoom) {
  const auto sites = room10();
  const VoronoiPlanner planner(sites, config());
  EXPECT_GT(planner.graph().edgeCount(), 0u);
  const PlanResult r = planner.plan({1.0, 2.0}, {8.5, 7.0});
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_EQ(r.path.front(), Eigen::Vector2d(1.0, 2.0));
  EXPECT_EQ(r.path.back(), Eigen::Vector2d(8.5, 7.0));
  const double straight = (Eigen::Vector2d(8.5, 7.0) - Eigen::Vector2d(1.0, 2.0)).norm();
  EXPECT_GE(r.length_unshortcut, straight - 1e-9);
  EXPECT_GE(r.length_unshortcut, r.length - 1e-9);
  // The room is empty: the shortcut path is the straight line.
  EXPECT_NEAR(r.length, straight, 1e-9);
  EXPECT_EQ(r.path.size(), 2u);
  EXPECT_GE(r.min_clearance, 0.25);
  EXPECT_NEAR(r.min_clearance, brutePathClearance(planner.sites(), r.path), 1e-9);
  // The medial axis of a square meets at its centre, 5 m from every wall.
  double best = 0.0;
  for (const auto& e : planner.edges()) best = std::max(best, e.clearance);
  EXPECT_NEAR(best, std::hypot(5.0, 0.05), 0.05);
}

TEST(VoronoiPlanner, StartEqualsGoal) {
  auto c = config();
  c.shortcut = false;
  const VoronoiPlanner planner(room10(), c);
  const PlanResult r = planner.plan({2.0, 3.0}, {2.0, 3.0});
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_EQ(r.path.size(), 2u);
  EXPECT_DOUBLE_EQ(r.length, 0.0);
  EXPECT_NEAR(r.min_clearance, 2.0, 1e-9);
  // The checks still apply.
  EXPECT_EQ(planner.plan({0.1, 3.0}, {0.1, 3.0}).status, PlanStatus::kStartInCollision);
}

TEST(VoronoiPlanner, WithoutShortcutPathFollowsTheGraph) {
  auto c = config();
  c.shortcut = false;
  const VoronoiPlanner planner(room10(), c);
  const PlanResult r = planner.plan({1.0, 2.0}, {8.5, 7.0});
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_EQ(r.path.size(), r.path_unshortcut.size());
  EXPECT_DOUBLE_EQ(r.length, r.length_unshortcut);
  EXPECT_GT(r.path.size(), 3u);
  EXPECT_GE(brutePathClearance(planner.sites(), r.path), 0.25);
}

TEST(VoronoiPlanner, DoorNarrowerThanTheRobotIsPruned) {
  // Gap 0.4 m between the door posts: clearance 0.2 m < radius 0.25 m.
  const VoronoiPlanner planner(twoRooms(0.4), config());
  const PlanResult r = planner.plan({2.5, 2.5}, {7.5, 2.5});
  EXPECT_EQ(r.status, PlanStatus::kNoPath) << r.reason;
  EXPECT_FALSE(r.reason.empty());
  // The door's own Voronoi edge exists, with clearance 0.2 m, and is pruned for clearance.
  bool door_edge = false;
  for (const auto& e : planner.edges())
    if (pointSegmentDistance({5.0, 2.5}, e.a, e.b) < 1e-9) {  // through the door's centre
      EXPECT_NEAR(e.clearance, 0.2, 1e-9);
      door_edge = true;
      EXPECT_EQ(e.state, EdgeState::kPrunedClearance);
    }
  EXPECT_TRUE(door_edge);
}

TEST(VoronoiPlanner, DoorWiderThanTheRobotIsKept) {
  // Gap 0.7 m: clearance 0.35 m.
  const VoronoiPlanner planner(twoRooms(0.7), config());
  const PlanResult r = planner.plan({2.5, 2.5}, {7.5, 4.0});
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_GE(r.min_clearance, 0.25);
  EXPECT_LE(r.min_clearance, 0.35 + 1e-9);  // it goes through the door
  bool through_door = false;
  for (std::size_t i = 1; i < r.path.size(); ++i) {
    const Eigen::Vector2d a = r.path[i - 1], b = r.path[i];
    if ((a.x() - 5.0) * (b.x() - 5.0) <= 0.0) {
      const double t = (5.0 - a.x()) / (b.x() - a.x());
      const double y = a.y() + t * (b.y() - a.y());
      through_door = std::abs(y - 2.5) <= 0.35 - 0.25 + 1e-9;
    }
  }
  EXPECT_TRUE(through_door);
  EXPECT_GE(brutePathClearance(planner.sites(), r.path), 0.25 - 1e-9);
  // A bigger robot no longer fits.
  const VoronoiPlanner big(twoRooms(0.7), config(0.4));
  EXPECT_EQ(big.plan({2.5, 2.5}, {7.5, 4.0}).status, PlanStatus::kNoPath);
}

TEST(VoronoiPlanner, EveryEdgeClearanceIsExactAgainstBruteForce) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto sites = clutter(seed);
    const VoronoiPlanner planner(sites, config(0.3));
    std::size_t kept = 0;
    for (const auto& e : planner.edges()) {
      // The two generating sites are the nearest along the whole edge: the stored clearance is
      // a lower bound, below the exact one by the jitter slack only (voronoi_diagram.hpp).
      const double exact = bruteClearance(planner.sites(), e.a, e.b);
      ASSERT_LE(e.clearance, exact);
      ASSERT_NEAR(e.clearance, exact, 1e-8);
      if (e.state == EdgeState::kKept) {
        ++kept;
        EXPECT_GE(bruteClearance(planner.sites(), e.a, e.b), 0.3);
      }
    }
    EXPECT_GT(kept, 20u);
    for (const auto& e : planner.graph().edges()) EXPECT_GE(e.clearance, 0.3);
  }
}

TEST(VoronoiPlanner, LatticeMapKeepsTheClearanceBoundAgainstBruteForce) {
  // Grid-map-like sites (every wall cell centre on a 0.05 m lattice, cocircular everywhere):
  // every kept edge's clearance is a lower bound of the brute-force one and >= the bound.
  std::vector<Eigen::Vector2d> sites;
  const auto cell = [&](int x, int y) { sites.emplace_back(0.05 * x + 0.025, 0.05 * y + 0.025); };
  for (int x = 0; x <= 120; ++x) cell(x, 0), cell(x, 80);
  for (int y = 1; y < 80; ++y) cell(0, y), cell(120, y);
  for (int y = 0; y <= 50; ++y) cell(40, y), cell(41, y);                // a thick wall from below
  for (int y = 30; y <= 80; ++y) cell(80, y);                            // a thin one from above
  for (int x = 60; x <= 70; ++x) cell(x, 20), cell(x, 21), cell(x, 22);  // a block
  const double radius = 0.3;
  const VoronoiPlanner planner(sites, config(radius));
  std::size_t kept = 0;
  for (const auto& e : planner.edges()) {
    const double exact = bruteClearance(planner.sites(), e.a, e.b);
    ASSERT_LE(e.clearance, exact);
    // Merged vertices moved by < kVoronoiMerge: the slack is at most twice that.
    ASSERT_NEAR(e.clearance, exact, 2.0 * kVoronoiMerge + 1e-9);
    if (e.state == EdgeState::kKept) {
      ++kept;
      EXPECT_GE(exact, radius);
    }
  }
  EXPECT_GT(kept, 50u);
  const PlanResult r = planner.plan({0.5, 0.5}, {5.5, 3.5});
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_GE(brutePathClearance(planner.sites(), r.path_unshortcut), radius);
  EXPECT_GE(brutePathClearance(planner.sites(), r.path), radius);
}

TEST(VoronoiPlanner, StartAndGoalAtWallsAndCorners) {
  const VoronoiPlanner planner(room10(), config());
  // Next to a wall (clearance 0.27 m), in a corner (0.3 m from both walls), on both sides.
  const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> cases = {
      {{0.27, 5.0}, {9.73, 5.0}}, {{0.3, 0.3}, {9.7, 9.7}}, {{0.3, 9.7}, {5.0, 0.27}}};
  for (const auto& [s, g] : cases) {
    const PlanResult r = planner.plan(s, g);
    ASSERT_TRUE(r.ok()) << r.reason;
    EXPECT_GE(r.min_clearance, 0.25);
    EXPECT_GE(brutePathClearance(planner.sites(), r.path_unshortcut), 0.25 - 1e-9);
  }
  // A corner joined to the graph: the graph path ends with the connecting segment.
  auto c = config();
  c.shortcut = false;
  const VoronoiPlanner graph_only(room10(), c);
  const PlanResult r = graph_only.plan({0.3, 0.3}, {0.3, 9.7});
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_GE(brutePathClearance(graph_only.sites(), r.path), 0.25 - 1e-9);
}

TEST(VoronoiPlanner, StartBehindAWallJoinsTheEdgeItCanReach) {
  // A wall at x = 3 from y = 0 to 8 in the 10 x 10 room: a start just left of it must not be
  // joined through the wall to the (nearer) edges right of it.
  auto sites = room10();
  addWall(sites, {3.0, 0.0}, {3.0, 8.0});
  auto c = config();
  c.shortcut = false;
  const VoronoiPlanner planner(sites, c);
  const PlanResult r = planner.plan({2.6, 4.0}, {6.0, 4.0});
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_GT(r.length, 8.0);  // around the wall's end at y = 8
  EXPECT_GE(brutePathClearance(planner.sites(), r.path), 0.25 - 1e-9);
}

TEST(VoronoiPlanner, FailureReasons) {
  const VoronoiPlanner planner(room10(), config());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    Eigen::Vector2d start, goal;
    PlanStatus status;
  };
  const std::vector<Case> cases = {
      {{nan, 1.0}, {5.0, 5.0}, PlanStatus::kNonFiniteInput},
      {{5.0, 5.0}, {inf, 1.0}, PlanStatus::kNonFiniteInput},
      {{0.1, 5.0}, {5.0, 5.0}, PlanStatus::kStartInCollision},
      {{5.0, 5.0}, {9.9, 9.9}, PlanStatus::kGoalInCollision},
      {{-3.0, 5.0}, {5.0, 5.0}, PlanStatus::kStartOutsideMap},
      {{5.0, 5.0}, {5.0, 13.0}, PlanStatus::kGoalOutsideMap},
  };
  for (const auto& c : cases) {
    const PlanResult r = planner.plan(c.start, c.goal);
    EXPECT_EQ(r.status, c.status) << toString(c.status) << ": " << r.reason;
    EXPECT_FALSE(r.reason.empty());
    EXPECT_TRUE(r.path.empty());
  }
  // Not connectable: a start in a closed pocket (0.6 m wide, so it fits the robot) whose own
  // medial axis is pruned by the safety margin; no gap leads out of it.
  auto margin = config();
  margin.safety_margin = 0.2;
  auto pocket = room10();
  addBox(pocket, 2.0, 2.0, 2.6, 2.6, 0.05);
  const VoronoiPlanner closed(pocket, margin);
  const PlanResult from_pocket = closed.plan({2.3, 2.3}, {7.0, 7.0});
  EXPECT_EQ(from_pocket.status, PlanStatus::kStartNotConnectable) << from_pocket.reason;
  EXPECT_NE(from_pocket.reason.find("free region"), std::string::npos) << from_pocket.reason;
  EXPECT_NE(from_pocket.reason.find("no chain of triangles"), std::string::npos);
  EXPECT_EQ(closed.plan({7.0, 7.0}, {2.3, 2.3}).status, PlanStatus::kGoalNotConnectable);
  // No path: the narrow door.
  EXPECT_EQ(VoronoiPlanner(twoRooms(0.4), config()).plan({2.5, 2.5}, {7.5, 2.5}).status,
            PlanStatus::kNoPath);
  // Empty maps: nothing, two points, a line of points.
  EXPECT_EQ(VoronoiPlanner({}, config()).plan({0, 0}, {1, 1}).status, PlanStatus::kEmptyMap);
  EXPECT_EQ(VoronoiPlanner({{0, 0}, {1, 0}}, config()).plan({0, 0}, {1, 1}).status,
            PlanStatus::kEmptyMap);
  std::vector<Eigen::Vector2d> line;
  addWall(line, {0, 0}, {10, 0});
  EXPECT_EQ(VoronoiPlanner(line, config()).plan({0, 0}, {1, 1}).status, PlanStatus::kEmptyMap);
  for (PlanStatus s : {PlanStatus::kOk, PlanStatus::kNoPath, PlanStatus::kEmptyMap})
    EXPECT_STRNE(toString(s), "unknown");
}

TEST(VoronoiPlanner, FreeMaskPrunesUnobservedSpace) {
  // Only the left room of the two-room map was observed; the door is wide.
  const auto sites = twoRooms(0.7);
  const FreeMask mask = makeMask(-1.0, -1.0, 11.0, 6.0, 0.1, [](const Eigen::Vector2d& p) {
    return p.x() > 0.0 && p.x() < 5.0 && p.y() > 0.0 && p.y() < 5.0;
  });
  const VoronoiPlanner planner(sites, config(), mask);
  std::size_t free_pruned = 0;
  for (const auto& e : planner.edges()) free_pruned += e.state == EdgeState::kPrunedFreeSpace;
  EXPECT_GT(free_pruned, 0u);
  for (const auto& e : planner.graph().edges()) {
    EXPECT_LT(planner.graph().vertices()[e.u].x(), 5.0);
    EXPECT_LT(planner.graph().vertices()[e.v].x(), 5.0);
  }
  EXPECT_EQ(planner.plan({2.5, 2.5}, {7.5, 2.5}).status, PlanStatus::kGoalOutsideMap);
  EXPECT_TRUE(planner.plan({1.0, 1.0}, {4.0, 4.0}).ok());
  // A mask of the wrong size is refused.
  FreeMask bad = mask;
  bad.free.pop_back();
  EXPECT_THROW(VoronoiPlanner(sites, config(), bad), std::invalid_argument);
}

TEST(VoronoiPlanner, ShortcutKeepsClearanceAndNeverLengthens) {
  for (unsigned seed : {11u, 12u, 13u}) {
    const VoronoiPlanner planner(clutter(seed), config(0.25));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> x(0.5, 11.5), y(0.5, 7.5);
    int planned = 0;
    for (int k = 0; k < 60; ++k) {
      const Eigen::Vector2d s(x(rng), y(rng)), g(x(rng), y(rng));
      const PlanResult r = planner.plan(s, g);
      if (!r.ok()) continue;
      ++planned;
      EXPECT_LE(r.length, r.length_unshortcut + 1e-9);
      EXPECT_GE(r.min_clearance, 0.25);
      EXPECT_NEAR(r.min_clearance, brutePathClearance(planner.sites(), r.path), 1e-9);
      EXPECT_GE(brutePathClearance(planner.sites(), r.path_unshortcut), 0.25 - 1e-9);
      // The graph path never doubles back on itself (an expansion of the contracted graph
      // that walked a chain too far would).
      const auto& p = r.path_unshortcut;
      for (std::size_t i = 2; i < p.size(); ++i) {
        const Eigen::Vector2d d1 = p[i - 1] - p[i - 2], d2 = p[i] - p[i - 1];
        EXPECT_GT(d1.dot(d2), -0.9999 * d1.norm() * d2.norm()) << "at point " << i - 1;
      }
    }
    EXPECT_GT(planned, 5);
  }
}

TEST(VoronoiPlanner, ConcurrentQueriesGiveTheSameAnswers) {
  const VoronoiPlanner planner(clutter(21), config());
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> queries;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> x(0.5, 11.5), y(0.5, 7.5);
  for (int k = 0; k < 40; ++k) queries.push_back({{x(rng), y(rng)}, {x(rng), y(rng)}});
  std::vector<PlanResult> expected;
  for (const auto& [s, g] : queries) expected.push_back(planner.plan(s, g));
  std::vector<std::vector<PlanResult>> got(4);
  std::vector<std::thread> threads;
  for (auto& out : got)
    threads.emplace_back([&planner, &queries, &out] {
      for (const auto& [s, g] : queries) out.push_back(planner.plan(s, g));
    });
  for (auto& t : threads) t.join();
  for (const auto& out : got)
    for (std::size_t k = 0; k < queries.size(); ++k) {
      EXPECT_EQ(out[k].status, expected[k].status);
      EXPECT_EQ(out[k].path, expected[k].path);
    }
}

TEST(VoronoiPlannerConfig, ValidateNamesTheField) {
  EXPECT_EQ(VoronoiPlannerConfig().validate(), "");
  auto c = config();
  c.robot_radius = 0.0;
  EXPECT_NE(c.validate().find("robot_radius"), std::string::npos);
  c = config();
  c.safety_margin = -1.0;
  EXPECT_NE(c.validate().find("safety_margin"), std::string::npos);
  c = config();
  c.shortcut_margin = -0.1;
  EXPECT_NE(c.validate().find("shortcut_margin"), std::string::npos);
  c = config();
  c.max_connection_candidates = 0;
  EXPECT_NE(c.validate().find("max_connection_candidates"), std::string::npos);
  EXPECT_THROW(VoronoiPlanner(room10(), c), std::invalid_argument);
}

TEST(VoronoiPlanner, SafetyMarginAppliesToEdgesNotToTheStart) {
  auto c = config(0.25);
  // Door 0.72 m: clearance 0.36 >= 0.35 is kept, 0.6 m is not. (Not exactly 0.7 m: the
  // clearances are lower bounds ~1e-9 m below the exact value, voronoi_diagram.hpp.)
  c.safety_margin = 0.1;
  EXPECT_TRUE(VoronoiPlanner(twoRooms(0.72), c).plan({0.27, 2.5}, {7.5, 2.5}).ok());
  EXPECT_EQ(VoronoiPlanner(twoRooms(0.6), c).plan({2.5, 2.5}, {7.5, 2.5}).status,
            PlanStatus::kNoPath);
}

// shortcut_margin: every shortcut segment keeps radius + safety_margin + shortcut_margin; only
// pieces of the graph path itself (on its medial axis, e.g. through a door) may have less.
TEST(VoronoiPlanner, ShortcutMarginKeepsPulledSegmentsFartherFromWalls) {
  auto c = config(0.25);
  c.shortcut_margin = 0.15;
  int compared = 0, pulled = 0;
  for (unsigned seed : {11u, 12u}) {
    const VoronoiPlanner planner(clutter(seed), c);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> x(0.5, 11.5), y(0.5, 7.5);
    for (int k = 0; k < 200 && compared < 40; ++k) {
      const Eigen::Vector2d s(x(rng), y(rng)), g(x(rng), y(rng));
      // Ends well clear of walls, so the bound near them is the full one (no cone).
      if (planner.clearanceAt(s) < 0.45 || planner.clearanceAt(g) < 0.45) continue;
      const PlanResult r = planner.plan(s, g);
      if (!r.ok()) continue;
      ++compared;
      const auto& u = r.path_unshortcut;
      for (std::size_t i = 1; i < r.path.size(); ++i) {
        const Eigen::Vector2d a = r.path[i - 1], b = r.path[i];
        double off = std::numeric_limits<double>::infinity();  // midpoint to the graph path
        for (std::size_t j = 1; j < u.size(); ++j)
          off = std::min(off, pointSegmentDistance(0.5 * (a + b), u[j - 1], u[j]));
        if (off < 1e-6) continue;  // a piece of the graph path
        ++pulled;
        EXPECT_GE(bruteClearance(planner.sites(), a, b), 0.40 - 1e-6)
            << "seed " << seed << " pair " << k << " segment " << i;
      }
    }
  }
  EXPECT_GT(compared, 20);
  EXPECT_GT(pulled, 20);
}

// Start and goal in sight of each other (the straight segment keeps the shortcut's clearance):
// the path is that segment, even where the graph's route winds round an obstacle beside them
// (in the maze, a route round a one-pixel post made a 8.1 m hairpin of a 4.5 m trip).
TEST(VoronoiPlanner, StartAndGoalInSightGetTheStraightSegment) {
  auto c = config(0.25);
  c.safety_margin = 0.1;
  c.shortcut_margin = 0.1;
  const double bound = c.robot_radius + c.safety_margin + c.shortcut_margin;
  int straight = 0, blocked = 0;
  for (unsigned seed : {11u, 12u}) {
    const VoronoiPlanner planner(clutter(seed), c);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> x(0.5, 11.5), y(0.5, 7.5);
    for (int k = 0; k < 400; ++k) {
      const Eigen::Vector2d s(x(rng), y(rng)), g(x(rng), y(rng));
      if (planner.clearanceAt(s) < bound || planner.clearanceAt(g) < bound) continue;
      const PlanResult r = planner.plan(s, g);
      if (!r.ok()) continue;
      const double clear = bruteClearance(planner.sites(), s, g);
      if (clear >= bound + 1e-6) {
        ++straight;
        ASSERT_EQ(r.path.size(), 2u) << "seed " << seed << " pair " << k;
        EXPECT_NEAR(r.length, (g - s).norm(), 1e-9);
        EXPECT_NEAR(r.min_clearance, clear, 1e-9);
      } else {
        ++blocked;
        EXPECT_GE(r.min_clearance, c.robot_radius + c.safety_margin - 1e-6);
      }
    }
  }
  EXPECT_GT(straight, 20);
  EXPECT_GT(blocked, 20);
}

// A start closer to a wall than the edges' bound may not lower the bound for the whole route
// (it did: string pulling hugged every wall at the start's clearance). The path may leave the
// start at its clearance (the connector to the graph only guarantees robot_radius), but a metre
// away from start and goal it keeps radius + margin.
TEST(VoronoiPlanner, CloseStartDoesNotLowerTheClearanceOfTheWholeRoute) {
  auto c = config(0.25);
  c.safety_margin = 0.15;
  for (unsigned seed : {11u, 12u, 13u}) {
    const VoronoiPlanner planner(clutter(seed), c);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> x(0.5, 11.5), y(0.5, 7.5);
    int close_starts = 0;
    for (int k = 0; k < 3000 && close_starts < 15; ++k) {
      const Eigen::Vector2d s(x(rng), y(rng)), g(x(rng), y(rng));
      const double cs = planner.clearanceAt(s);
      if (cs < 0.26 || cs > 0.33 || planner.clearanceAt(g) < 0.4) continue;
      const PlanResult r = planner.plan(s, g);
      if (!r.ok()) continue;
      const auto& u = r.path_unshortcut;
      if ((u[1] - s).norm() > 0.8 || (u[u.size() - 2] - g).norm() > 0.8) continue;  // long joins
      ++close_starts;
      for (std::size_t i = 1; i < r.path.size(); ++i) {
        const Eigen::Vector2d a = r.path[i - 1], b = r.path[i];
        const int pieces = 50;
        for (int k2 = 0; k2 <= pieces; ++k2) {
          const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(k2) / pieces);
          if ((p - s).norm() < 1.0 || (p - g).norm() < 1.0) continue;
          double have = std::numeric_limits<double>::infinity();
          for (const auto& site : planner.sites()) have = std::min(have, (site - p).norm());
          ASSERT_GE(have, 0.4 - 1e-6) << "seed " << seed << " pair " << k << " at (" << p.x()
                                      << ", " << p.y() << "), start clearance " << cs;
        }
      }
    }
    EXPECT_GT(close_starts, 3) << "seed " << seed;
  }
}

// A 70 x 70 m hall: its medial axis is the two diagonals, so (35, 6) and (35, 64) are 20.5 m from
// every graph edge (a fixed 5 m join radius used to refuse them).
TEST(VoronoiPlanner, JoinsAnEdgeTwentyMetresAway) {
  std::vector<Eigen::Vector2d> hall;
  addBox(hall, 0.0, 0.0, 70.0, 70.0, 0.1);
  const Eigen::Vector2d start(35.0, 6.0), goal(35.0, 64.0);
  auto c = config();
  c.shortcut = false;  // else the two see each other and need no graph
  const VoronoiPlanner planner(hall, c);
  double nearest = std::numeric_limits<double>::infinity();
  for (const auto& e : planner.edges())
    if (e.state == EdgeState::kKept)
      nearest = std::min(nearest, pointSegmentDistance(start, e.a, e.b));
  EXPECT_GT(nearest, 20.0);
  const PlanResult r = planner.plan(start, goal);
  ASSERT_TRUE(r.ok()) << r.reason;
  ASSERT_GE(r.path_unshortcut.size(), 3u);
  EXPECT_NEAR((r.path_unshortcut[1] - start).norm(), nearest, 1e-6);  // the nearest edge
  EXPECT_GE(brutePathClearance(planner.sites(), r.path), 0.25 - 1e-9);

  // With a pillar between them and the shortcut on: round the pillar, close to the shortest path
  // (down the side of the 4 x 10 m pillar at 0.25 m: 2 x 24.1 + 10 m).
  addBox(hall, 33.0, 30.0, 37.0, 40.0, 0.1);
  const VoronoiPlanner with_pillar(hall, config());
  const PlanResult round = with_pillar.plan(start, goal);
  ASSERT_TRUE(round.ok()) << round.reason;
  EXPECT_GE(brutePathClearance(with_pillar.sites(), round.path), 0.25 - 1e-9);
  const double shortest = 2.0 * std::hypot(35.0 - 32.75, 24.0) + 10.0;
  EXPECT_LT(round.length, 1.02 * shortest);
  EXPECT_GT(round.length, shortest - 0.01);
}

// A corridor (x in [0, 1]) behind a thin wall (x = 1) beside a 20 x 20 m room. From (1.5, 10) the
// nearest graph edge is the corridor's axis, 1 m away behind the wall; the room's own axis is
// 9.5 m away. The join must go to the room's side, and the path stay there.
TEST(VoronoiPlanner, NearestEdgeBehindAWallIsNotAJoin) {
  std::vector<Eigen::Vector2d> sites;
  addBox(sites, 0.0, 0.0, 21.0, 20.0, 0.05);
  addWall(sites, {1.0, 0.0}, {1.0, 20.0}, 0.05);
  auto c = config();
  c.shortcut = false;
  const VoronoiPlanner planner(sites, c);
  const Eigen::Vector2d start(1.5, 10.0), goal(1.5, 14.0);
  double nearest = std::numeric_limits<double>::infinity();
  Eigen::Vector2d nearest_point;
  for (const auto& e : planner.edges()) {
    if (e.state != EdgeState::kKept) continue;
    const double d = pointSegmentDistance(start, e.a, e.b);
    if (d < nearest) {
      nearest = d;
      nearest_point = closestPointOnSegment(start, e.a, e.b);
    }
  }
  EXPECT_LT(nearest_point.x(), 1.0);  // the nearest edge is the corridor's
  const PlanResult r = planner.plan(start, goal);
  ASSERT_TRUE(r.ok()) << r.reason;
  for (const auto& p : r.path) EXPECT_GT(p.x(), 1.0) << p.transpose();
  EXPECT_GT((r.path_unshortcut[1] - start).norm(), 5.0);
  EXPECT_GE(brutePathClearance(planner.sites(), r.path), 0.25 - 1e-9);
  // From the corridor to the room: no gap in the wall, so no path.
  const PlanResult across = planner.plan({0.5, 10.0}, goal);
  EXPECT_FALSE(across.ok());
  EXPECT_EQ(across.status, PlanStatus::kNoPath) << across.reason;
}

// A cap on the join that no edge is within: the channel through the triangles stands in.
TEST(VoronoiPlanner, CappedJoinPlansThroughTheTriangles) {
  auto c = config();
  c.max_connection_distance = 0.5;
  c.shortcut = false;
  auto sites = room10();
  addBox(sites, 4.0, 4.0, 6.0, 6.0);  // a pillar between start and goal
  const VoronoiPlanner planner(sites, c);
  const PlanResult r = planner.plan({1.0, 3.0}, {9.0, 7.0});
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_GE(brutePathClearance(planner.sites(), r.path), 0.25 - 1e-9);
  // Round a corner of the pillar grown by the radius, below or above (the same length).
  const double shortest = std::hypot(5.25, 0.75) + std::hypot(2.75, 3.25);
  EXPECT_LT(r.length, 1.05 * shortest);
  EXPECT_GT(r.length, shortest - 0.1);  // the funnel rounds the corner a little
  EXPECT_EQ(r.path.front(), Eigen::Vector2d(1.0, 3.0));
  EXPECT_EQ(r.path.back(), Eigen::Vector2d(9.0, 7.0));
}

}  // namespace
}  // namespace sparse_nav::core
