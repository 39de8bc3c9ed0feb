#pragma once
// The sparse-map file: one versioned binary file holding a core::MapSnapshot (parameters,
// keyframe poses, map points, free-space grid).
//
// Layout, version 1 (all integers and IEEE-754 floats little-endian, no padding):
//   offset size  field
//   0      8     magic "SNAVMAP\0"
//   8      4     u32 format version (1)
//   12     8     f64 eps_d (m, finite, > 0)
//   20     8     f64 free_resolution (m, finite, > 0)
//   28     8     f64 free_origin_x
//   36     8     f64 free_origin_y
//   44     4     u32 free_width
//   48     4     u32 free_height
//   52     8     u64 keyframe count K
//   60     8     u64 point count P
//   68     8     u64 free-cell count C (== free_width * free_height, <= kMaxFreeCells)
//   76     36*K  keyframes: u32 id, f64 stamp, f64 x, f64 y, f64 yaw   (ids unique)
//          44*P  points: f64 x, y, local_x, local_y, f32 normal_x, normal_y, u32 keyframe id
//          C     free cells: u8 each, row-major (j outer), as MapSnapshot::free_cells
//   end-4  4     u32 CRC-32 (IEEE, as zlib) of every byte before it
// Every value is stored bit for bit, so save(load(save(s))) == save(s). A change of layout bumps
// the version; readers refuse versions they do not know rather than guess.

#include <cstdint>
#include <string>

#include "sparse_nav/core/slam/map_snapshot.hpp"

namespace sparse_nav::io {

inline constexpr char kMapFileMagic[8] = {'S', 'N', 'A', 'V', 'M', 'A', 'P', '\0'};
inline constexpr std::uint32_t kMapFileVersion = 1;
/// Larger free grids are refused as corrupt (100M cells = a 1 km x 1 km window at 0.1 m).
inline constexpr std::uint64_t kMaxFreeCells = 100'000'000;

/// Encodes `map`. Throws std::invalid_argument if the snapshot is one that deserializeMap would
/// refuse (non-finite values, dangling keyframe ids, free_cells size != width*height, ...), so
/// nothing is ever written that cannot be read back.
std::string serializeMap(const core::MapSnapshot& map);

/// Decodes and validates a map file's bytes. Throws core::InputError naming `name_for_errors`
/// and the first problem found: bad magic, unsupported version, truncation, counts that do not
/// fit the data, trailing bytes, CRC mismatch, or invalid content.
core::MapSnapshot deserializeMap(const std::string& bytes, const std::string& name_for_errors);

/// serializeMap + atomic write (io/atomic_file.hpp).
void saveMap(const std::string& path, const core::MapSnapshot& map);

/// Reads and deserializes `path`; throws core::InputError.
core::MapSnapshot loadMap(const std::string& path);
/// True when the file at `path` starts with the map file's magic (false when it cannot be read:
/// the caller's loader then reports why).
bool isMapFile(const std::string& path);

}  // namespace sparse_nav::io
