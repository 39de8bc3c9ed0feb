#include "sparse_nav/io/map_file.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/crc32.hpp"

namespace sparse_nav::io {
namespace {

using core::InputError;
using core::MapSnapshot;

std::uint64_t bitsOf(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof(b));
  return b;
}
std::uint32_t bitsOf(float v) {
  std::uint32_t b;
  std::memcpy(&b, &v, sizeof(b));
  return b;
}

/// A snapshot with awkward values: non-contiguous ids, -0.0, subnormals, huge magnitudes.
MapSnapshot randomSnapshot(std::uint32_t seed, int keyframes, int points, int w, int h) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coord(-1e3, 1e3);
  MapSnapshot s;
  s.eps_d = 0.2 + 1e-3 * (seed % 7);
  s.free_resolution = 0.05;
  s.free_origin_x = coord(rng);
  s.free_origin_y = -0.0;
  for (int i = 0; i < keyframes; ++i) {
    MapSnapshot::Keyframe kf;
    kf.id = static_cast<std::uint32_t>(3 * i + 1 + (rng() % 3 == 0 ? 1000 : 0) * i);
    kf.stamp = 1.2e9 + 0.1 * i + coord(rng) * 1e-9;
    kf.pose =
        core::Pose2(coord(rng), coord(rng), std::uniform_real_distribution<>(-M_PI, M_PI)(rng));
    s.keyframes.push_back(kf);
  }
  for (int i = 0; i < points; ++i) {
    MapSnapshot::Point p;
    p.x = coord(rng);
    p.y = i == 0 ? std::numeric_limits<double>::denorm_min() : coord(rng);
    p.local_x = i == 1 ? -0.0 : coord(rng);
    p.local_y = i == 2 ? 1e300 : coord(rng);
    p.normal_x = static_cast<float>(std::cos(coord(rng)));
    p.normal_y = i == 3 ? -0.0f : static_cast<float>(std::sin(coord(rng)));
    p.keyframe = s.keyframes[rng() % s.keyframes.size()].id;
    s.points.push_back(p);
  }
  s.free_width = static_cast<std::uint32_t>(w);
  s.free_height = static_cast<std::uint32_t>(h);
  for (int i = 0; i < w * h; ++i) s.free_cells.push_back(static_cast<std::uint8_t>(rng()));
  return s;
}

void expectBitIdentical(const MapSnapshot& a, const MapSnapshot& b) {
  EXPECT_EQ(bitsOf(a.eps_d), bitsOf(b.eps_d));
  EXPECT_EQ(bitsOf(a.free_resolution), bitsOf(b.free_resolution));
  EXPECT_EQ(bitsOf(a.free_origin_x), bitsOf(b.free_origin_x));
  EXPECT_EQ(bitsOf(a.free_origin_y), bitsOf(b.free_origin_y));
  EXPECT_EQ(a.free_width, b.free_width);
  EXPECT_EQ(a.free_height, b.free_height);
  EXPECT_EQ(a.free_cells, b.free_cells);
  ASSERT_EQ(a.keyframes.size(), b.keyframes.size());
  for (std::size_t i = 0; i < a.keyframes.size(); ++i) {
    EXPECT_EQ(a.keyframes[i].id, b.keyframes[i].id);
    EXPECT_EQ(bitsOf(a.keyframes[i].stamp), bitsOf(b.keyframes[i].stamp));
    EXPECT_EQ(bitsOf(a.keyframes[i].pose.x), bitsOf(b.keyframes[i].pose.x));
    EXPECT_EQ(bitsOf(a.keyframes[i].pose.y), bitsOf(b.keyframes[i].pose.y));
    EXPECT_EQ(bitsOf(a.keyframes[i].pose.yaw), bitsOf(b.keyframes[i].pose.yaw));
  }
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    const auto &p = a.points[i], &q = b.points[i];
    EXPECT_EQ(bitsOf(p.x), bitsOf(q.x));
    EXPECT_EQ(bitsOf(p.y), bitsOf(q.y));
    EXPECT_EQ(bitsOf(p.local_x), bitsOf(q.local_x));
    EXPECT_EQ(bitsOf(p.local_y), bitsOf(q.local_y));
    EXPECT_EQ(bitsOf(p.normal_x), bitsOf(q.normal_x));
    EXPECT_EQ(bitsOf(p.normal_y), bitsOf(q.normal_y));
    EXPECT_EQ(p.keyframe, q.keyframe);
  }
}

// Byte offsets of the layout (map_file.hpp; the same in versions 1 and 2 up to the free cells).
constexpr std::size_t kVersionAt = 8, kEpsAt = 12, kResAt = 20, kOriginXAt = 28, kWidthAt = 44,
                      kHeightAt = 48, kKeyframeCountAt = 52, kPointCountAt = 60, kCellCountAt = 68,
                      kHeader = 76, kKeyframe = 36, kPoint = 44;
// Version 2's graph section when it is empty: robot-pose flag and pose, scan and loop counts.
constexpr std::size_t kEmptyGraph = 1 + 24 + 8 + 8;

void putU32(std::string& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<char>(v >> (8 * i));
}
void putU64(std::string& b, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b[at + i] = static_cast<char>(v >> (8 * i));
}
void putF64(std::string& b, std::size_t at, double v) { putU64(b, at, bitsOf(v)); }

/// Recomputes the trailing CRC, so a test reaches the check behind it.
std::string withCrc(std::string b) {
  putU32(b, b.size() - 4, crc32(b.data(), b.size() - 4));
  return b;
}

/// The InputError message of deserializing `bytes` ("" if it was accepted).
std::string errorOf(const std::string& bytes) {
  try {
    deserializeMap(bytes, "test.map");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_REFUSED(bytes, reason)                          \
  do {                                                         \
    const std::string msg = errorOf(bytes);                    \
    EXPECT_NE(msg.find("test.map"), std::string::npos) << msg; \
    EXPECT_NE(msg.find(reason), std::string::npos) << msg;     \
  } while (0)

class MapFileTest : public ::testing::Test {
 protected:
  MapSnapshot snap_ = randomSnapshot(42, 5, 40, 7, 5);
  std::string bytes_ = serializeMap(snap_);
  // Offsets of the first point and the first free cell.
  std::size_t points_at_ = kHeader + kKeyframe * 5;
  std::size_t cells_at_ = points_at_ + kPoint * 40;
};

TEST(Crc32, MatchesStandardCheckValueAndZlib) {
  EXPECT_EQ(crc32("123456789", 9), 0xCBF43926U);
  EXPECT_EQ(crc32("", 0), 0U);
  std::string data(1000, '\0');
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<char>(i * 7 + 3);
  const auto expected = ::crc32(0L, reinterpret_cast<const Bytef*>(data.data()), data.size());
  EXPECT_EQ(crc32(data.data(), data.size()), expected);
  EXPECT_EQ(crc32(data.data() + 10, 990, crc32(data.data(), 10)), expected);  // chaining
}

TEST_F(MapFileTest, RoundTripIsBitExact) {
  const MapSnapshot back = deserializeMap(bytes_, "test.map");
  expectBitIdentical(snap_, back);
  EXPECT_EQ(serializeMap(back), bytes_);
}

TEST_F(MapFileTest, LayoutIsAsDocumented) {
  ASSERT_EQ(bytes_.size(), kHeader + 5 * kKeyframe + 40 * kPoint + 35 + kEmptyGraph + 4);
  EXPECT_EQ(0, std::memcmp(bytes_.data(), "SNAVMAP\0", 8));
  EXPECT_EQ(bytes_.substr(kVersionAt, 4), std::string("\x02\x00\x00\x00", 4));
  EXPECT_EQ(static_cast<unsigned char>(bytes_[kWidthAt]), 7);
  EXPECT_EQ(static_cast<unsigned char>(bytes_[kHeightAt]), 5);
  EXPECT_EQ(static_cast<unsigned char>(bytes_[kKeyframeCountAt]), 5);
  EXPECT_EQ(static_cast<unsigned char>(bytes_[kPointCountAt]), 40);
  EXPECT_EQ(static_cast<unsigned char>(bytes_[kCellCountAt]), 35);
  // Little-endian IEEE bits of eps_d.
  std::uint64_t eps = 0;
  for (int i = 0; i < 8; ++i)
    eps |= std::uint64_t{static_cast<unsigned char>(bytes_[kEpsAt + i])} << (8 * i);
  EXPECT_EQ(eps, bitsOf(snap_.eps_d));
  // The CRC is zlib's CRC-32 of everything before it.
  const auto crc = ::crc32(0L, reinterpret_cast<const Bytef*>(bytes_.data()), bytes_.size() - 4);
  EXPECT_EQ(bytes_.substr(bytes_.size() - 4), withCrc(bytes_).substr(bytes_.size() - 4));
  std::string expected(4, '\0');
  putU32(expected, 0, static_cast<std::uint32_t>(crc));
  EXPECT_EQ(bytes_.substr(bytes_.size() - 4), expected);
}

TEST(MapFile, EmptyMapRoundTrips) {
  MapSnapshot empty;
  const std::string bytes = serializeMap(empty);
  EXPECT_EQ(bytes.size(), kHeader + kEmptyGraph + 4);
  expectBitIdentical(empty, deserializeMap(bytes, "empty"));
}

TEST(MapFile, SeveralSeedsRoundTrip) {
  for (std::uint32_t seed = 0; seed < 20; ++seed) {
    const MapSnapshot s =
        randomSnapshot(seed, 1 + seed % 4, static_cast<int>(seed * 3), seed % 5, seed % 3);
    const std::string bytes = serializeMap(s);
    EXPECT_EQ(serializeMap(deserializeMap(bytes, "seed")), bytes) << seed;
  }
}

TEST_F(MapFileTest, RefusesBadMagic) {
  std::string b = bytes_;
  b[0] = 'X';
  EXPECT_REFUSED(b, "bad magic");
  EXPECT_REFUSED(std::string("P5\n10 10\n255\n"), "bad magic");
  EXPECT_REFUSED(std::string("SNAVMAX\0", 8) + bytes_.substr(8), "bad magic");
}

TEST_F(MapFileTest, RefusesUnsupportedVersion) {
  std::string b = bytes_;
  putU32(b, kVersionAt, 3);
  EXPECT_REFUSED(withCrc(b), "unsupported format version 3");
  putU32(b, kVersionAt, 0);
  EXPECT_REFUSED(withCrc(b), "unsupported format version 0");
}

TEST_F(MapFileTest, RefusesTruncationAtEveryLength) {
  for (std::size_t len = 0; len < bytes_.size(); ++len) {
    const std::string msg = errorOf(bytes_.substr(0, len));
    EXPECT_NE(msg.find("truncated"), std::string::npos) << "length " << len << ": " << msg;
  }
}

TEST_F(MapFileTest, RefusesTrailingBytes) {
  EXPECT_REFUSED(bytes_ + "x", "1 unexpected trailing bytes");
  EXPECT_REFUSED(bytes_ + bytes_, "trailing bytes");
}

TEST_F(MapFileTest, RefusesCrcMismatch) {
  std::string b = bytes_;
  b[cells_at_] = static_cast<char>(b[cells_at_] ^ 0x01);
  EXPECT_REFUSED(b, "CRC mismatch");
  b = bytes_;
  b.back() = static_cast<char>(b.back() ^ 0x80);
  EXPECT_REFUSED(b, "CRC mismatch");
}

TEST_F(MapFileTest, RefusesCountsThatDoNotFitBeforeAllocating) {
  // Counts of 2^32 and 2^63 must be refused from the size check, not by a failed allocation
  // (under ASan an attempted multi-GB allocation would abort the test).
  for (const std::uint64_t huge :
       {std::uint64_t{1} << 32, std::uint64_t{1} << 63, ~std::uint64_t{0}}) {
    std::string b = bytes_;
    putU64(b, kKeyframeCountAt, huge);
    EXPECT_REFUSED(withCrc(b), "keyframes");
    b = bytes_;
    putU64(b, kPointCountAt, huge);
    EXPECT_REFUSED(withCrc(b), "points");
  }
  std::string b = bytes_;
  putU64(b, kPointCountAt, 41);  // one more than present
  EXPECT_REFUSED(withCrc(b), "remain before the checksum");
}

TEST_F(MapFileTest, RefusesCellCountNotWidthTimesHeight) {
  std::string b = bytes_;
  putU64(b, kCellCountAt, 34);
  EXPECT_REFUSED(withCrc(b), "free-cell count 34 != width*height");
  b = bytes_;
  putU32(b, kWidthAt, 8);
  EXPECT_REFUSED(withCrc(b), "!= width*height");
}

TEST_F(MapFileTest, RefusesAbsurdGrid) {
  std::string b = bytes_;
  putU32(b, kWidthAt, 20000);
  putU32(b, kHeightAt, 20000);
  putU64(b, kCellCountAt, 400'000'000);
  EXPECT_REFUSED(withCrc(b), "absurdly large");
  putU32(b, kWidthAt, 0xFFFFFFFFU);
  putU32(b, kHeightAt, 0xFFFFFFFFU);
  putU64(b, kCellCountAt, 0xFFFFFFFFULL * 0xFFFFFFFFULL);
  EXPECT_REFUSED(withCrc(b), "absurdly large");
}

TEST_F(MapFileTest, RefusesBadParameters) {
  for (const double bad : {0.0, -0.2, std::nan(""), HUGE_VAL, -0.0}) {
    std::string b = bytes_;
    putF64(b, kEpsAt, bad);
    EXPECT_REFUSED(withCrc(b), "eps_d must be finite and > 0");
    b = bytes_;
    putF64(b, kResAt, bad);
    EXPECT_REFUSED(withCrc(b), "free_resolution must be finite and > 0");
  }
  std::string b = bytes_;
  putF64(b, kOriginXAt, -HUGE_VAL);
  EXPECT_REFUSED(withCrc(b), "origin is not finite");
}

TEST_F(MapFileTest, RefusesNonFiniteCoordinates) {
  for (std::size_t field = 0; field < 4; ++field) {
    std::string b = bytes_;
    putF64(b, points_at_ + kPoint * 3 + 8 * field, std::nan(""));
    EXPECT_REFUSED(withCrc(b), "point 3 has non-finite coordinates");
  }
  std::string b = bytes_;
  putU32(b, points_at_ + 32, 0x7F800000U);  // normal_x = +inf
  EXPECT_REFUSED(withCrc(b), "point 0 has non-finite coordinates");
  for (std::size_t field = 0; field < 4; ++field) {
    b = bytes_;
    putF64(b, kHeader + kKeyframe + 4 + 8 * field, HUGE_VAL);
    EXPECT_REFUSED(withCrc(b), "keyframe 1");
  }
}

TEST_F(MapFileTest, RefusesDanglingAndDuplicateKeyframeIds) {
  std::string b = bytes_;
  putU32(b, points_at_ + kPoint * 7 + 40, 999'999);
  EXPECT_REFUSED(withCrc(b), "point 7 references keyframe id 999999, which does not exist");
  b = bytes_;
  putU32(b, kHeader + kKeyframe * 2, snap_.keyframes[0].id);
  EXPECT_REFUSED(withCrc(b), "appears twice");
}

TEST_F(MapFileTest, EverySingleBitFlipIsRefused) {
  // CRC-32 detects every single-bit error; none may crash or be accepted.
  const std::string small = serializeMap(randomSnapshot(7, 2, 3, 3, 2));
  for (std::size_t i = 0; i < small.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      std::string b = small;
      b[i] = static_cast<char>(b[i] ^ (1 << bit));
      EXPECT_NE(errorOf(b), "") << "byte " << i << " bit " << bit;
    }
  }
}

TEST_F(MapFileTest, EveryByteFlipBehindAFixedCrcIsHandled) {
  // With the CRC patched the flip reaches the structural and content checks: each input is
  // either refused with InputError or accepted and then re-serializes to the same bytes.
  const std::string small = serializeMap(randomSnapshot(7, 2, 3, 3, 2));
  int accepted = 0;
  for (std::size_t i = 0; i + 4 < small.size(); ++i) {
    for (const int mask : {0x01, 0x80, 0xFF}) {
      std::string b = small;
      b[i] = static_cast<char>(b[i] ^ mask);
      b = withCrc(b);
      try {
        const MapFile s = deserializeMapFile(b, "flip");  // the graph section too
        EXPECT_EQ(serializeMapFile(s), b) << "byte " << i;
        ++accepted;
      } catch (const InputError&) {
      }
    }
  }
  EXPECT_GT(accepted, 0);  // flips in plain values (coordinates, cells) stay valid maps
}

TEST(MapFile, SerializeRefusesInvalidSnapshots) {
  MapSnapshot s = randomSnapshot(1, 2, 2, 2, 2);
  s.free_cells.pop_back();
  EXPECT_THROW(serializeMap(s), std::invalid_argument);
  s = randomSnapshot(1, 2, 2, 2, 2);
  s.points[1].x = std::nan("");
  EXPECT_THROW(serializeMap(s), std::invalid_argument);
  s = randomSnapshot(1, 2, 2, 2, 2);
  s.points[0].keyframe = 123456;
  EXPECT_THROW(serializeMap(s), std::invalid_argument);
  s = randomSnapshot(1, 2, 2, 2, 2);
  s.eps_d = 0.0;
  EXPECT_THROW(serializeMap(s), std::invalid_argument);
}

TEST(MapFile, SaveAndLoadThroughAFile) {
  char dir_template[] = "/tmp/sparse_nav_map_test_XXXXXX";
  ASSERT_NE(mkdtemp(dir_template), nullptr);
  const std::string dir = dir_template;
  const std::string path = dir + "/m.snmap";
  const MapSnapshot s = randomSnapshot(3, 3, 10, 4, 4);
  saveMap(path, s);
  expectBitIdentical(s, loadMap(path));
  try {
    loadMap(dir + "/missing.snmap");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.snmap"), std::string::npos) << e.what();
  }
  EXPECT_THROW(saveMap(dir + "/no/such/dir/m.snmap", s), InputError);
  ::unlink(path.c_str());
  ::rmdir(dir.c_str());
}

}  // namespace
}  // namespace sparse_nav::io
