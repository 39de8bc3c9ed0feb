#include <gtest/gtest.h>
#include <stdlib.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <sstream>
#include <stdexcept>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/atomic_file.hpp"
#include "sparse_nav/io/pcd.hpp"
#include "sparse_nav/io/tum.hpp"

namespace sparse_nav::io {
namespace {

using core::InputError;

std::string tempDir() {
  char t[] = "/tmp/sparse_nav_pcd_tum_test_XXXXXX";
  return mkdtemp(t);
}

TEST(Pcd, WritesVersion07AsciiHeaderAndPoints) {
  const std::vector<Eigen::Vector3f> points = {{1.5f, -2.0f, 0.0f}, {0.1f, 1e-8f, 3e7f}};
  EXPECT_EQ(formatPcd(points),
            "# .PCD v0.7 - Point Cloud Data file format\n"
            "VERSION 0.7\n"
            "FIELDS x y z\n"
            "SIZE 4 4 4\n"
            "TYPE F F F\n"
            "COUNT 1 1 1\n"
            "WIDTH 2\n"
            "HEIGHT 1\n"
            "VIEWPOINT 0 0 0 1 0 0 0\n"
            "POINTS 2\n"
            "DATA ascii\n"
            "1.5 -2 0\n"
            "0.1 1e-08 3e+07\n");  // to_chars: the shorter of fixed and scientific
}

TEST(Pcd, EmptyCloudIsValid) {
  const std::string text = formatPcd({});
  EXPECT_NE(text.find("WIDTH 0\n"), std::string::npos);
  EXPECT_NE(text.find("POINTS 0\nDATA ascii\n"), std::string::npos);
}

TEST(Pcd, FloatsRoundTripExactly) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> d(-500.0f, 500.0f);
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 1000; ++i) points.emplace_back(d(rng), d(rng), d(rng));
  const std::string text = formatPcd(points);
  std::istringstream in(text.substr(text.find("DATA ascii\n") + 11));
  for (const auto& p : points) {
    for (int k = 0; k < 3; ++k) {
      std::string token;
      in >> token;
      float v = 0;
      std::from_chars(token.data(), token.data() + token.size(), v);
      EXPECT_EQ(v, p[k]);
    }
  }
}

TEST(Pcd, WritesFilesAtomically) {
  const std::string dir = tempDir();
  const std::vector<Eigen::Vector3f> points = {{1, 2, 3}};
  writePcd(dir + "/m.pcd", points);
  EXPECT_EQ(readFileBytes(dir + "/m.pcd"), formatPcd(points));
  EXPECT_THROW(writePcd(dir + "/none/m.pcd", points), InputError);
  std::filesystem::remove_all(dir);
}

std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof(b));
  return b;
}

TEST(Tum, FormatsOneLinePerPose) {
  const std::vector<StampedPose> poses = {{0.5, core::Pose2(1.0, -2.0, 0.0)},
                                          {1.25, core::Pose2(0.1, 0.2, M_PI)}};
  const std::string text = formatTum(poses);
  EXPECT_EQ(text.substr(0, text.find('\n') + 1), "0.5 1 -2 0 0 0 0 1\n");
  EXPECT_EQ(text.substr(text.find('\n') + 1), "1.25 0.1 0.2 0 0 0 1 6.123233995736766e-17\n");
}

TEST(Tum, RoundTripIsBitExactForStampAndPosition) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coord(-1e4, 1e4), angle(-M_PI, M_PI);
  std::vector<StampedPose> poses;
  for (int i = 0; i < 2000; ++i) {
    poses.push_back({1.6e9 + i * 0.0123456789, core::Pose2(coord(rng), coord(rng), angle(rng))});
  }
  poses.push_back({0.0, core::Pose2(-0.0, 1e-300, M_PI)});
  poses.push_back({1.0, core::Pose2(0.0, 0.0, -M_PI + 1e-12)});
  const std::vector<StampedPose> back = parseTum(formatTum(poses), "mem");
  ASSERT_EQ(back.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(bits(back[i].stamp), bits(poses[i].stamp)) << i;
    EXPECT_EQ(bits(back[i].pose.x), bits(poses[i].pose.x)) << i;
    EXPECT_EQ(bits(back[i].pose.y), bits(poses[i].pose.y)) << i;
    EXPECT_NEAR(back[i].pose.yaw, poses[i].pose.yaw, 4e-16 * M_PI) << i;
  }
}

TEST(Tum, ReadsCommentsBlankLinesCrlfAndGeneralQuaternions) {
  const double half = 0.15;  // yaw 0.3
  std::ostringstream text;
  text.precision(17);
  text << "# timestamp tx ty tz qx qy qz qw\n\n"
       << "1 2 3 4 0 0 " << 2 * std::sin(half) << " " << 2 * std::cos(half) << "\r\n"  // scaled
       << "\t2  0 0 0   0 0 -1 0\n"                                                    // yaw pi
       << "3 0 0 0 0 0 0 -1\n";                                                        // -q == q
  const auto poses = parseTum(text.str(), "t.tum");
  ASSERT_EQ(poses.size(), 3U);
  EXPECT_EQ(poses[0].stamp, 1.0);
  EXPECT_EQ(poses[0].pose.x, 2.0);
  EXPECT_EQ(poses[0].pose.y, 3.0);
  EXPECT_NEAR(poses[0].pose.yaw, 0.3, 1e-15);
  EXPECT_NEAR(std::abs(poses[1].pose.yaw), M_PI, 1e-15);
  EXPECT_NEAR(poses[2].pose.yaw, 0.0, 1e-15);

  // A rotation about x by 180 deg combined with yaw: heading is still read from the matrix.
  const auto tilted = parseTum("0 0 0 0 1 0 0 0\n", "t.tum");  // roll pi: heading 0
  EXPECT_NEAR(tilted[0].pose.yaw, 0.0, 1e-15);
}

std::string tumError(const std::string& text) {
  try {
    parseTum(text, "t.tum");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Tum, ErrorsNameFileAndLine) {
  EXPECT_EQ(tumError("0 0 0 0 0 0 0 1\n# c\n1 2 3\n"),
            "t.tum:3: 3 fields, expected 8 ('t x y z qx qy qz qw')");
  EXPECT_NE(tumError("0 0 0 0 0 0 0 1 9\n").find("t.tum:1: more than 8 fields"), std::string::npos);
  EXPECT_NE(tumError("0 0 x 0 0 0 0 1\n").find("t.tum:1: field 3 is not a finite number: 'x'"),
            std::string::npos);
  EXPECT_NE(tumError("0 nan 0 0 0 0 0 1\n").find("field 2"), std::string::npos);
  EXPECT_NE(tumError("\n\n0 0 0 0 0 0 0 0\n").find("t.tum:3: zero quaternion"), std::string::npos);
  EXPECT_NE(tumError("0,1 0 0 0 0 0 0 1\n").find("field 1"), std::string::npos);
}

TEST(Tum, WriteAndReadFiles) {
  const std::string dir = tempDir();
  const std::vector<StampedPose> poses = {{3.0, core::Pose2(1, 2, 0.5)}};
  writeTum(dir + "/t.tum", poses);
  const auto back = readTum(dir + "/t.tum");
  ASSERT_EQ(back.size(), 1U);
  EXPECT_EQ(back[0].pose.x, 1.0);
  EXPECT_TRUE(parseTum("", "e").empty());
  try {
    readTum(dir + "/none.tum");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("none.tum"), std::string::npos);
  }
  EXPECT_THROW(formatTum({{std::nan(""), core::Pose2()}}), std::invalid_argument);
  EXPECT_THROW(formatTum({{0.0, core::Pose2(0, HUGE_VAL, 0)}}), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sparse_nav::io
