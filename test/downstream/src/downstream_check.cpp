// The downstream package's program (scripts/install_test.sh): uses sparse_nav's installed public
// headers (a header-only SparsePointMap, Pose2) and two functions compiled into the installed
// libsparse_nav_core (computeAte, convexHull). Exits 0 and prints "downstream ok" when each
// gives the expected answer.

#include <cmath>
#include <cstdio>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/eval/trajectory_metrics.hpp"
#include "sparse_nav/core/planner/convex_hull.hpp"
#include "sparse_nav/core/slam/sparse_point_map.hpp"

namespace core = sparse_nav::core;

int main() {
  int failures = 0;
  auto check = [&](bool ok, const char* what) {
    std::printf("%s: %s\n", ok ? "ok" : "FAILED", what);
    if (!ok) ++failures;
  };

  // The eps_D rule of the header-only map: the second point is within 0.2 m of the first.
  core::SparsePointMap<2> map;
  const Eigen::Vector2d zero = Eigen::Vector2d::Zero();
  check(map.insert({1.0, 1.0}, zero, zero, 0).has_value(), "first point inserted");
  check(!map.insert({1.1, 1.0}, zero, zero, 0).has_value(), "point within eps_D rejected");
  check(map.size() == 1, "map holds one point");

  // Pose2 composition (inline) and the ATE of a shifted copy (libsparse_nav_core): the rigid
  // alignment removes the shift, so the error is zero.
  const core::Pose2 a(1.0, 2.0, 0.5);
  const core::Pose2 identity = a * a.inverse();
  check(std::abs(identity.x) < 1e-12 && std::abs(identity.yaw) < 1e-12, "Pose2 a * a^-1 = 1");
  std::vector<core::Pose2> reference, estimate;
  for (int i = 0; i < 20; ++i) {
    reference.emplace_back(0.1 * i, std::sin(0.3 * i), 0.05 * i);
    estimate.push_back(core::Pose2(3.0, -1.0, 0.0) * reference.back());
  }
  const core::AteResult ate = core::computeAte(estimate, reference);
  check(ate.count == 20 && ate.rmse_m < 1e-9, "computeAte of a shifted copy is 0");

  // convexHull (CGAL inside the installed library): the square's corners, not its centre.
  const std::vector<Eigen::Vector2d> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}};
  check(core::convexHull(square).size() == 4, "convexHull of a square is its 4 corners");

  if (failures == 0) std::printf("downstream ok\n");
  return failures == 0 ? 0 : 1;
}
