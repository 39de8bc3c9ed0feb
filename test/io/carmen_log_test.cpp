// CARMEN log reader: every message type and edge case on inline fixtures, then the real logs.

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/carmen_log.hpp"
#include "sparse_nav/io/log_reader.hpp"

namespace sparse_nav::io {
namespace {

namespace fs = std::filesystem;
using core::InputError;

/// "FLASER n r r ... <tail>" with ranges 1.0, 1.01, 1.02, ...
std::string flaser(int n, const std::string& tail) {
  std::ostringstream out;
  out << "FLASER " << n;
  for (int i = 0; i < n; ++i) out << ' ' << 1.0 + 0.01 * i;
  out << ' ' << tail << '\n';
  return out.str();
}
const char* kPosesAndStamp = "1 2 0.5 10 20 -0.5 12.5 host 12.6";

std::vector<LogRecord> readAll(LogReader& reader) {
  std::vector<LogRecord> records;
  LogRecord record;
  while (reader.next(record)) records.push_back(record);
  return records;
}
std::vector<LogRecord> readAll(const std::string& content) {
  auto reader = openLogFromString(content, "test.log");
  return readAll(*reader);
}

/// The InputError message of reading `content` to the end ("" if none).
std::string errorOf(const std::string& content) {
  try {
    auto reader = openLogFromString(content, "test.log");
    readAll(*reader);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

fs::path tempPath(const std::string& name) {
  return fs::temp_directory_path() /
         ("sparse_nav_carmen_test_" + std::to_string(::getpid()) + "_" + name);
}

void writeGzip(const fs::path& path, const std::string& content) {
  gzFile file = gzopen(path.c_str(), "wb");
  ASSERT_NE(file, nullptr);
  ASSERT_EQ(gzwrite(file, content.data(), static_cast<unsigned>(content.size())),
            static_cast<int>(content.size()));
  ASSERT_EQ(gzclose(file), Z_OK);
}

TEST(CarmenLog, Flaser180UsesCarmenAnglesPosesAndStamp) {
  const auto records = readAll(flaser(180, kPosesAndStamp));
  ASSERT_EQ(records.size(), 1u);
  const LogRecord& r = records[0];
  EXPECT_EQ(r.index, 0u);
  EXPECT_EQ(r.line, 1u);
  ASSERT_EQ(r.scan.ranges.size(), 180u);
  EXPECT_FLOAT_EQ(r.scan.ranges[0], 1.0f);
  EXPECT_FLOAT_EQ(r.scan.ranges[179], 2.79f);
  EXPECT_DOUBLE_EQ(r.scan.angle_min, -M_PI / 2);
  EXPECT_DOUBLE_EQ(r.scan.angle_increment, M_PI / 180);
  EXPECT_DOUBLE_EQ(r.scan.stamp, 12.5);
  EXPECT_DOUBLE_EQ(r.scan.range_min, 0.0);
  EXPECT_DOUBLE_EQ(r.scan.range_max, kCarmenDefaultRangeMax);
  EXPECT_DOUBLE_EQ(r.scan.laser_in_base.x, 0.0);
  ASSERT_TRUE(r.has_logged_pose);
  EXPECT_DOUBLE_EQ(r.logged_pose.x, 1);
  EXPECT_DOUBLE_EQ(r.logged_pose.y, 2);
  EXPECT_DOUBLE_EQ(r.logged_pose.yaw, 0.5);
  ASSERT_TRUE(r.has_odometry);
  EXPECT_DOUBLE_EQ(r.odometry.x, 10);
  EXPECT_DOUBLE_EQ(r.odometry.y, 20);
  EXPECT_DOUBLE_EQ(r.odometry.yaw, -0.5);
}

TEST(CarmenLog, BeamAnglesDependOnBeamCount) {
  struct Case {
    int n;
    double increment;
  };
  for (const Case c : {Case{180, M_PI / 180}, Case{181, M_PI / 180}, Case{360, M_PI / 360},
                       Case{361, M_PI / 360}, Case{5, M_PI / 4}}) {
    const auto records = readAll(flaser(c.n, kPosesAndStamp));
    ASSERT_EQ(records.size(), 1u) << c.n;
    EXPECT_DOUBLE_EQ(records[0].scan.angle_min, -M_PI / 2) << c.n;
    EXPECT_DOUBLE_EQ(records[0].scan.angle_increment, c.increment) << c.n;
    const double last = records[0].scan.angle_min + (c.n - 1) * records[0].scan.angle_increment;
    EXPECT_NEAR(last, (c.n == 180 || c.n == 360) ? M_PI / 2 - c.increment : M_PI / 2, 1e-12);
  }
  const auto single = readAll(flaser(1, kPosesAndStamp));
  EXPECT_DOUBLE_EQ(single[0].scan.angle_min, 0.0);
  EXPECT_DOUBLE_EQ(single[0].scan.angle_increment, 0.0);
}

TEST(CarmenLog, FlaserWithoutTimestampsIsStampedAtTenHertz) {
  const auto records =
      readAll(flaser(3, "0 0 0 0 0 0") + flaser(3, "0 0 0 1 0 0") + flaser(3, "0 0 0 2 0 0"));
  ASSERT_EQ(records.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(records[i].scan.stamp, i * kCarmenNoTimestampPeriod);
    EXPECT_EQ(records[i].index, i);
    EXPECT_EQ(records[i].line, i + 1);
    EXPECT_DOUBLE_EQ(records[i].odometry.x, static_cast<double>(i));
  }
}

TEST(CarmenLog, MixingTimedAndUntimedScansIsAnError) {
  EXPECT_EQ(errorOf(flaser(3, kPosesAndStamp) + flaser(3, "0 0 0 0 0 0")),
            "test.log:2: FLASER: no timestamps, but earlier scans have them (cut line?)");
}

TEST(CarmenLog, ParamsSetLaserOffsetAndMaxRangeFromTheirLineOn) {
  const auto records =
      readAll("PARAM robot_frontlaser_offset 0.25 nohost 0\n" + flaser(3, kPosesAndStamp) +
              "PARAM robot_frontlaser_offset -0.04 nohost 0\n"
              "PARAM robot_front_laser_max 50 1134863807.659323 b21 1.0\n" +
              flaser(3, kPosesAndStamp));
  ASSERT_EQ(records.size(), 2u);
  EXPECT_DOUBLE_EQ(records[0].scan.laser_in_base.x, 0.25);
  EXPECT_DOUBLE_EQ(records[0].scan.range_max, kCarmenDefaultRangeMax);
  EXPECT_DOUBLE_EQ(records[1].scan.laser_in_base.x, -0.04);
  EXPECT_DOUBLE_EQ(records[1].scan.laser_in_base.y, 0.0);
  EXPECT_DOUBLE_EQ(records[1].scan.range_max, 50.0);
  EXPECT_EQ(records[1].line, 5u);
}

TEST(CarmenLog, BadParamValuesAreErrors) {
  EXPECT_EQ(errorOf("PARAM robot_front_laser_max -1 nohost 0\n" + flaser(3, kPosesAndStamp)),
            "test.log:1: PARAM: robot_front_laser_max must be positive");
  EXPECT_EQ(errorOf("PARAM robot_frontlaser_offset abc nohost 0\n" + flaser(3, kPosesAndStamp)),
            "test.log:1: PARAM: robot_frontlaser_offset 'abc' is not a number");
}

// ROBOTLASER1 with 3 beams and 2 remissions; laser 0.2 m ahead of a robot at (1, 2, pi/2).
const char* kRobotLaser =
    "ROBOTLASER1 0 -1.0 2.0 1.0 30.0 0.01 0 3 1.5 2.5 3.5 2 100 200 "
    "1.0 2.2 1.6707963267948966 1.0 2.0 1.5707963267948966 0.3 0.1 0.5 0.2 0 "
    "7.25 host 7.26\n";

TEST(CarmenLog, RobotLaserGivesLaserMountFromBothPoses) {
  const auto records = readAll(kRobotLaser);
  ASSERT_EQ(records.size(), 1u);
  const LogRecord& r = records[0];
  ASSERT_EQ(r.scan.ranges.size(), 3u);
  EXPECT_FLOAT_EQ(r.scan.ranges[2], 3.5f);
  EXPECT_DOUBLE_EQ(r.scan.angle_min, -1.0);
  EXPECT_DOUBLE_EQ(r.scan.angle_increment, 1.0);
  EXPECT_DOUBLE_EQ(r.scan.range_max, 30.0);
  EXPECT_DOUBLE_EQ(r.scan.stamp, 7.25);
  EXPECT_TRUE(r.has_odometry);
  EXPECT_FALSE(r.has_logged_pose);
  EXPECT_DOUBLE_EQ(r.odometry.x, 1.0);
  EXPECT_DOUBLE_EQ(r.odometry.yaw, M_PI / 2);
  EXPECT_NEAR(r.scan.laser_in_base.x, 0.2, 1e-12);
  EXPECT_NEAR(r.scan.laser_in_base.y, 0.0, 1e-12);
  EXPECT_NEAR(r.scan.laser_in_base.yaw, 0.1, 1e-12);
  auto reader = openLogFromString(kRobotLaser, "test.log");
  EXPECT_EQ(reader->formatName(), "CARMEN ROBOTLASER1");
}

TEST(CarmenLog, RobotLaserFieldCountErrors) {
  EXPECT_EQ(errorOf("ROBOTLASER1 0 -1.0 2.0 1.0 30.0 0.01 0 3 1.5 2.5 3.5 0 1 2 3\n"),
            "test.log:1: ROBOTLASER1: expected 14 fields after the 0 remissions, got 3");
  EXPECT_EQ(errorOf("ROBOTLASER1 0 -1.0 2.0 1.0 30.0 0.01 0 3 1.5 2.5 3.5 9 1 2\n"),
            "test.log:1: ROBOTLASER1: remission count 9 does not fit the 2 fields left");
  EXPECT_EQ(errorOf("ROBOTLASER1 0 -1.0 2.0 1.0 0 0.01 0 3 1.5 2.5 3.5 0\n"),
            "test.log:1: ROBOTLASER1: maximum_range must be positive");
}

TEST(CarmenLog, FlaserWinsOverRobotLaserWhichIsThenIgnored) {
  auto reader = openLogFromString(
      std::string(kRobotLaser) + flaser(3, kPosesAndStamp) + kRobotLaser, "test.log");
  EXPECT_EQ(reader->formatName(), "CARMEN FLASER");
  const auto records = readAll(*reader);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].line, 2u);
  EXPECT_EQ(reader->stats().ignored_lines, 2u);
}

std::string rawLaser(double stamp) {
  return "RAWLASER1 0 -1.5707963 3.1415926 0.0174533 81.9 0.01 0 3 1 2 3 0 " +
         std::to_string(stamp) + " host " + std::to_string(stamp) + "\n";
}
std::string odom(double stamp, double x, double yaw) {
  return "ODOM " + std::to_string(x) + " 0 " + std::to_string(yaw) + " 0 0 0 " +
         std::to_string(stamp) + " host " + std::to_string(stamp) + "\n";
}

TEST(CarmenLog, RawLaserTakesOdometryInterpolatedFromOdomLines) {
  // Scans before the first, between, exactly at, and after the last ODOM; the second
  // interval crosses the yaw wrap at pi.
  const std::string log = "PARAM robot_frontlaser_offset 0.1 nohost 0\n" + rawLaser(0.5) +
                          odom(1.0, 0.0, 3.0) + rawLaser(1.25) + odom(2.0, 4.0, -3.0) +
                          rawLaser(2.0) + rawLaser(2.5) + odom(3.0, 6.0, 3.0) + rawLaser(4.0);
  auto reader = openLogFromString(log, "test.log");
  EXPECT_EQ(reader->formatName(), "CARMEN RAWLASER1");
  const auto records = readAll(*reader);
  ASSERT_EQ(records.size(), 5u);
  for (const LogRecord& r : records) {
    EXPECT_TRUE(r.has_odometry);
    EXPECT_FALSE(r.has_logged_pose);
    EXPECT_DOUBLE_EQ(r.scan.laser_in_base.x, 0.1);
    EXPECT_DOUBLE_EQ(r.scan.range_max, 81.9);
  }
  EXPECT_DOUBLE_EQ(records[0].odometry.x, 0.0);  // before the first ODOM: the first one
  EXPECT_DOUBLE_EQ(records[0].odometry.yaw, 3.0);
  EXPECT_DOUBLE_EQ(records[1].odometry.x, 1.0);  // a quarter of the way from 0 to 4
  const double wrap = 2 * M_PI - 6.0;            // 3.0 -> -3.0 the short way round
  EXPECT_NEAR(records[1].odometry.yaw, core::normalizeAngle(3.0 + 0.25 * wrap), 1e-12);
  EXPECT_DOUBLE_EQ(records[2].odometry.x, 4.0);
  EXPECT_DOUBLE_EQ(records[3].odometry.x, 5.0);
  EXPECT_NEAR(records[3].odometry.yaw, core::normalizeAngle(-3.0 - 0.5 * wrap), 1e-12);
  EXPECT_DOUBLE_EQ(records[4].odometry.x, 6.0);  // after the last ODOM: the latest one
  EXPECT_EQ(records[4].index, 4u);
  EXPECT_EQ(records[4].line, 9u);
  EXPECT_EQ(reader->stats().odometry_lines, 3u);
  EXPECT_EQ(reader->stats().scans, 5u);
  EXPECT_EQ(reader->stats().lines, 9u);
}

TEST(CarmenLog, RawLaserWithoutOdomLinesHasNoOdometry) {
  const auto records = readAll(rawLaser(1.0) + rawLaser(2.0));
  ASSERT_EQ(records.size(), 2u);
  EXPECT_FALSE(records[0].has_odometry);
  EXPECT_DOUBLE_EQ(records[1].scan.stamp, 2.0);
}

TEST(CarmenLog, OdomLinesWithoutStampsCannotBeMatchedToScans) {
  EXPECT_EQ(errorOf(rawLaser(1.0) + "ODOM 0 0 0 0 0 0\n"),
            "test.log:2: ODOM: no timestamp to match the scans with");
}

TEST(CarmenLog, IgnoredLinesAreCounted) {
  const std::string log =
      "# CARMEN Logfile\n"
      "# message formats defined: PARAM SYNC ODOM FLASER\n"
      "\n"
      "PARAM robot_use_laser on nohost 0\n"
      "SYNC whatever\n"
      "NEFF 60\n"
      "TRUEPOS 1 2 3 4 5 6 7 host 8\n" +
      odom(1.0, 0, 0) + rawLaser(1.0) + flaser(3, kPosesAndStamp) + "   \r\n";
  auto reader = openLogFromString(log, "test.log");
  const auto records = readAll(*reader);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].line, 10u);
  const LogReaderStats& s = reader->stats();
  EXPECT_EQ(s.lines, 11u);
  EXPECT_EQ(s.scans, 1u);
  EXPECT_EQ(s.odometry_lines, 1u);
  EXPECT_EQ(s.ignored_lines, 9u);  // 3 comments/blank, PARAM, SYNC, NEFF, TRUEPOS, RAW, blank
}

TEST(CarmenLog, CrLfLineEndingsAreAccepted) {
  std::string line = flaser(3, kPosesAndStamp);
  line.insert(line.size() - 1, "\r");
  const auto records = readAll(line + line);
  ASSERT_EQ(records.size(), 2u);
  EXPECT_DOUBLE_EQ(records[1].scan.stamp, 12.5);
}

TEST(CarmenLog, OddRangeValuesAreKeptNotRejected) {
  const auto records = readAll("FLASER 5 nan inf -1 0 1e999 0 0 0 0 0 0\n");
  ASSERT_EQ(records.size(), 1u);
  const auto& r = records[0].scan.ranges;
  EXPECT_TRUE(std::isnan(r[0]));
  EXPECT_TRUE(std::isinf(r[1]));
  EXPECT_FLOAT_EQ(r[2], -1.0f);
  EXPECT_FLOAT_EQ(r[3], 0.0f);
  EXPECT_TRUE(std::isinf(r[4]));
}

TEST(CarmenLog, MalformedFlaserLinesNameFileAndLine) {
  const std::string good = flaser(180, kPosesAndStamp);
  EXPECT_EQ(errorOf(good + good + "FLASER 180 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17\n"),
            "test.log:3: FLASER: expected 180 ranges, got 17");
  EXPECT_EQ(errorOf("FLASER 3 1 2 3 0 0 0 0 0\n"),
            "test.log:1: FLASER: expected 6 pose fields and an optional 'ipc_timestamp hostname "
            "logger_timestamp' after the 3 ranges, got 5 fields");
  EXPECT_EQ(errorOf("FLASER 3 1 2 abc 0 0 0 0 0 0\n"),
            "test.log:1: FLASER: range 2 'abc' is not a number");
  EXPECT_EQ(errorOf("FLASER 0 0 0 0 0 0 0\n"),
            "test.log:1: FLASER: beam count 0 is out of range (1..10000)");
  EXPECT_EQ(errorOf("FLASER 20000 0 0 0 0 0 0\n"),
            "test.log:1: FLASER: beam count 20000 is out of range (1..10000)");
  EXPECT_EQ(errorOf("FLASER -3 0 0 0 0 0 0\n"),
            "test.log:1: FLASER: beam count -3 is out of range (1..10000)");
  EXPECT_EQ(errorOf("FLASER 3.0 1 2 3 0 0 0 0 0 0\n"),
            "test.log:1: FLASER: beam count '3.0' is not an integer");
  EXPECT_EQ(errorOf("FLASER\n"), "test.log:1: FLASER: missing beam count");
  EXPECT_EQ(errorOf("FLASER 3 1 2 3 0 0 0 nan 0 0\n"),
            "test.log:1: FLASER: odometry x 'nan' is not finite");
  EXPECT_EQ(errorOf("FLASER 3 1 2 3 0 0 0 0 0 0 x host 1\n"),
            "test.log:1: FLASER: ipc_timestamp 'x' is not a number");
  EXPECT_EQ(errorOf(good + "3.5 2.0\n"), "test.log:2: expected a CARMEN message name, got '3.5'");
  EXPECT_EQ(errorOf("ODOM 1 2 3\n" + good),
            "test.log:1: ODOM: expected 'x y theta tv rv accel' and "
            "an optional 'ipc_timestamp hostname "
            "logger_timestamp', got 3 fields");
}

TEST(CarmenLog, EmptyCommentOnlyAndScanlessLogsAreErrors) {
  EXPECT_EQ(errorOf(""), "test.log: no scans: the log is empty or holds only comments");
  EXPECT_EQ(errorOf("# CARMEN Logfile\n\n# nothing else\n"),
            "test.log: no scans: the log is empty or holds only comments");
  EXPECT_EQ(errorOf("PARAM robot_use_laser on nohost 0\nODOM 0 0 0 0 0 0 1 host 1\n"),
            "test.log: no scans: no FLASER, ROBOTLASER1 or RAWLASER1 lines in this CARMEN log");
}

TEST(CarmenLog, UnknownFormatIsAnError) {
  EXPECT_EQ(errorOf("hello world\n"),
            "test.log: unknown log format (first line: 'hello world'); expected a CARMEN log "
            "or a CoreSLAM exp1.dat");
  EXPECT_EQ(errorOf(std::string("\x89PNG\r\n\x1a\n", 8)),
            "test.log: unknown log format (first line: '?PNG'); expected a CARMEN log or a "
            "CoreSLAM exp1.dat");
}

TEST(CarmenLog, MissingFileIsAnError) {
  try {
    openLog("/nonexistent/intel.log");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/intel.log: cannot open: No such file or directory");
  }
  const std::string dir = fs::temp_directory_path().string();
  try {
    openLog(dir);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.what(), dir + ": cannot open: is a directory");
  }
}

TEST(CarmenLog, ReadsGzipAndRejectsTruncatedGzip) {
  std::string log;
  for (int i = 0; i < 2000; ++i) log += flaser(180, kPosesAndStamp);
  const fs::path path = tempPath("log.gz");
  writeGzip(path, log);
  {
    auto reader = openLog(path.string());
    EXPECT_EQ(readAll(*reader).size(), 2000u);
  }
  fs::resize_file(path, fs::file_size(path) / 2);
  try {
    openLog(path.string());
    FAIL() << "no exception";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path.string() + ": truncated or corrupt file after line ", 0), 0u) << what;
    EXPECT_NE(what.find("unexpected end of file"), std::string::npos) << what;
  }
  fs::remove(path);
}

TEST(CarmenLog, PlainFileCutMidRecordIsAnError) {
  const std::string log = flaser(180, kPosesAndStamp) + flaser(180, kPosesAndStamp);
  const fs::path path = tempPath("cut.log");
  std::ofstream(path) << log.substr(0, log.size() - 600);
  try {
    auto reader = openLog(path.string());
    readAll(*reader);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(
        std::string(e.what()).rfind(path.string() + ":2: FLASER: expected 180 ranges, got", 0), 0u)
        << e.what();
  }
  fs::remove(path);
}

// --- real logs --------------------------------------------------------------------------------

struct LogSummary {
  std::size_t scans = 0;
  std::size_t beams = 0;  ///< of every scan, or 0 if they differ
  bool poses_equal = true;
  std::size_t nan_ranges = 0;
};

LogSummary summarize(const std::string& path) {
  auto reader = openLog(path);
  LogSummary s;
  LogRecord r;
  while (reader->next(r)) {
    if (s.scans++ == 0) s.beams = r.scan.ranges.size();
    if (r.scan.ranges.size() != s.beams) s.beams = 0;
    EXPECT_TRUE(r.has_odometry);
    s.poses_equal = s.poses_equal && std::fabs(r.logged_pose.x - r.odometry.x) < 1e-5 &&
                    std::fabs(r.logged_pose.y - r.odometry.y) < 1e-5;
    for (const float v : r.scan.ranges) s.nan_ranges += std::isnan(v) ? 1 : 0;
  }
  EXPECT_EQ(reader->stats().scans, s.scans);
  return s;
}

TEST(CarmenLogRealData, BundledIntelOdomLog) {
  const std::string path = SPARSE_NAV_SOURCE_DIR "/data/intel-odom.log.gz";
  if (!fs::exists(path)) GTEST_SKIP() << path << " is absent";
  const LogSummary s = summarize(path);
  EXPECT_EQ(s.scans, 910u);
  EXPECT_EQ(s.beams, 180u);
  EXPECT_FALSE(s.poses_equal);  // noisy odometry next to the reference poses
}

TEST(CarmenLogRealData, SharedDatasetsHaveTheDocumentedCounts) {
  const std::string dir = SPARSE_NAV_SOURCE_DIR "/../shared/datasets";
  if (!fs::exists(dir)) GTEST_SKIP() << dir << " is absent";
  struct Expected {
    const char* name;
    std::size_t scans, beams;
  };
  // SOURCES.md, tables 1 and 4.
  const Expected logs[] = {{"aces", 440, 180},   {"csail", 406, 361},        {"edmonton", 340, 180},
                           {"fhw", 488, 180},    {"freiburg-101", 292, 360}, {"intel", 910, 180},
                           {"orebro", 237, 181}, {"seattle", 241, 361}};
  for (const Expected& e : logs) {
    for (const char* kind : {"-corrected.log.gz", "-odom.log.gz"}) {
      const std::string path = dir + "/" + e.name + kind;
      if (!fs::exists(path)) continue;
      SCOPED_TRACE(path);
      const LogSummary s = summarize(path);
      EXPECT_EQ(s.scans, e.scans);
      EXPECT_EQ(s.beams, e.beams);
      // Corrected logs repeat the reference pose as odometry; -odom logs hold noisy odometry.
      EXPECT_EQ(s.poses_equal, std::string(kind) == "-corrected.log.gz");
    }
  }
  const std::string sm3 = dir + "/laserazosSM3.log";
  if (fs::exists(sm3)) {
    const LogSummary s = summarize(sm3);
    EXPECT_EQ(s.scans, 778u);
    EXPECT_EQ(s.beams, 361u);
    EXPECT_GT(s.nan_ranges, 0u);  // its no-return readings are NaN, kept as such
    auto reader = openLog(sm3);
    LogRecord r;
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(reader->next(r));
    EXPECT_DOUBLE_EQ(r.scan.stamp, 2 * kCarmenNoTimestampPeriod);  // no timestamps in the file
  }
}

TEST(CarmenLogRealData, ParamsOfFreiburgAndCsailAreApplied) {
  const std::string dir = SPARSE_NAV_SOURCE_DIR "/../shared/datasets";
  if (!fs::exists(dir + "/freiburg-101-odom.log.gz") || !fs::exists(dir + "/csail-odom.log.gz")) {
    GTEST_SKIP() << "shared datasets are absent";
  }
  LogRecord r;
  auto freiburg = openLog(dir + "/freiburg-101-odom.log.gz");
  ASSERT_TRUE(freiburg->next(r));
  EXPECT_DOUBLE_EQ(r.scan.laser_in_base.x, -0.04);
  EXPECT_DOUBLE_EQ(r.scan.range_max, 80.99);
  auto csail = openLog(dir + "/csail-odom.log.gz");
  ASSERT_TRUE(csail->next(r));
  EXPECT_DOUBLE_EQ(r.scan.range_max, 50.0);
}

}  // namespace
}  // namespace sparse_nav::io
