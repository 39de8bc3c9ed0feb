#include "sparse_nav/core/slam/backend/pose_graph.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace sparse_nav::core {
namespace {

// A square loop driven twice: odometry edges with noise and a bias, loop edges exact.
// Optimising must bring every node close to the truth.
TEST(PoseGraph, ClosesANoisyLoop) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<Pose2> truth;
  for (int i = 0; i < 80; ++i) {
    const int side = (i / 10) % 4, step = i % 10;
    const double t = step * 0.5;
    Pose2 p;
    switch (side) {
      case 0:
        p = {t, 0, 0};
        break;
      case 1:
        p = {5, t, M_PI / 2};
        break;
      case 2:
        p = {5 - t, 5, M_PI};
        break;
      default:
        p = {0, 5 - t, -M_PI / 2};
        break;
    }
    truth.push_back(p);
  }
  PoseGraph2 g;
  Pose2 drift = truth[0];
  g.addNode(drift);
  for (std::size_t i = 1; i < truth.size(); ++i) {
    Pose2 z = Pose2::between(truth[i - 1], truth[i]);
    z = z * Pose2(noise(rng), noise(rng), 0.01 + noise(rng));  // 0.6 deg heading bias per step
    drift = drift * z;
    g.addNode(drift);
    PoseGraphEdge e;
    e.from = static_cast<int>(i) - 1;
    e.to = static_cast<int>(i);
    e.measurement = z;
    e.information = Eigen::Vector3d(1e4, 1e4, 1e4).asDiagonal();
    g.addEdge(e);
  }
  double before = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i)
    before = std::max(before, std::hypot(g.nodes()[i].x - truth[i].x, g.nodes()[i].y - truth[i].y));
  for (int i = 40; i < 80; ++i) {  // second lap sees the first
    PoseGraphEdge e;
    e.from = i - 40;
    e.to = i;
    e.measurement = Pose2::between(truth[i - 40], truth[i]);
    e.information = Eigen::Vector3d(1e4, 1e4, 1e4).asDiagonal();
    e.huber_delta = 3.0;
    g.addEdge(e);
  }
  const PoseGraphResult r = g.optimize(20);
  EXPECT_LT(r.final_chi2, r.initial_chi2);
  double after = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i)
    after = std::max(after, std::hypot(g.nodes()[i].x - truth[i].x, g.nodes()[i].y - truth[i].y));
  EXPECT_GT(before, 1.0);
  EXPECT_LT(after, 0.25 * before);
  EXPECT_LT(after, 0.3);
}

TEST(PoseGraph, ExactMeasurementsGiveZeroError) {
  PoseGraph2 g;
  g.addNode({0, 0, 0});
  g.addNode({1, 0.5, 0.3});
  PoseGraphEdge e;
  e.from = 0;
  e.to = 1;
  e.measurement = Pose2(1, 0.5, 0.3);
  g.addEdge(e);
  EXPECT_NEAR(g.chi2(), 0.0, 1e-12);
  g.setNode(1, {3, -2, 2.0});
  g.optimize(20);
  EXPECT_NEAR(g.nodes()[1].x, 1.0, 1e-6);
  EXPECT_NEAR(g.nodes()[1].y, 0.5, 1e-6);
  EXPECT_NEAR(g.nodes()[1].yaw, 0.3, 1e-6);
}

TEST(PoseGraph, RejectsEdgesToMissingNodes) {
  PoseGraph2 g;
  g.addNode({});
  PoseGraphEdge e;
  e.from = 0;
  e.to = 3;
  EXPECT_THROW(g.addEdge(e), std::out_of_range);
}

}  // namespace
}  // namespace sparse_nav::core
