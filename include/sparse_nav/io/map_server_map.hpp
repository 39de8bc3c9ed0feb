#pragma once
// Occupancy maps in ROS map_server format: a PGM image plus a YAML file of metadata
// (http://wiki.ros.org/map_server). Written the way map_saver writes them, read the way
// map_server reads them, so maps move freely between sparse_nav and the ROS tools.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace sparse_nav::io {

/// A map_server map as nav_msgs/OccupancyGrid sees it, plus the YAML fields it came with.
struct MapServerMap {
  int width = 0;
  int height = 0;
  double resolution = 0.0;                                  ///< m per cell
  double origin_x = 0.0, origin_y = 0.0, origin_yaw = 0.0;  ///< pose of cell (0, 0)'s corner
  /// Row-major, row 0 = lowest y (OccupancyGrid order): -1 unknown, 0 free .. 100 occupied.
  std::vector<std::int8_t> occupancy;

  std::string image_path;  ///< resolved path of the PGM
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  std::string mode = "trinary";  ///< trinary, scale or raw

  std::int8_t at(int x, int y) const {
    return occupancy[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + x];
  }
};

/// map_saver's thresholds (navigation/map_server/src/map_saver.cpp), occupancy percentages:
/// 0..25 is free, 65..100 occupied, the rest (and -1) unknown.
inline constexpr int kMapSaverFreeMax = 25;
inline constexpr int kMapSaverOccupiedMin = 65;
inline bool isFreeOccupancy(std::int8_t v) { return v >= 0 && v <= kMapSaverFreeMax; }
inline bool isOccupiedOccupancy(std::int8_t v) { return v >= kMapSaverOccupiedMin; }

/// Writes `pgm_path` (binary P5, map_saver's trinary convention: occupancy 0..25 -> 254 free,
/// 65..100 -> 0 occupied, anything else (-1 and the uncertain middle) -> 205 unknown; image row
/// 0 is the top = highest y) and `yaml_path` (image, resolution, origin [x, y, 0.0], negate 0,
/// occupied_thresh 0.65, free_thresh 0.196, mode trinary), each atomically. `image:` is the
/// PGM's basename when both files share a directory (what map_server expects), else the PGM's
/// absolute path. Throws std::invalid_argument for inconsistent arguments (size mismatch,
/// values outside -1..100, non-positive resolution), core::InputError if a file can't be written.
void writeMapServerMap(const std::string& pgm_path, const std::string& yaml_path,
                       const std::vector<std::int8_t>& occupancy, int width, int height,
                       double resolution, double origin_x, double origin_y);

/// writeMapServerMap with the occupancy given a row at a time: row_of(y, out) fills out[0 ..
/// width) with row y (0 = lowest y) of the grid. The same files, byte for byte, without the
/// grid or the image whole in memory (the PGM is written as its rows are made).
void writeMapServerMapRows(const std::string& pgm_path, const std::string& yaml_path, int width,
                           int height, double resolution, double origin_x, double origin_y,
                           const std::function<void(int, std::int8_t*)>& row_of);

/// Reads a map_server YAML and its PGM (P5 or P2, maxval up to 65535), converting pixels as
/// map_server does: p = (maxval - v) / maxval (v inverted first if negate), p > occupied_thresh
/// -> 100, p < free_thresh -> 0, otherwise -1 (trinary) or 1 + 98 * ratio (scale); raw mode
/// copies the 8-bit value. A relative `image:` is relative to the YAML's directory. Throws
/// core::InputError naming the file and the problem (missing key, bad number, not a PGM,
/// truncated pixel data, absurd size).
MapServerMap readMapServerMap(const std::string& yaml_path);

}  // namespace sparse_nav::io
