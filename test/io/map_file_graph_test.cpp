// The map file's graph section (version 2): the record of scans, loops and the robot's pose
// round-trip bit for bit; corrupt or truncated sections are refused with a reason; a version 1
// file (the committed fixture, written before the section existed) still loads.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "map_file_fixture.hpp"
#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/atomic_file.hpp"
#include "sparse_nav/io/crc32.hpp"
#include "sparse_nav/io/map_file.hpp"

namespace sparse_nav::io {
namespace {

using core::InputError;
using core::Pose2;

const std::string kFixture = std::string(SPARSE_NAV_SOURCE_DIR) + "/test/data/map_v1_flat.snavmap";

using testing::fileWithGraph;
using testing::smallMap;

/// The graph section's size when empty (map_file.hpp): a map alone ends with it.
constexpr std::size_t kEmptyGraph = 1 + 24 + 8 + 8;

std::string errorOf(const std::string& bytes) {
  try {
    deserializeMapFile(bytes, "test.map");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string withCrc(std::string b) {
  const std::uint32_t crc = crc32(b.data(), b.size() - 4);
  for (int i = 0; i < 4; ++i) b[b.size() - 4 + i] = static_cast<char>(crc >> (8 * i));
  return b;
}

TEST(MapFileGraph, RoundTripsBitForBit) {
  const MapFile f = fileWithGraph();
  const std::string bytes = serializeMapFile(f);
  const MapFile g = deserializeMapFile(bytes, "test.map");
  EXPECT_EQ(g.version, kMapFileVersion);
  EXPECT_EQ(serializeMapFile(g), bytes);  // every value bit for bit, NaN ranges included
  ASSERT_EQ(g.scans.size(), 4u);
  ASSERT_TRUE(g.robot_pose);
  EXPECT_EQ(g.robot_pose->yaw, 3.0);
  EXPECT_TRUE(g.scans[0].scan && g.scans[2].scan);
  EXPECT_FALSE(g.scans[1].scan);
  EXPECT_EQ(g.scans[3].sensors.size(), 3u);
  EXPECT_EQ(g.scans[1].sensors[0].no_return_ends.size(), 1u);
  EXPECT_FALSE(g.scans[2].batch.registered);
  EXPECT_TRUE(g.scans[2].batch.odometry_restart);
  EXPECT_FALSE(g.scans[3].batch.odometry);
  EXPECT_TRUE(std::signbit(g.scans[1].batch.pose.y));
  EXPECT_TRUE(std::isnan(g.scans[0].scan->ranges[1]));
  EXPECT_EQ(g.scans[0].scan->stamp, g.scans[0].stamp);
  EXPECT_EQ(g.scans[2].batch.information, f.scans[2].batch.information);
  ASSERT_EQ(g.loops.size(), 1u);
  EXPECT_EQ(g.loops[0].to, 3);
  // The map alone, as the old API reads it.
  EXPECT_EQ(deserializeMap(bytes, "test.map").points.size(), 3u);
}

TEST(MapFileGraph, AMapWithoutGraphIsVersion2WithAnEmptySection) {
  const std::string bytes = serializeMap(smallMap());
  const MapFile g = deserializeMapFile(bytes, "test.map");
  EXPECT_EQ(g.version, 2u);
  EXPECT_TRUE(g.scans.empty());
  EXPECT_TRUE(g.loops.empty());
  EXPECT_FALSE(g.robot_pose);
}

TEST(MapFileGraph, TheVersion1FixtureStillLoads) {
  const MapFile old = loadMapFile(kFixture);
  EXPECT_EQ(old.version, 1u);
  EXPECT_EQ(old.map.points.size(), 260u);
  EXPECT_GT(old.map.keyframes.size(), 0u);
  EXPECT_EQ(old.map.free_cells.size(), std::size_t{old.map.free_width} * old.map.free_height);
  EXPECT_TRUE(old.scans.empty());
  EXPECT_FALSE(old.robot_pose);
  // Saved again it is a version 2 file with the same map.
  const std::string again = serializeMapFile(old);
  const MapFile g = deserializeMapFile(again, "again");
  EXPECT_EQ(g.version, 2u);
  EXPECT_EQ(serializeMap(g.map), serializeMap(old.map));
  EXPECT_EQ(serializeMapFile(g), again);
  // The first 8 + 4 bytes say version 1; its length is that of the version 1 layout.
  const std::string raw = readFileBytes(kFixture);
  EXPECT_EQ(raw.size(), 76 + 36 * old.map.keyframes.size() + 44 * old.map.points.size() +
                            old.map.free_cells.size() + 4);
}

TEST(MapFileGraph, RefusesTruncationAtEveryLength) {
  const std::string bytes = serializeMapFile(fileWithGraph());
  for (std::size_t len = 0; len < bytes.size(); ++len) {
    const std::string msg = errorOf(bytes.substr(0, len));
    EXPECT_NE(msg.find("test.map"), std::string::npos) << "length " << len;
    EXPECT_FALSE(msg.empty()) << "length " << len;
  }
  // Cut inside the graph section with the checksum recomputed: named as truncated.
  const std::size_t graph_at = serializeMap(smallMap()).size() - 4 - kEmptyGraph;
  for (std::size_t len = graph_at + 5; len < bytes.size(); len += 37) {
    const std::string msg = errorOf(withCrc(bytes.substr(0, len) + std::string(4, '\0')));
    EXPECT_FALSE(msg.empty()) << "length " << len;
  }
}

TEST(MapFileGraph, RefusesCorruptContentWithAReason) {
  const MapFile f = fileWithGraph();
  const std::string bytes = serializeMapFile(f);
  const std::size_t graph_at = serializeMap(smallMap()).size() - 4 - kEmptyGraph;
  // A flipped byte anywhere in the section: the checksum.
  std::string b = bytes;
  b[graph_at + 40] ^= 0x10;
  EXPECT_NE(errorOf(b).find("CRC mismatch"), std::string::npos);
  // Behind a recomputed checksum, the content checks.
  b = bytes;
  b[graph_at] = 2;  // robot pose flag
  EXPECT_NE(errorOf(withCrc(b)).find("robot pose flag 2"), std::string::npos);
  b = bytes;
  const std::size_t first_flags = graph_at + 1 + 24 + 8 + 8;
  b[first_flags] = static_cast<char>(0x30);
  EXPECT_NE(errorOf(withCrc(b)).find("unknown bits"), std::string::npos);
  b = bytes;
  for (int i = 0; i < 8; ++i) b[graph_at + 1 + 24 + i] = static_cast<char>(0xff);  // scan count
  EXPECT_NE(errorOf(withCrc(b)).find("truncated or corrupt"), std::string::npos);
  // The loop's "to" (the last 24 + 4 bytes before the checksum start with it).
  b = bytes;
  b[bytes.size() - 4 - 24 - 4] = 9;
  EXPECT_NE(errorOf(withCrc(b)).find("loop 0 -> 9"), std::string::npos);
  // A non-finite value: the recorded scan is named.
  MapFile bad = f;
  bad.scans[1].batch.points[2].x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(serializeMapFile(bad), std::invalid_argument);
  bad = f;
  bad.loops[0].from = 3;
  EXPECT_THROW(serializeMapFile(bad), std::invalid_argument);
  bad = f;
  bad.scans[0].batch.normals.pop_back();
  EXPECT_THROW(serializeMapFile(bad), std::invalid_argument);
}

TEST(MapFileGraph, SavesAtomically) {
  char dir_template[] = "/tmp/map_file_graph_testXXXXXX";
  ASSERT_NE(mkdtemp(dir_template), nullptr);
  const std::string path = std::string(dir_template) + "/m.snavmap";
  saveMapFile(path, fileWithGraph());
  const MapFile g = loadMapFile(path);
  EXPECT_EQ(g.scans.size(), 4u);
  // A refused file is never written: the old one stays whole.
  MapFile bad = fileWithGraph();
  bad.robot_pose = Pose2(std::nan(""), 0.0, 0.0);
  EXPECT_THROW(saveMapFile(path, bad), std::invalid_argument);
  EXPECT_EQ(loadMapFile(path).scans.size(), 4u);
  std::remove(path.c_str());
  rmdir(dir_template);
}

}  // namespace
}  // namespace sparse_nav::io
