// CoreSLAM exp1.dat reader: geometry, range conversion and wheel odometry on inline lines, then
// the real file.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/exp1_log.hpp"
#include "sparse_nav/io/log_reader.hpp"

namespace sparse_nav::io {
namespace {

namespace fs = std::filesystem;
using core::InputError;

constexpr double kMetresPerTick = 2 * M_PI * kExp1WheelRadius / kExp1TicksPerRevolution;

/// One exp1.dat line; range j is `range_mm(j)`.
template <typename RangeFn>
std::string exp1Line(long long stamp_us, long long left, long long right, RangeFn range_mm) {
  std::ostringstream out;
  out << stamp_us << " 14710 " << left << ' ' << right;
  for (int i = 0; i < 20; ++i) out << (i == 3 ? " 170.1" : " 0");  // a float, as in the file
  for (std::size_t j = 0; j < kExp1Beams; ++j) out << ' ' << range_mm(j);
  out << " 0\n";
  return out.str();
}
std::string exp1Line(long long stamp_us, long long left, long long right) {
  return exp1Line(stamp_us, left, right, [](std::size_t j) { return 1000 + j; });
}

std::vector<LogRecord> readAll(const std::string& content) {
  auto reader = openLogFromString(content, "exp1.dat");
  std::vector<LogRecord> records;
  LogRecord record;
  while (reader->next(record)) records.push_back(record);
  return records;
}

std::string errorOf(const std::string& content) {
  try {
    readAll(content);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Exp1Log, ScanGeometryDropsTheDetectionMargins) {
  auto reader = openLogFromString(exp1Line(212387282, 0, 0), "exp1.dat");
  EXPECT_EQ(reader->formatName(), "exp1");
  LogRecord r;
  ASSERT_TRUE(reader->next(r));
  const std::size_t used = kExp1Beams - 2 * kExp1DetectionMargin;
  ASSERT_EQ(r.scan.ranges.size(), used);
  EXPECT_FLOAT_EQ(r.scan.ranges.front(), 1.0f + kExp1DetectionMargin * 1e-3f);
  EXPECT_FLOAT_EQ(r.scan.ranges.back(), 1.0f + (kExp1Beams - kExp1DetectionMargin - 1) * 1e-3f);
  EXPECT_DOUBLE_EQ(r.scan.angle_increment, 2 * M_PI / 1024);
  // Beam 70 is URG step 114, 270 steps right of straight ahead (step 384).
  EXPECT_DOUBLE_EQ(r.scan.angle_min, -270 * 2 * M_PI / 1024);
  const double last = r.scan.angle_min + (used - 1) * r.scan.angle_increment;
  EXPECT_NEAR(last, (655 - 384) * 2 * M_PI / 1024, 1e-12);
  EXPECT_DOUBLE_EQ(r.scan.stamp, 212.387282);
  EXPECT_DOUBLE_EQ(r.scan.range_min, kExp1RangeMin);
  EXPECT_DOUBLE_EQ(r.scan.range_max, kExp1RangeMax);
  EXPECT_DOUBLE_EQ(r.scan.laser_in_base.x, 0.145);
  EXPECT_TRUE(r.has_odometry);
  EXPECT_FALSE(r.has_logged_pose);
  EXPECT_EQ(r.line, 1u);
  EXPECT_FALSE(reader->next(r));
}

TEST(Exp1Log, ZeroMeansNoReturnAndErrorCodesAreKeptForTheFilter) {
  const auto records = readAll(exp1Line(0, 0, 0, [](std::size_t j) {
    return j == kExp1DetectionMargin ? 0 : (j == kExp1DetectionMargin + 1 ? 7 : 5562);
  }));
  const auto& ranges = records.at(0).scan.ranges;
  EXPECT_FLOAT_EQ(ranges[0], static_cast<float>(kExp1RangeMax));  // >= range_max: no return
  EXPECT_FLOAT_EQ(ranges[1], 0.007f);                             // < range_min: dropped later
  EXPECT_FLOAT_EQ(ranges[2], 5.562f);
}

TEST(Exp1Log, OdometryIntegratesWheelTicks) {
  // Straight ahead one wheel turn, then turn on the spot, then one more turn forward.
  const long long turn = static_cast<long long>(kExp1TicksPerRevolution);
  const long long spin = 500;
  const auto records =
      readAll(exp1Line(0, 1000, 5000) + exp1Line(100000, 1000 + turn, 5000 + turn) +
              exp1Line(200000, 1000 + turn - spin, 5000 + turn + spin) +
              exp1Line(300000, 1000 + 2 * turn - spin, 5000 + 2 * turn + spin));
  ASSERT_EQ(records.size(), 4u);
  const double wheel_turn = 2 * M_PI * kExp1WheelRadius;
  EXPECT_DOUBLE_EQ(records[0].odometry.x, 0.0);
  EXPECT_NEAR(records[1].odometry.x, wheel_turn, 1e-12);
  EXPECT_NEAR(records[1].odometry.y, 0.0, 1e-12);
  EXPECT_NEAR(records[1].odometry.yaw, 0.0, 1e-12);
  const double yaw = 2 * spin * kMetresPerTick / (2 * kExp1HalfAxle);  // right wheel forward: CCW
  EXPECT_NEAR(records[2].odometry.x, wheel_turn, 1e-12);
  EXPECT_NEAR(records[2].odometry.yaw, yaw, 1e-12);
  EXPECT_NEAR(records[3].odometry.x, wheel_turn + wheel_turn * std::cos(yaw), 1e-12);
  EXPECT_NEAR(records[3].odometry.y, wheel_turn * std::sin(yaw), 1e-12);
  EXPECT_DOUBLE_EQ(records[3].scan.stamp, 0.3);
  EXPECT_EQ(records[3].index, 3u);
}

TEST(Exp1Log, ExtremeTicksDoNotOverflow) {
  const auto records =
      readAll(exp1Line(0, -9223372036854775807LL, 0) + exp1Line(1, 9223372036854775807LL, 0));
  ASSERT_EQ(records.size(), 2u);
  EXPECT_TRUE(std::isfinite(records[1].odometry.x));
}

TEST(Exp1Log, MalformedLinesNameFileAndLine) {
  const std::string good = exp1Line(0, 0, 0);
  std::string short_line = good;
  short_line.erase(short_line.rfind(' '));  // drop the trailing field
  EXPECT_EQ(errorOf(good + short_line + "\n"),
            "exp1.dat:2: expected 707 fields (timestamp, ?, 2 wheel ticks, 20 sensor fields, "
            "682 ranges, 1 ignored), got 706");
  std::string bad_ticks = good;
  bad_ticks.replace(bad_ticks.find(" 0 0 "), 5, " 0.5 0 ");
  EXPECT_EQ(errorOf(good + bad_ticks), "exp1.dat:2: left wheel ticks '0.5' is not an integer");
  std::string bad_range = good;
  bad_range.replace(bad_range.find(" 1001 "), 6, " x1001 ");
  EXPECT_EQ(errorOf(bad_range), "exp1.dat:1: range 1 'x1001' is not a number");
  std::string bad_stamp = good;
  bad_stamp.replace(0, 1, "1e3");
  EXPECT_EQ(errorOf(good + bad_stamp), "exp1.dat:2: timestamp '1e3' is not an integer");
}

TEST(Exp1Log, ShortNumericLinesAreNotExp1) {
  EXPECT_FALSE(looksLikeExp1("1 2 3 4 5"));
  EXPECT_TRUE(looksLikeExp1(exp1Line(0, 0, 0)));
  EXPECT_EQ(errorOf("1 2 3 4 5\n"),
            "exp1.dat: unknown log format (first line: '1 2 3 4 5'); expected a CARMEN log or a "
            "CoreSLAM exp1.dat");
}

TEST(Exp1LogRealData, SharedExp1HasPlausibleScansAndOdometry) {
  const std::string path = SPARSE_NAV_SOURCE_DIR "/../shared/datasets/exp1.dat";
  if (!fs::exists(path)) GTEST_SKIP() << path << " is absent";
  auto reader = openLog(path);
  EXPECT_EQ(reader->formatName(), "exp1");
  LogRecord r;
  std::size_t scans = 0;
  double path_length = 0.0, previous_stamp = -1.0;
  core::Pose2 previous;
  std::size_t valid = 0, total = 0;
  while (reader->next(r)) {
    ASSERT_EQ(r.scan.ranges.size(), kExp1Beams - 2 * kExp1DetectionMargin);
    EXPECT_GT(r.scan.stamp, previous_stamp);
    if (scans++ > 0)
      path_length += std::hypot(r.odometry.x - previous.x, r.odometry.y - previous.y);
    previous = r.odometry;
    previous_stamp = r.scan.stamp;
    for (const float v : r.scan.ranges) {
      valid += (v >= r.scan.range_min && v < r.scan.range_max) ? 1 : 0;
      ++total;
    }
  }
  EXPECT_EQ(scans, 756u);
  EXPECT_NEAR(previous_stamp - 212.387282, 74.6, 0.1);  // SOURCES.md: 74.6 s
  // About 45 m: a few tens of metres, so the tick scale is right.
  EXPECT_GT(path_length, 20.0);
  EXPECT_LT(path_length, 100.0);
  EXPECT_GT(valid, total / 3);  // indoors, most inner beams see something
}

}  // namespace
}  // namespace sparse_nav::io
