// End to end: map the bundled Intel Research Lab log from its noisy odometry with the default
// MapperConfig and compare the trajectory with the reference (the corrected log's pose fields).
// The SLAM reads only scan and odometry fields; logged_pose is read from the reference log only.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/eval/trajectory_metrics.hpp"
#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/io/log_reader.hpp"

namespace sparse_nav::core {
namespace {

const std::string kData = std::string(SPARSE_NAV_SOURCE_DIR) + "/data/";

TEST(EndToEnd, IntelLogWithDefaultConfig) {
  // Reference.
  std::vector<Pose2> reference;
  std::vector<double> reference_stamps;
  {
    auto reader = io::openLog(kData + "intel-corrected.log.gz");
    io::LogRecord r;
    while (reader->next(r)) {
      ASSERT_TRUE(r.has_logged_pose) << "reference scan " << r.index << " has no pose";
      reference.push_back(r.logged_pose);
      reference_stamps.push_back(r.scan.stamp);
    }
  }
  ASSERT_EQ(reference.size(), 910u);

  // SLAM from odometry only.
  const MapperConfig config;
  Mapper mapper(config);
  auto reader = io::openLog(kData + "intel-odom.log.gz");
  io::LogRecord r;
  std::size_t n = 0, with_odometry = 0;
  while (reader->next(r)) {
    ASSERT_LT(n, reference.size());
    EXPECT_NEAR(r.scan.stamp, reference_stamps[n], 1e-6) << "scan " << n << " out of order";
    std::optional<Pose2> odom;
    if (r.has_odometry) {
      odom = r.odometry;
      ++with_odometry;
    }
    mapper.processScan(r.scan, odom);
    ++n;
  }
  ASSERT_EQ(n, reference.size());
  EXPECT_EQ(with_odometry, n);
  ASSERT_EQ(mapper.trajectory().size(), reference.size());

  const AteResult ate = computeAte(mapper.trajectory(), reference);
  const auto& c = mapper.counters();
  std::printf(
      "intel: %zu scans, ATE rmse %.4f m (mean %.4f, max %.4f), registered %zu, "
      "rejected %zu, too few points %zu, %zu map points\n",
      n, ate.rmse_m, ate.mean_m, ate.max_m, c.registered, c.rejected, c.too_few_points,
      mapper.map().size());
  EXPECT_LT(ate.rmse_m, 0.15);
  EXPECT_LE(static_cast<double>(c.rejected + c.too_few_points), 0.05 * static_cast<double>(n));
  EXPECT_EQ(c.scans, n);
}

}  // namespace
}  // namespace sparse_nav::core
