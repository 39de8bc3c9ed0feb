#include "sparse_nav/io/map_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "map_file_bytes.hpp"
#include "map_file_graph.hpp"
#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/atomic_file.hpp"
#include "sparse_nav/io/crc32.hpp"

namespace sparse_nav::io {
namespace {

using core::InputError;
using core::MapSnapshot;
using map_file_detail::ByteReader;
using map_file_detail::ByteWriter;
using map_file_detail::checkCountFits;
using map_file_detail::kCrcSize;

constexpr std::size_t kHeaderSize = 76;
constexpr std::size_t kKeyframeSize = 4 + 4 * 8;
constexpr std::size_t kPointSize = 4 * 8 + 2 * 4 + 4;

// --- content validation, shared by writer (std::invalid_argument) and reader (InputError) ---

bool finite(double v) { return std::isfinite(v); }

std::string numberText(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", v);
  return buffer;
}

/// The first reason `map` is not a valid map, or "" if it is valid.
std::string problemWith(const MapSnapshot& map) {
  if (!finite(map.eps_d) || !(map.eps_d > 0.0)) {
    return "eps_d must be finite and > 0, got " + numberText(map.eps_d);
  }
  if (!finite(map.free_resolution) || !(map.free_resolution > 0.0)) {
    return "free_resolution must be finite and > 0, got " + numberText(map.free_resolution);
  }
  if (!finite(map.free_origin_x) || !finite(map.free_origin_y)) {
    return "free-grid origin is not finite";
  }
  const std::uint64_t cells = std::uint64_t{map.free_width} * map.free_height;
  if (cells > kMaxFreeCells) {
    return "free grid of " + std::to_string(map.free_width) + " x " +
           std::to_string(map.free_height) + " cells is absurdly large (limit " +
           std::to_string(kMaxFreeCells) + ")";
  }
  if (map.free_cells.size() != cells) {
    return "free_cells has " + std::to_string(map.free_cells.size()) +
           " entries, width*height is " + std::to_string(cells);
  }
  std::vector<std::uint32_t> ids;
  ids.reserve(map.keyframes.size());
  for (std::size_t i = 0; i < map.keyframes.size(); ++i) {
    const auto& kf = map.keyframes[i];
    if (!finite(kf.stamp) || !kf.pose.isFinite()) {
      return "keyframe " + std::to_string(i) + " (id " + std::to_string(kf.id) +
             ") has a non-finite stamp or pose";
    }
    ids.push_back(kf.id);
  }
  std::sort(ids.begin(), ids.end());
  const auto dup = std::adjacent_find(ids.begin(), ids.end());
  if (dup != ids.end()) return "keyframe id " + std::to_string(*dup) + " appears twice";
  for (std::size_t i = 0; i < map.points.size(); ++i) {
    const auto& p = map.points[i];
    if (!finite(p.x) || !finite(p.y) || !finite(p.local_x) || !finite(p.local_y) ||
        !std::isfinite(p.normal_x) || !std::isfinite(p.normal_y)) {
      return "point " + std::to_string(i) + " has non-finite coordinates";
    }
    if (!std::binary_search(ids.begin(), ids.end(), p.keyframe)) {
      return "point " + std::to_string(i) + " references keyframe id " +
             std::to_string(p.keyframe) + ", which does not exist";
    }
  }
  return "";
}

/// The whole file's bytes into `out`, the map checked first (std::invalid_argument), the
/// graph section's content as it is reached (writeGraph).
void encode(ByteWriter& out, const MapFileView& view) {
  if (!view.map) throw std::invalid_argument("serializeMap: no map");
  const MapSnapshot& map = *view.map;
  if (const std::string problem = problemWith(map); !problem.empty())
    throw std::invalid_argument("serializeMap: invalid map: " + problem);
  out.bytes(kMapFileMagic, sizeof(kMapFileMagic));
  out.u32(kMapFileVersion);
  out.f64(map.eps_d);
  out.f64(map.free_resolution);
  out.f64(map.free_origin_x);
  out.f64(map.free_origin_y);
  out.u32(map.free_width);
  out.u32(map.free_height);
  out.u64(map.keyframes.size());
  out.u64(map.points.size());
  out.u64(map.free_cells.size());
  for (const auto& kf : map.keyframes) {
    out.u32(kf.id);
    out.f64(kf.stamp);
    out.f64(kf.pose.x);
    out.f64(kf.pose.y);
    out.f64(kf.pose.yaw);
    out.flushIfFull();
  }
  for (const auto& p : map.points) {
    out.f64(p.x);
    out.f64(p.y);
    out.f64(p.local_x);
    out.f64(p.local_y);
    out.f32(p.normal_x);
    out.f32(p.normal_y);
    out.u32(p.keyframe);
    out.flushIfFull();
  }
  out.bytes(reinterpret_cast<const char*>(map.free_cells.data()), map.free_cells.size());
  writeGraph(out, view);
  out.finishWithCrc();
}

}  // namespace

MapFileView viewOf(const MapFile& file) {
  MapFileView view;
  view.map = &file.map;
  view.robot_pose = file.robot_pose;
  view.scan_count = file.scans.size();
  view.scan_of = [&file](std::size_t k) -> const core::RecordedScan& { return file.scans[k]; };
  view.pose_of = [&file](std::size_t k) { return file.scans[k].batch.pose; };
  view.loops = file.loops;
  return view;
}

std::string serializeMapFile(const MapFile& file) {
  const MapSnapshot& map = file.map;
  std::string problem = problemWith(map);
  if (problem.empty()) problem = graphProblem(file);
  if (!problem.empty()) throw std::invalid_argument("serializeMap: invalid map: " + problem);

  const MapFileView view = viewOf(file);
  const std::size_t size = kHeaderSize + kKeyframeSize * map.keyframes.size() +
                           kPointSize * map.points.size() + map.free_cells.size() +
                           graphBytes(view) + kCrcSize;
  ByteWriter out(size);
  encode(out, view);
  return std::move(out.str());
}

std::string serializeMap(const MapSnapshot& map) {
  MapFile file;
  file.map = map;
  return serializeMapFile(file);
}

MapFile deserializeMapFile(const std::string& bytes, const std::string& name_for_errors) {
  ByteReader in(bytes, name_for_errors);

  // Magic first, so that a wrong kind of file (PGM, gzip, text) is named as such rather than as
  // "truncated" or "bad CRC".
  const std::size_t magic_bytes = std::min(bytes.size(), sizeof(kMapFileMagic));
  if (std::memcmp(bytes.data(), kMapFileMagic, magic_bytes) != 0) {
    in.fail("bad magic: not a sparse_nav map file");
  }
  char magic[sizeof(kMapFileMagic)];
  in.copy(magic, sizeof(magic), "magic");
  const std::uint32_t version = in.u32("format version");
  if (version < kMapFileOldestVersion || version > kMapFileVersion) {
    in.fail("unsupported format version " + std::to_string(version) + " (this build reads " +
            std::to_string(kMapFileOldestVersion) + " to " + std::to_string(kMapFileVersion) + ")");
  }

  MapFile file;
  file.version = version;
  MapSnapshot& map = file.map;
  map.eps_d = in.f64("eps_d");
  map.free_resolution = in.f64("free_resolution");
  map.free_origin_x = in.f64("free-grid origin");
  map.free_origin_y = in.f64("free-grid origin");
  map.free_width = in.u32("free-grid width");
  map.free_height = in.u32("free-grid height");
  const std::uint64_t keyframe_count = in.u64("keyframe count");
  const std::uint64_t point_count = in.u64("point count");
  const std::uint64_t cell_count = in.u64("free-cell count");

  const std::uint64_t cells = std::uint64_t{map.free_width} * map.free_height;
  if (cell_count != cells) {
    in.fail("free-cell count " + std::to_string(cell_count) + " != width*height (" +
            std::to_string(map.free_width) + " x " + std::to_string(map.free_height) + ")");
  }
  if (cells > kMaxFreeCells) {
    in.fail("free grid of " + std::to_string(map.free_width) + " x " +
            std::to_string(map.free_height) + " cells is absurdly large (limit " +
            std::to_string(kMaxFreeCells) + ")");
  }

  checkCountFits(in, keyframe_count, kKeyframeSize, "keyframes");
  map.keyframes.resize(keyframe_count);
  for (auto& kf : map.keyframes) {
    kf.id = in.u32("keyframe id");
    kf.stamp = in.f64("keyframe stamp");
    kf.pose.x = in.f64("keyframe pose");
    kf.pose.y = in.f64("keyframe pose");
    kf.pose.yaw = in.f64("keyframe pose");
  }
  checkCountFits(in, point_count, kPointSize, "points");
  map.points.resize(point_count);
  for (auto& p : map.points) {
    p.x = in.f64("point");
    p.y = in.f64("point");
    p.local_x = in.f64("point");
    p.local_y = in.f64("point");
    p.normal_x = in.f32("point normal");
    p.normal_y = in.f32("point normal");
    p.keyframe = in.u32("point keyframe id");
  }
  checkCountFits(in, cell_count, 1, "free cells");
  map.free_cells.resize(cell_count);
  in.copy(map.free_cells.data(), map.free_cells.size(), "free cells");
  if (version >= 2) readGraph(in, file);

  const std::size_t body_size = in.pos();
  const std::uint32_t stored_crc = in.u32("checksum");
  if (in.remaining() != 0) {
    in.fail(std::to_string(in.remaining()) + " unexpected trailing bytes after the checksum");
  }
  const std::uint32_t actual_crc = crc32(bytes.data(), body_size);
  if (stored_crc != actual_crc) {
    char buffer[96];
    std::snprintf(buffer, sizeof(buffer), "CRC mismatch (stored %08x, computed %08x): corrupted",
                  stored_crc, actual_crc);
    in.fail(buffer);
  }

  std::string problem = problemWith(map);
  if (problem.empty()) problem = graphProblem(file);
  if (!problem.empty()) in.fail(problem);
  return file;
}

MapSnapshot deserializeMap(const std::string& bytes, const std::string& name_for_errors) {
  return deserializeMapFile(bytes, name_for_errors).map;
}

void saveMapFile(const std::string& path, const MapFile& file) {
  writeFileAtomically(path, serializeMapFile(file));
}

void saveMapFile(const std::string& path, const MapFileView& view) {
  AtomicFileWriter file(path);
  ByteWriter out([&file](const char* data, std::size_t size) { file.write(data, size); });
  encode(out, view);
  file.commit();
}

MapFile loadMapFile(const std::string& path) {
  return deserializeMapFile(readFileBytes(path), path);
}

void saveMap(const std::string& path, const MapSnapshot& map) {
  writeFileAtomically(path, serializeMap(map));
}

MapSnapshot loadMap(const std::string& path) { return deserializeMap(readFileBytes(path), path); }

bool isMapFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[sizeof(kMapFileMagic)] = {};
  in.read(magic, sizeof(magic));
  return in.gcount() == static_cast<std::streamsize>(sizeof(magic)) &&
         std::memcmp(magic, kMapFileMagic, sizeof(magic)) == 0;
}

}  // namespace sparse_nav::io
