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

#include "map_file_fixture.hpp"
#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/atomic_file.hpp"
#include "sparse_nav/io/crc32.hpp"
#include "sparse_nav/io/map_file.hpp"

namespace sparse_nav::io {
namespace {

using core::Pose2;
using core::RecordedScan;

using testing::fileWithGraph;
using testing::smallMap;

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
    if (f.map.points.size() > 1000) {
      EXPECT_GT(bytes.size(), 3u << 20);  // several chunks
    }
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
