#pragma once
// The sparse-map file: one versioned binary file holding a core::MapSnapshot (parameters,
// keyframe poses, map points, free-space grid) and, from version 2 on, what the back end needs
// to go on in a later session: the record of scans the batch pass corrects (core::BatchPass:
// each scan's input, pose, registration information, odometry) and the loop edges of the last
// correction.
//
// Layout, version 2 (all integers and IEEE-754 floats little-endian, no padding):
//   offset size  field
//   0      8     magic "SNAVMAP\0"
//   8      4     u32 format version (2; 1 is read too)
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
//   --- version 2 only: the graph section ---
//          1     u8 1 = the robot's pose when saved follows, 0 = none (then 24 zero bytes)
//          24    f64 x, y, yaw: that pose (map frame)
//          8     u64 recorded scan count S
//          S     scans, each:
//                  f64 stamp; u8 flags (bit 0 registered, 1 has odometry, 2 odometry restart,
//                  3 input is a laser scan, else points; other bits 0); f64 x, y, yaw (pose);
//                  f64 x, y, yaw (odometry; zeros without); f64 x 9 (registration information,
//                  row-major); u32 N, then N x f64 (x, y, normal_x, normal_y) (the loop search's
//                  points, base frame); then the input:
//                    laser scan: f64 angle_min, angle_increment, range_min, range_max,
//                      laser_in_base x, y, yaw; u32 B, then B x f32 range
//                    points: u32 lasers M, then M x (f64 origin x, y; u32 n, n x f64 (x, y)
//                      returns; u32 m, m x f64 (x, y) no-return ends)
//          8     u64 loop count L
//          28*L  loops: u32 from, u32 to (scan indices, from < to < S), f64 x, y, yaw
//   end-4  4     u32 CRC-32 (IEEE, as zlib) of every byte before it
// Version 1 is the same without the graph section; it loads with no record (a map that can be
// localized on and mapped on, whose earlier scans cannot be corrected). Every value is stored bit
// for bit, so save(load(save(s))) == save(s). A change of layout bumps the version; readers
// refuse versions they do not know rather than guess.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/slam/backend/batch_loop_closure.hpp"
#include "sparse_nav/core/slam/backend/batch_pass.hpp"
#include "sparse_nav/core/slam/map_snapshot.hpp"

namespace sparse_nav::io {

inline constexpr char kMapFileMagic[8] = {'S', 'N', 'A', 'V', 'M', 'A', 'P', '\0'};
inline constexpr std::uint32_t kMapFileVersion = 2;
/// The oldest version this build still reads.
inline constexpr std::uint32_t kMapFileOldestVersion = 1;
/// Larger free grids are refused as corrupt (100M cells = a 1 km x 1 km window at 0.1 m).
inline constexpr std::uint64_t kMaxFreeCells = 100'000'000;

/// Everything a map file holds.
struct MapFile {
  core::MapSnapshot map;
  /// The record of the scans the map was built from, in run order, each with its pose (the
  /// batch pass goes on from it: core::BatchPass::restore). Empty: none (a version 1 file, a
  /// map saved without record_scans, or after a ~load_map of such a file).
  std::vector<core::RecordedScan> scans;
  /// The loop edges of the last batch correction (indices into `scans`); the batch pass finds
  /// its loops again on each run, these say which ones the saved map was corrected with.
  std::vector<core::BatchLoop> loops;
  /// The base's pose (map frame) when the map was saved: where a restarted robot that has not
  /// moved is.
  std::optional<core::Pose2> robot_pose;
  std::uint32_t version = kMapFileVersion;  ///< as read (writing always writes the newest)
};

/// A map file's content by reference, to save a large map without copying it into a MapFile:
/// the map, and the recorded scans read one at a time from wherever they live (a
/// core::BatchPass's record) with their poses.
struct MapFileView {
  const core::MapSnapshot* map = nullptr;  ///< required
  std::optional<core::Pose2> robot_pose;
  std::size_t scan_count = 0;
  /// Recorded scan k (k < scan_count); its batch.pose is not read: pose_of(k) is its pose.
  std::function<const core::RecordedScan&(std::size_t)> scan_of;
  std::function<core::Pose2(std::size_t)> pose_of;
  std::vector<core::BatchLoop> loops;  ///< indices into the scans
};
/// The view of `file` (valid while `file` is).
MapFileView viewOf(const MapFile& file);

/// Encodes `file` in the newest version. Throws std::invalid_argument if it is one that
/// deserializeMapFile would refuse, so nothing is ever written that cannot be read back.
std::string serializeMapFile(const MapFile& file);
/// Decodes and validates a map file's bytes (version 1 or 2). Throws core::InputError naming
/// `name_for_errors` and the first problem found: bad magic, unsupported version, truncation,
/// counts that do not fit the data, trailing bytes, CRC mismatch, or invalid content.
MapFile deserializeMapFile(const std::string& bytes, const std::string& name_for_errors);
/// serializeMapFile + atomic write (io/atomic_file.hpp).
void saveMapFile(const std::string& path, const MapFile& file);
/// Writes the bytes serializeMapFile gives for the MapFile `view` stands for, atomically, encoded
/// as they are written (about 1 MiB in memory at a time, not the whole file). Throws
/// std::invalid_argument as serializeMapFile does (a recorded scan's problem is found when it
/// is reached: the old file at `path` then stays), core::InputError if the file can't be written.
void saveMapFile(const std::string& path, const MapFileView& view);
/// Reads and deserializes `path`; throws core::InputError.
MapFile loadMapFile(const std::string& path);

/// Encodes `map` (the newest version, with an empty graph section). Throws std::invalid_argument if
/// the snapshot is one that deserializeMap would refuse (non-finite values, dangling keyframe ids,
/// free_cells size != width*height, ...), so nothing is ever written that cannot be read back.
std::string serializeMap(const core::MapSnapshot& map);

/// deserializeMapFile's map alone.
core::MapSnapshot deserializeMap(const std::string& bytes, const std::string& name_for_errors);

/// serializeMap + atomic write (io/atomic_file.hpp).
void saveMap(const std::string& path, const core::MapSnapshot& map);

/// Reads and deserializes `path`; throws core::InputError.
core::MapSnapshot loadMap(const std::string& path);
/// True when the file at `path` starts with the map file's magic (false when it cannot be read:
/// the caller's loader then reports why).
bool isMapFile(const std::string& path);

}  // namespace sparse_nav::io
