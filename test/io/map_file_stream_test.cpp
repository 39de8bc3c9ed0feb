// The map file written as it is encoded (saveMapFile(path, MapFileView)): the same bytes as
// serializeMapFile, in several chunks for a large map; a refused scan found mid-file leaves the
// old file whole. And the streaming AtomicFileWriter under it.

#include <dirent.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/atomic_file.hpp"
#include "sparse_nav/io/crc32.hpp"
#include "sparse_nav/io/map_file.hpp"

namespace sparse_nav::io {
namespace {

using core::Pose2;
using core::RecordedScan;

/// A small valid map: two keyframes, three points, a 2 x 2 free grid.
core::MapSnapshot smallMap() {
  core::MapSnapshot m;
  m.keyframes.push_back({3, 10.0, Pose2(0.0, 0.0, 0.0)});
  m.keyframes.push_back({7, 11.0, Pose2(1.0, 0.5, 0.2)});
  for (int i = 0; i < 3; ++i) {
    core::MapSnapshot::Point p;
    p.x = p.local_x = 0.5 * i;
    p.y = p.local_y = 1.0;
    p.normal_y = -1.0f;
    p.keyframe = i == 2 ? 7 : 3;
    m.points.push_back(p);
  }
  m.free_width = m.free_height = 2;
  m.free_cells = {0, 1, 255, 3};
  return m;
}

/// Scans of both input kinds with awkward values (-0.0, subnormals, NaN ranges, no odometry).
MapFile fileWithGraph() {
  MapFile f;
  f.map = smallMap();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int k = 0; k < 4; ++k) {
    RecordedScan s;
    s.stamp = 100.0 + 0.1 * k;
    s.batch.pose = Pose2(u(rng), k == 1 ? -0.0 : u(rng), u(rng));
    s.batch.registered = k != 2;
    if (k != 3) s.batch.odometry = Pose2(u(rng), u(rng), std::numeric_limits<double>::denorm_min());
    s.batch.odometry_restart = k == 2;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) s.batch.information(r, c) = u(rng);
    for (int i = 0; i < 5 + k; ++i) {
      s.batch.points.emplace_back(u(rng), u(rng));
      s.batch.normals.emplace_back(i == 0 ? 0.0 : u(rng), u(rng));
    }
    if (k % 2 == 0) {
      core::LaserScan l;
      l.stamp = s.stamp;
      l.angle_min = -M_PI / 2;
      l.angle_increment = M_PI / 180;
      l.range_min = 0.1;
      l.range_max = 30.0;
      l.laser_in_base = Pose2(0.2, 0.0, 0.0);
      l.ranges = {1.0f, std::numeric_limits<float>::quiet_NaN(), 30.0f, -1.0f,
                  std::numeric_limits<float>::infinity()};
      s.scan = l;
    } else {
      for (int laser = 0; laser < k; ++laser) {
        core::SensorPoints sp;
        sp.sensor_origin = {0.1 * laser, -0.0};
        for (int i = 0; i < 4; ++i) sp.points.emplace_back(u(rng), u(rng));
        if (laser == 0) sp.no_return_ends.emplace_back(u(rng), u(rng));
        s.sensors.push_back(sp);
      }
    }
    f.scans.push_back(s);
  }
  f.loops.push_back({0, 3, Pose2(0.1, -0.2, 0.03)});
  f.robot_pose = Pose2(1.5, -2.5, 3.0);
  return f;
}

/// fileWithGraph with `points` map points and `copies` x its scans: larger than a chunk.
MapFile largeFile(int points, int copies) {
  MapFile f = fileWithGraph();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  for (int i = 0; i < points; ++i) {
    core::MapSnapshot::Point p;
    p.x = p.local_x = u(rng);
    p.y = p.local_y = u(rng);
    p.normal_x = static_cast<float>(u(rng));
    p.keyframe = 7;
    f.map.points.push_back(p);
  }
  const std::vector<RecordedScan> scans = f.scans;
  for (int c = 1; c < copies; ++c) f.scans.insert(f.scans.end(), scans.begin(), scans.end());
  return f;
}

struct TempDir {
  TempDir() {
    char t[] = "/tmp/map_file_stream_testXXXXXX";
    EXPECT_NE(mkdtemp(t), nullptr);
    path = t;
  }
  ~TempDir() {
    if (DIR* d = opendir(path.c_str())) {
      while (dirent* e = readdir(d))
        if (std::string(e->d_name) != "." && std::string(e->d_name) != "..")
          std::remove((path + "/" + e->d_name).c_str());
      closedir(d);
    }
    rmdir(path.c_str());
  }
  int entries() const {
    int n = 0;
    if (DIR* d = opendir(path.c_str())) {
      while (dirent* e = readdir(d)) {
        const std::string name = e->d_name;
        if (name != "." && name != "..") ++n;
      }
      closedir(d);
    }
    return n;
  }
  std::string path;
};

TEST(MapFileStream, Crc32ContinuesAcrossPieces) {
  const std::string s = "the map file is checksummed in chunks";
  for (std::size_t cut = 0; cut <= s.size(); ++cut)
    EXPECT_EQ(crc32(s.data() + cut, s.size() - cut, crc32(s.data(), cut)),
              crc32(s.data(), s.size()));
}

TEST(MapFileStream, StreamedFileEqualsTheSerializedBytes) {
  const TempDir dir;
  for (const MapFile& f : {fileWithGraph(), largeFile(60'000, 3000)}) {
    const std::string path = dir.path + "/m.snavmap";
    saveMapFile(path, viewOf(f));
    const std::string bytes = serializeMapFile(f);
    EXPECT_EQ(readFileBytes(path), bytes);
    EXPECT_EQ(loadMapFile(path).scans.size(), f.scans.size());
    if (f.map.points.size() > 1000) EXPECT_GT(bytes.size(), 3u << 20);  // several chunks
  }
}

TEST(MapFileStream, PosesComeFromTheView) {
  // The record's scans read in place, their poses given apart (the batch pass's corrections).
  const TempDir dir;
  MapFile f = fileWithGraph();
  MapFileView view = viewOf(f);
  view.pose_of = [](std::size_t k) { return Pose2(static_cast<double>(k), -1.0, 0.5); };
  const std::string path = dir.path + "/m.snavmap";
  saveMapFile(path, view);
  for (std::size_t k = 0; k < f.scans.size(); ++k)
    f.scans[k].batch.pose = Pose2(static_cast<double>(k), -1.0, 0.5);
  EXPECT_EQ(readFileBytes(path), serializeMapFile(f));
}

TEST(MapFileStream, ARefusedScanMidFileLeavesTheOldFile) {
  const TempDir dir;
  const std::string path = dir.path + "/m.snavmap";
  const MapFile good = fileWithGraph();
  saveMapFile(path, viewOf(good));
  MapFile bad = largeFile(60'000, 3000);
  bad.scans[bad.scans.size() - 2].batch.pose.x = std::nan("");  // past the first chunks
  try {
    saveMapFile(path, viewOf(bad));
    ADD_FAILURE() << "a non-finite pose was written";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite stamp or pose"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(readFileBytes(path), serializeMapFile(good));
  EXPECT_EQ(dir.entries(), 1);  // no temporary file left
  // A bad loop or robot pose is refused before anything is written.
  MapFile bad_loop = good;
  bad_loop.loops.push_back({2, 9, Pose2()});
  EXPECT_THROW(saveMapFile(path, viewOf(bad_loop)), std::invalid_argument);
  EXPECT_EQ(readFileBytes(path), serializeMapFile(good));
}

TEST(AtomicFileWriter, WritesPiecesOrNothing) {
  const TempDir dir;
  const std::string path = dir.path + "/f.bin";
  std::string expected;
  {
    AtomicFileWriter w(path);
    for (int k = 0; k < 300; ++k) {
      const std::string piece(static_cast<std::size_t>(k * 97 + 1),
                              static_cast<char>('a' + k % 26));
      w.write(piece);
      expected += piece;
    }
    const std::string big(3u << 20, 'z');  // a piece larger than the buffer
    w.write(big);
    expected += big;
    w.commit();
    EXPECT_THROW(w.write("x"), std::logic_error);
  }
  EXPECT_EQ(readFileBytes(path), expected);
  {
    AtomicFileWriter w(path);
    w.write(std::string(5u << 20, 'q'));
  }  // not committed: the old content stays, no temporary file
  EXPECT_EQ(readFileBytes(path), expected);
  EXPECT_EQ(dir.entries(), 1);
}

TEST(AtomicFileWriter, AFullDiskFailsAndKeepsTheOldFile) {
  const TempDir dir;
  const std::string path = dir.path + "/f.bin";
  writeFileAtomically(path, "old");
  setFullDiskForTesting(dir.path, 1000);
  {
    AtomicFileWriter w(path);
    w.write(std::string(999, 'a'));
    EXPECT_THROW(
        {
          w.write(std::string(2u << 20, 'b'));
          w.commit();
        },
        core::InputError);
  }
  setFullDiskForTesting("");
  EXPECT_EQ(readFileBytes(path), "old");
  EXPECT_EQ(dir.entries(), 1);
}

}  // namespace
}  // namespace sparse_nav::io
