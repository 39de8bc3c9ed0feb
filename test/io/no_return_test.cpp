// No-return readings written as the maximum range stay no-returns after float32 rounding
// (io/log_reader.hpp): exp1.dat's 0 mm -> 5.6 m and a ROBOTLASER1 log whose max_range 5.6 is
// not a float32 value. Without it they become returns at 5.6 m (phantom walls in a circle).
#include <gtest/gtest.h>

#include <string>

#include "sparse_nav/core/common/scan_points.hpp"
#include "sparse_nav/io/log_reader.hpp"

namespace sparse_nav::io {
namespace {

core::ScanPoints pointsOfFirstScan(const std::string& log, LogRecord& record) {
  auto reader = openLogFromString(log, "test.log");
  EXPECT_TRUE(reader->next(record));
  core::ScanPointsConfig config;
  config.max_range = 40.0;
  return core::scanToPoints(record.scan, config);
}

TEST(NoReturn, Exp1ZeroReadingsAreNoReturns) {
  std::string line = "1000000 0 100 200";
  for (int i = 0; i < 20; ++i) line += " 0";
  for (int j = 0; j < 682; ++j) line += (j % 2 == 0) ? " 0" : " 2000";  // 0 mm: no return
  line += " 0\n";
  LogRecord record;
  const core::ScanPoints sp = pointsOfFirstScan(line, record);
  ASSERT_EQ(record.scan.ranges.size(), 542u);
  EXPECT_DOUBLE_EQ(record.scan.range_max, 5.6);
  EXPECT_EQ(sp.stats.max_range, 271u) << "every 0 mm reading is a no-return";
  EXPECT_EQ(sp.stats.valid, 271u);
  for (const Eigen::Vector2d& p : sp.points) EXPECT_LT((p - sp.sensor_origin).norm(), 2.01);
  // As a LaserScan would hold them: float32 range_max, and the reading still >= it.
  for (const float r : record.scan.ranges)
    if (r > 3.0f) {
      EXPECT_GE(r, static_cast<float>(record.scan.range_max));
    }
}

TEST(NoReturn, CarmenMaximumRangeThatIsNotAFloat) {
  // ROBOTLASER1 with maximum_range 5.6 and four beams: 1.0, 5.6 (no return), 2.0, 5.6.
  const std::string log =
      "ROBOTLASER1 0 -0.5 1.0 0.333333 5.6 0.01 0 4 1.0 5.6 2.0 5.6 0 0 0 0 0 0 0 0 0 0 0 0 1.5 "
      "host 1.5\n";
  LogRecord record;
  const core::ScanPoints sp = pointsOfFirstScan(log, record);
  EXPECT_EQ(sp.stats.valid, 2u);
  EXPECT_EQ(sp.stats.max_range, 2u);
  EXPECT_EQ(sp.no_return_ends.size(), 2u);
  EXPECT_FLOAT_EQ(record.scan.ranges[0], 1.0f);
  EXPECT_GT(static_cast<double>(record.scan.ranges[1]), 5.6);
}

}  // namespace
}  // namespace sparse_nav::io
