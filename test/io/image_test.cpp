#include "sparse_nav/io/image.hpp"

#include <gtest/gtest.h>
#include <png.h>
#include <stdlib.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/atomic_file.hpp"
#include "sparse_nav/io/map_server_map.hpp"

#ifndef SPARSE_NAV_SOURCE_DIR
#define SPARSE_NAV_SOURCE_DIR "."
#endif

namespace sparse_nav::io {
namespace {

namespace fs = std::filesystem;
using core::InputError;

constexpr Rgb kRed{255, 0, 0};
constexpr Rgb kWhite{255, 255, 255};

bool operator==(Rgb a, Rgb b) { return a.r == b.r && a.g == b.g && a.b == b.b; }

int countColor(const RgbImage& im, Rgb c) {
  int n = 0;
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x) n += im.get(x, y) == c;
  }
  return n;
}

class TempDir {
 public:
  TempDir() {
    char t[] = "/tmp/sparse_nav_image_test_XXXXXX";
    path_ = mkdtemp(t);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

void writeText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

TEST(RgbImage, SetAndGetAreClipped) {
  RgbImage im(4, 3, kWhite);
  ASSERT_EQ(im.rgb.size(), 36U);
  EXPECT_TRUE(im.get(0, 0) == kWhite);
  im.set(3, 2, kRed);
  EXPECT_TRUE(im.get(3, 2) == kRed);
  EXPECT_EQ(im.rgb[3 * (2 * 4 + 3)], 255);
  EXPECT_EQ(im.rgb[3 * (2 * 4 + 3) + 1], 0);
  im.set(-1, 0, kRed);
  im.set(4, 0, kRed);
  im.set(0, 3, kRed);
  im.set(0, -100000, kRed);
  EXPECT_EQ(countColor(im, kRed), 1);
  EXPECT_TRUE(im.get(10, 10) == Rgb{});
  EXPECT_THROW(RgbImage(-1, 2), std::invalid_argument);
}

TEST(RgbImage, LinesIncludeBothEndsAndClip) {
  RgbImage im(10, 10, kWhite);
  im.line(1, 1, 8, 1, kRed);
  EXPECT_EQ(countColor(im, kRed), 8);
  im = RgbImage(10, 10, kWhite);
  im.line(0, 0, 9, 9, kRed);
  EXPECT_EQ(countColor(im, kRed), 10);
  EXPECT_TRUE(im.get(9, 9) == kRed);
  im = RgbImage(10, 10, kWhite);
  im.line(5, 5, 5, 5, kRed);
  EXPECT_EQ(countColor(im, kRed), 1);

  // Far-off endpoints: clipped first, so this is fast and draws only the visible part.
  im = RgbImage(10, 10, kWhite);
  const auto start = std::chrono::steady_clock::now();
  im.line(-2'000'000'000, 4, 2'000'000'000, 4, kRed);
  im.line(-1'000'000'000, -1'000'000'000, 1'000'000'000, 1'000'000'000, kRed);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(100));
  EXPECT_EQ(countColor(im, kRed), 19);  // row 4 plus the diagonal, sharing (4, 4)
  im = RgbImage(10, 10, kWhite);
  im.line(-5, -5, -1, 20, kRed);  // entirely outside
  EXPECT_EQ(countColor(im, kRed), 0);
}

TEST(RgbImage, DiscsAreFilledAndClipped) {
  RgbImage im(20, 20, kWhite);
  im.disc(10, 10, 0, kRed);
  EXPECT_EQ(countColor(im, kRed), 1);
  im = RgbImage(20, 20, kWhite);
  im.disc(10, 10, 2, kRed);
  EXPECT_EQ(countColor(im, kRed), 13);
  im = RgbImage(20, 20, kWhite);
  im.disc(0, 0, 2, kRed);  // a quarter plus the axes inside
  EXPECT_EQ(countColor(im, kRed), 6);
  im.disc(1'000'000, 5, 3, kRed);
  im.disc(5, 5, -1, kRed);
  EXPECT_EQ(countColor(im, kRed), 6);
}

TEST(Png, EncodesPixelsExactly) {
  RgbImage im(5, 3, Rgb{10, 20, 30});
  im.set(0, 0, kRed);
  im.set(4, 2, Rgb{1, 2, 3});
  const std::string png = encodePng(im);
  ASSERT_GT(png.size(), 8U);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));

  png_image decoded{};
  decoded.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_memory(&decoded, png.data(), png.size()));
  EXPECT_EQ(decoded.width, 5U);
  EXPECT_EQ(decoded.height, 3U);
  decoded.format = PNG_FORMAT_RGB;
  std::vector<std::uint8_t> pixels(PNG_IMAGE_SIZE(decoded));
  ASSERT_TRUE(png_image_finish_read(&decoded, nullptr, pixels.data(), 0, nullptr));
  EXPECT_EQ(pixels, im.rgb);
}

TEST(Png, RefusesEmptyOrInconsistentImages) {
  EXPECT_THROW(encodePng(RgbImage()), std::invalid_argument);
  RgbImage im(2, 2);
  im.rgb.pop_back();
  EXPECT_THROW(encodePng(im), std::invalid_argument);
}

TEST(Png, WritesAtomicallyAndReportsBadPaths) {
  TempDir dir;
  RgbImage im(3, 3, kRed);
  writePng(dir / "a.png", im);
  EXPECT_EQ(readFileBytes(dir / "a.png"), encodePng(im));
  try {
    writePng(dir / "missing/a.png", im);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing/a.png"), std::string::npos) << e.what();
  }
}

// --- map_server format ---

TEST(MapServer, WritesMapSaverFiles) {
  TempDir dir;
  // 3 x 2 grid, row 0 = lowest y.
  const std::vector<std::int8_t> occ = {0, 100, -1, 25, 65, 50};
  writeMapServerMap(dir / "m.pgm", dir / "m.yaml", occ, 3, 2, 0.05, -1.5, 2.25);
  const std::string pgm = readFileBytes(dir / "m.pgm");
  const std::string header_end = "\n3 2\n255\n";
  ASSERT_EQ(pgm.substr(0, 3), "P5\n");
  const auto pixels_at = pgm.find(header_end);
  ASSERT_NE(pixels_at, std::string::npos);
  // Image row 0 is the top: grid row 1 (25 free, 65 occupied, 50 unknown), then grid row 0.
  EXPECT_EQ(pgm.substr(pixels_at + header_end.size()), std::string("\xfe\x00\xcd\xfe\x00\xcd", 6));
  EXPECT_EQ(readFileBytes(dir / "m.yaml"),
            "image: m.pgm\nresolution: 0.05\norigin: [-1.5, 2.25, 0.0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n");
}

TEST(MapServer, RoundTripsTrinaryGrids) {
  TempDir dir;
  const int w = 17, h = 11;
  std::vector<std::int8_t> occ(w * h);
  for (int i = 0; i < w * h; ++i)
    occ[i] = static_cast<std::int8_t>(i % 3 == 0 ? -1 : i % 3 == 1 ? 0 : 100);
  writeMapServerMap(dir / "g.pgm", dir / "g.yaml", occ, w, h, 0.1, 3.0, -4.0);
  const MapServerMap m = readMapServerMap(dir / "g.yaml");
  EXPECT_EQ(m.width, w);
  EXPECT_EQ(m.height, h);
  EXPECT_EQ(m.resolution, 0.1);
  EXPECT_EQ(m.origin_x, 3.0);
  EXPECT_EQ(m.origin_y, -4.0);
  EXPECT_EQ(m.origin_yaw, 0.0);
  EXPECT_EQ(m.occupancy, occ);
  EXPECT_EQ(m.at(1, 0), 0);
  EXPECT_EQ(m.image_path, dir / "g.pgm");
}

TEST(MapServer, ImageInAnotherDirectoryIsReferencedAbsolutely) {
  TempDir dir;
  fs::create_directory(dir / "img");
  writeMapServerMap(dir / "img/g.pgm", dir / "g.yaml", {0, 100}, 2, 1, 1.0, 0.0, 0.0);
  EXPECT_NE(readFileBytes(dir / "g.yaml").find("image: " + (dir / "img/g.pgm")), std::string::npos);
  EXPECT_EQ(readMapServerMap(dir / "g.yaml").occupancy, (std::vector<std::int8_t>{0, 100}));
}

TEST(MapServer, WriterRefusesInconsistentArguments) {
  TempDir dir;
  EXPECT_THROW(writeMapServerMap(dir / "a.pgm", dir / "a.yaml", {0, 0, 0}, 2, 2, 0.1, 0, 0),
               std::invalid_argument);
  EXPECT_THROW(writeMapServerMap(dir / "a.pgm", dir / "a.yaml", {0}, 1, 1, 0.0, 0, 0),
               std::invalid_argument);
  EXPECT_THROW(writeMapServerMap(dir / "a.pgm", dir / "a.yaml", {101}, 1, 1, 0.1, 0, 0),
               std::invalid_argument);
  EXPECT_THROW(writeMapServerMap(dir / "x/a.pgm", dir / "x/a.yaml", {0}, 1, 1, 0.1, 0, 0),
               InputError);
}

TEST(MapServer, ReadsP2NegateScaleAndSixteenBit) {
  TempDir dir;
  // P2, 3 x 1, maxval 100 with a comment: 100 -> free, 0 -> occupied, 80 -> p = 0.2: unknown.
  writeText(dir / "a.pgm", "P2\n# c\n3 1\n100\n100 0\n80\n");
  writeText(dir / "a.yaml",
            "# map\nimage: \"a.pgm\"\nresolution: 0.5 # m\norigin: [1, 2, 0.5]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\nextra_key: ignored\n");
  MapServerMap m = readMapServerMap(dir / "a.yaml");
  EXPECT_EQ(m.occupancy, (std::vector<std::int8_t>{0, 100, -1}));
  EXPECT_EQ(m.origin_yaw, 0.5);
  EXPECT_EQ(m.mode, "trinary");

  writeText(dir / "b.yaml",
            "image: a.pgm\nresolution: 0.5\norigin: [1, 2, 0]\nnegate: 1\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  // negate: 80/100 -> 204 -> 51, p = 0.8: occupied.
  EXPECT_EQ(readMapServerMap(dir / "b.yaml").occupancy, (std::vector<std::int8_t>{100, 0, 100}));

  // scale: p = 0.4 -> 1 + 98 * (0.4 - 0.2) / (0.6 - 0.2) = 50.
  writeText(dir / "s.pgm", std::string("P5 1 1 255\n") + static_cast<char>(153));
  writeText(dir / "s.yaml",
            "image: s.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\n"
            "occupied_thresh: 0.6\nfree_thresh: 0.2\nmode: scale\n");
  EXPECT_EQ(readMapServerMap(dir / "s.yaml").occupancy, (std::vector<std::int8_t>{50}));

  // 16-bit P5 (big-endian samples), 2 rows to check the flip: top row occupied.
  writeText(dir / "w.pgm", std::string("P5\n1 2\n65535\n\x00\x00\xff\xff", 18));
  writeText(dir / "w.yaml",
            "image: w.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  EXPECT_EQ(readMapServerMap(dir / "w.yaml").occupancy, (std::vector<std::int8_t>{0, 100}));
}

std::string readError(const std::string& yaml) {
  try {
    readMapServerMap(yaml);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(MapServer, ReportsMissingAndCorruptFiles) {
  TempDir dir;
  const std::string good_keys =
      "resolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  EXPECT_NE(readError(dir / "none.yaml").find("none.yaml"), std::string::npos);

  writeText(dir / "a.yaml", good_keys);
  EXPECT_NE(readError(dir / "a.yaml").find("missing key 'image'"), std::string::npos);

  writeText(dir / "b.yaml", "image: nothere.pgm\n" + good_keys);
  EXPECT_NE(readError(dir / "b.yaml").find("nothere.pgm"), std::string::npos);

  writeText(dir / "c.yaml",
            "image: c.pgm\nresolution: fast\norigin: [0, 0, 0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  EXPECT_NE(readError(dir / "c.yaml").find("'resolution' is not a finite number"),
            std::string::npos);

  writeText(dir / "d.yaml",
            "image: d.pgm\nresolution: 0.1\norigin: [0, 0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  EXPECT_NE(readError(dir / "d.yaml").find("3 entries"), std::string::npos);

  writeText(dir / "e.pgm", "P5\n4 4\n255\nab");
  writeText(dir / "e.yaml", "image: e.pgm\n" + good_keys);
  EXPECT_NE(readError(dir / "e.yaml").find("truncated pixel data"), std::string::npos);

  writeText(dir / "f.pgm", "\x89PNG\r\n");
  writeText(dir / "f.yaml", "image: f.pgm\n" + good_keys);
  EXPECT_NE(readError(dir / "f.yaml").find("not a PGM"), std::string::npos);

  writeText(dir / "g.pgm", "P5\n100000 100000\n255\n");
  writeText(dir / "g.yaml", "image: g.pgm\n" + good_keys);
  EXPECT_NE(readError(dir / "g.yaml").find("absurd"), std::string::npos);

  writeText(dir / "h.yaml", "image: e.pgm\njust words\n" + good_keys);
  EXPECT_NE(readError(dir / "h.yaml").find("line 2"), std::string::npos);

  writeText(dir / "i.yaml",
            "image: e.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
            "occupied_thresh: 0.1\nfree_thresh: 0.5\n");
  EXPECT_NE(readError(dir / "i.yaml").find("thresholds"), std::string::npos);
}

TEST(MapServer, ReadsTheSharedMaps) {
  const fs::path maps = fs::path(SPARSE_NAV_SOURCE_DIR) / ".." / "shared" / "maps";
  struct Expected {
    const char* name;
    int size;
    double resolution, origin;
  };
  const Expected expected[] = {{"cave.yaml", 500, 0.032, -8.0},
                               {"maze.yaml", 760, 0.05, -19.0},
                               {"warehouse008.yaml", 300, 0.066667, -10.0}};
  int found = 0;
  for (const auto& e : expected) {
    const fs::path yaml = maps / e.name;
    if (!fs::exists(yaml)) continue;
    ++found;
    const MapServerMap m = readMapServerMap(yaml.string());
    EXPECT_EQ(m.width, e.size) << e.name;
    EXPECT_EQ(m.height, e.size) << e.name;
    EXPECT_DOUBLE_EQ(m.resolution, e.resolution) << e.name;
    EXPECT_DOUBLE_EQ(m.origin_x, e.origin) << e.name;
    EXPECT_DOUBLE_EQ(m.origin_y, e.origin) << e.name;
    std::size_t free = 0, occupied = 0, other = 0;
    for (const auto v : m.occupancy) {
      free += v == 0;
      occupied += v == 100;
      other += v != 0 && v != 100 && v != -1;
    }
    EXPECT_GT(free, m.occupancy.size() / 10) << e.name;
    EXPECT_GT(occupied, 100U) << e.name;
    EXPECT_EQ(other, 0U) << e.name;
  }
  if (found == 0) GTEST_SKIP() << "no maps in " << maps;
}

}  // namespace
}  // namespace sparse_nav::io
