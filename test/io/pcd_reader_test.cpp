// The PCD reader (io/pcd.hpp): ASCII and binary bodies, extra fields, and clear errors for
// corrupt, truncated and unsupported files; 6-DoF TUM round trip (io/tum.hpp).

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/pcd.hpp"
#include "sparse_nav/io/tum.hpp"

namespace sparse_nav::io {
namespace {

/// A binary PCD with fields x y z intensity (F 4) and a 2-byte ring (U 2) after them.
std::string binaryPcd(const std::vector<Eigen::Vector3f>& pts, std::size_t declared) {
  std::string s =
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity ring\n"
      "SIZE 4 4 4 4 2\nTYPE F F F F U\nCOUNT 1 1 1 1 1\nWIDTH " +
      std::to_string(declared) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
      std::to_string(declared) + "\nDATA binary\n";
  for (const auto& p : pts) {
    const float v[4] = {p.x(), p.y(), p.z(), 42.0f};
    const std::uint16_t ring = 7;
    s.append(reinterpret_cast<const char*>(v), sizeof v);
    s.append(reinterpret_cast<const char*>(&ring), sizeof ring);
  }
  return s;
}

/// The message of the InputError parsePcd throws, or "" when it does not throw.
std::string errorOf(const std::string& bytes) {
  try {
    parsePcd(bytes, "f.pcd");
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

const std::vector<Eigen::Vector3f> kPoints = {
    {1.5f, -2.25f, 0.125f}, {0.1f, 0.2f, 0.3f}, {-1e3f, 7.0f, 1e-7f}};

TEST(PcdReader, AsciiRoundTripsOurWriter) {
  const PcdCloud c = parsePcd(formatPcd(kPoints), "a.pcd");
  EXPECT_FALSE(c.binary);
  ASSERT_EQ(c.points.size(), kPoints.size());
  for (std::size_t i = 0; i < kPoints.size(); ++i) EXPECT_EQ(c.points[i], kPoints[i]);
}

TEST(PcdReader, BinaryWithExtraFields) {
  const PcdCloud c = parsePcd(binaryPcd(kPoints, kPoints.size()), "b.pcd");
  EXPECT_TRUE(c.binary);
  EXPECT_EQ(c.fields.size(), 5u);
  ASSERT_EQ(c.points.size(), kPoints.size());
  for (std::size_t i = 0; i < kPoints.size(); ++i) EXPECT_EQ(c.points[i], kPoints[i]);
}

TEST(PcdReader, AsciiWithIntensityFirstAndNanPoints) {
  const std::string s =
      "VERSION .7\nFIELDS intensity x y z\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 2\nHEIGHT 1\n"
      "POINTS 2\nDATA ascii\n5 1 2 3\n\n6 nan nan nan\n";
  const PcdCloud c = parsePcd(s, "i.pcd");
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_EQ(c.points[0], Eigen::Vector3f(1, 2, 3));
  EXPECT_TRUE(std::isnan(c.points[1].x()));
}

TEST(PcdReader, CorruptFilesGiveClearErrors) {
  const std::string good = formatPcd(kPoints);
  const auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  const auto expectError = [](const std::string& bytes, const std::string& what) {
    const std::string e = errorOf(bytes);
    EXPECT_NE(e.find(what), std::string::npos) << "got '" << e << "', expected '" << what << "'";
    EXPECT_EQ(e.rfind("f.pcd: ", 0), 0u) << e;
  };
  expectError("", "no DATA line");
  expectError("hello world\n", "unexpected header line");
  expectError(replace("DATA ascii", "DATA binary_compressed"),
              "binary_compressed is not supported");
  expectError(replace("DATA ascii", "DATA zip"), "DATA must be ascii or binary");
  expectError(replace("FIELDS x y z", "FIELDS x y w"), "no field z");
  expectError(replace("SIZE 4 4 4", "SIZE 4 4"), "SIZE has 2 entries for 3 fields");
  expectError(replace("TYPE F F F", "TYPE F F I"), "field z must be TYPE F");
  expectError(replace("POINTS 3", "POINTS 4"), "POINTS 4 != WIDTH * HEIGHT 3");
  expectError(replace("WIDTH 3", "WIDTH x"), "WIDTH is not a count");
  expectError(replace("1.5 -2.25", "1.5x -2.25"), "point 0: bad number");
  expectError(replace("0.1 0.2 0.3", "0.1 0.2"), "point 1 has 2 values, expected 3");
  expectError(good.substr(0, good.rfind('\n', good.size() - 2) + 1), "truncated: 2 of 3 points");
  // Binary: one byte short, and a POINTS count far beyond the file (must not allocate).
  const std::string bin = binaryPcd(kPoints, kPoints.size());
  expectError(bin.substr(0, bin.size() - 1), "truncated: 3 points of 18 bytes need 54 bytes");
  expectError(binaryPcd(kPoints, 4000000000u), "truncated");
}

TEST(PcdReader, ReadsAFileAndNamesAMissingOne) {
  const std::string path = ::testing::TempDir() + "/pcd_reader_test.pcd";
  writePcd(path, kPoints);
  EXPECT_EQ(readPcd(path).points.size(), kPoints.size());
  EXPECT_THROW(readPcd(path + ".missing"), core::InputError);
}

TEST(Tum3, RoundTripKeepsFullPoses) {
  std::vector<StampedPose3> poses(2);
  poses[0].stamp = 1630577758.56949;
  poses[1].stamp = 1630577759.068947;
  poses[1].pose.linear() =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  poses[1].pose.translation() = Eigen::Vector3d(1.25, -3.5, 0.75);
  const std::vector<StampedPose3> back = parseTum3(formatTum3(poses), "t.tum");
  ASSERT_EQ(back.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(back[i].stamp, poses[i].stamp);
    EXPECT_TRUE(back[i].pose.isApprox(poses[i].pose, 1e-12));
  }
  EXPECT_THROW(parseTum3("0 1 2 3 0 0 0 0\n", "t.tum"), core::InputError);
  // The 2D reader keeps reading the same file as before (heading only).
  EXPECT_EQ(parseTum(formatTum3(poses), "t.tum").size(), 2u);
}

}  // namespace
}  // namespace sparse_nav::io
