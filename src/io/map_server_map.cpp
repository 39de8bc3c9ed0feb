#include "sparse_nav/io/map_server_map.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/atomic_file.hpp"
#include "sparse_nav/io/number_format.hpp"

namespace sparse_nav::io {
namespace {

using core::InputError;

constexpr std::uint64_t kMaxCells = 100'000'000;

constexpr unsigned char kPgmOccupied = 0;
constexpr unsigned char kPgmFree = 254;
constexpr unsigned char kPgmUnknown = 205;

unsigned char pixelFor(std::int8_t occupancy) {
  if (isFreeOccupancy(occupancy)) return kPgmFree;
  if (isOccupiedOccupancy(occupancy)) return kPgmOccupied;
  return kPgmUnknown;
}

std::string trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

std::string unquote(const std::string& s) {
  if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front()) {
    return s.substr(1, s.size() - 2);
  }
  return s;
}

class YamlError {
 public:
  explicit YamlError(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void fail(const std::string& why) const {
    throw InputError("map YAML '" + file_ + "': " + why);
  }

 private:
  std::string file_;
};

double parseNumber(const std::string& text, const std::string& key, const YamlError& err) {
  const std::string t = trim(text);
  double v = 0.0;
  if (!parseDouble(t, v) || !std::isfinite(v)) {
    err.fail("'" + key + "' is not a finite number: '" + t + "'");
  }
  return v;
}

/// The flat "key: value" subset of YAML that map_server files use (comments, quoted strings,
/// a flow sequence for origin). Keys other than the known ones are ignored, as map_server does.
std::map<std::string, std::string> parseYamlKeys(const std::string& text, const YamlError& err) {
  std::map<std::string, std::string> keys;
  std::istringstream lines(text);
  std::string line;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    // Strip a comment: '#' at the start or after whitespace (YAML's rule; "a#b" is not one).
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (line[i] == '#' && (i == 0 || std::isspace(static_cast<unsigned char>(line[i - 1])))) {
        line.resize(i);
        break;
      }
    }
    const std::string t = trim(line);
    if (t.empty() || t == "---" || t == "...") continue;
    const auto colon = t.find(':');
    if (colon == std::string::npos) {
      err.fail("line " + std::to_string(number) + " is not 'key: value': '" + t + "'");
    }
    keys[trim(t.substr(0, colon))] = trim(t.substr(colon + 1));
  }
  return keys;
}

/// Reads a PGM (P5 binary or P2 ASCII) into 8-bit values (scaled to 0..255 when maxval != 255,
/// as SDL_image does for map_server); row 0 = top of the image.
std::vector<unsigned char> readPgm(const std::string& path, int& width, int& height) {
  const std::string bytes = readFileBytes(path);
  auto fail = [&](const std::string& why) -> void {
    throw InputError("map image '" + path + "': " + why);
  };
  if (bytes.size() < 2 || bytes[0] != 'P' || (bytes[1] != '5' && bytes[1] != '2')) {
    fail("not a PGM image (expected P5 or P2 magic; only PGM maps are supported)");
  }
  const bool binary = bytes[1] == '5';
  std::size_t pos = 2;
  // Header integer, skipping whitespace and '#' comments.
  auto next_int = [&](const char* what) -> long {
    for (;;) {
      while (pos < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[pos]))) ++pos;
      if (pos < bytes.size() && bytes[pos] == '#') {
        while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
        continue;
      }
      break;
    }
    long v = 0;
    std::size_t digits = 0;
    while (pos < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[pos]))) {
      if (v > 100'000'000) fail(std::string("absurd ") + what);
      v = v * 10 + (bytes[pos] - '0');
      ++pos;
      ++digits;
    }
    if (digits == 0) fail(std::string("bad or missing ") + what);
    return v;
  };
  const long w = next_int("width");
  const long h = next_int("height");
  const long maxval = next_int("maxval");
  if (w <= 0 || h <= 0) fail("empty image");
  if (static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h) > kMaxCells) {
    fail("absurd size " + std::to_string(w) + " x " + std::to_string(h));
  }
  if (maxval <= 0 || maxval > 65535) fail("maxval " + std::to_string(maxval) + " not in 1..65535");
  width = static_cast<int>(w);
  height = static_cast<int>(h);
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);

  std::vector<unsigned char> pixels(n);
  auto to8 = [&](long v) -> unsigned char {
    if (v > maxval) fail("pixel value " + std::to_string(v) + " exceeds maxval");
    return static_cast<unsigned char>(maxval == 255 ? v : (v * 255 + maxval / 2) / maxval);
  };
  if (binary) {
    // Exactly one whitespace byte separates maxval from the raster.
    if (pos >= bytes.size() || !std::isspace(static_cast<unsigned char>(bytes[pos]))) {
      fail("no whitespace after maxval");
    }
    ++pos;
    const std::size_t bytes_per = maxval > 255 ? 2 : 1;
    if (bytes.size() - pos < n * bytes_per) {
      fail("truncated pixel data: " + std::to_string(bytes.size() - pos) + " bytes for " +
           std::to_string(n) + " pixels");
    }
    for (std::size_t i = 0; i < n; ++i) {
      const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + pos + i * bytes_per);
      pixels[i] = to8(bytes_per == 2 ? (long{p[0]} << 8) | p[1] : long{p[0]});
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      if (pos >= bytes.size()) fail("truncated pixel data at pixel " + std::to_string(i));
      pixels[i] = to8(next_int("pixel value"));
    }
  }
  return pixels;
}

}  // namespace

void writeMapServerMap(const std::string& pgm_path, const std::string& yaml_path,
                       const std::vector<std::int8_t>& occupancy, int width, int height,
                       double resolution, double origin_x, double origin_y) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("writeMapServerMap: empty grid");
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (occupancy.size() != n) {
    throw std::invalid_argument("writeMapServerMap: occupancy has " +
                                std::to_string(occupancy.size()) + " cells, expected " +
                                std::to_string(n));
  }
  writeMapServerMapRows(pgm_path, yaml_path, width, height, resolution, origin_x, origin_y,
                        [&](int y, std::int8_t* out) {
                          const auto row =
                              occupancy.begin() + static_cast<std::ptrdiff_t>(y) * width;
                          std::copy(row, row + width, out);
                        });
}

void writeMapServerMapRows(const std::string& pgm_path, const std::string& yaml_path, int width,
                           int height, double resolution, double origin_x, double origin_y,
                           const std::function<void(int, std::int8_t*)>& row_of) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("writeMapServerMap: empty grid");
  if (!std::isfinite(resolution) || !(resolution > 0.0) || !std::isfinite(origin_x) ||
      !std::isfinite(origin_y)) {
    throw std::invalid_argument("writeMapServerMap: resolution must be > 0, origin finite");
  }

  namespace fs = std::filesystem;
  const fs::path pgm_p(pgm_path), yaml_p(yaml_path);
  const fs::path pgm_abs = fs::absolute(pgm_p).lexically_normal();
  const std::string image =
      pgm_abs.parent_path() == fs::absolute(yaml_p).lexically_normal().parent_path()
          ? pgm_p.filename().string()
          : pgm_abs.string();
  const std::string yaml = "image: " + image + "\nresolution: " + formatDouble(resolution) +
                           "\norigin: [" + formatDouble(origin_x) + ", " + formatDouble(origin_y) +
                           ", 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
                           "mode: trinary\n";

  // Image first: a YAML that exists always points at a complete image.
  AtomicFileWriter pgm(pgm_path);
  pgm.write("P5\n# CREATOR: sparse_nav " + formatDouble(resolution) + " m/pix\n" +
            std::to_string(width) + " " + std::to_string(height) + "\n255\n");
  std::vector<std::int8_t> cells(static_cast<std::size_t>(width));
  std::string pixels(static_cast<std::size_t>(width), '\0');
  for (int row = 0; row < height; ++row) {
    row_of(height - 1 - row, cells.data());  // image top = highest y
    for (int x = 0; x < width; ++x) {
      const std::int8_t v = cells[static_cast<std::size_t>(x)];
      if (v < -1 || v > 100) {
        throw std::invalid_argument("writeMapServerMap: occupancy value " + std::to_string(v) +
                                    " outside -1..100");
      }
      pixels[static_cast<std::size_t>(x)] = static_cast<char>(pixelFor(v));
    }
    pgm.write(pixels);
  }
  pgm.commit();
  writeFileAtomically(yaml_path, yaml);
}

MapServerMap readMapServerMap(const std::string& yaml_path) {
  const YamlError err(yaml_path);
  const auto keys = parseYamlKeys(readFileBytes(yaml_path), err);
  auto require = [&](const std::string& key) -> const std::string& {
    const auto it = keys.find(key);
    if (it == keys.end() || it->second.empty()) err.fail("missing key '" + key + "'");
    return it->second;
  };

  MapServerMap map;
  const std::string image = unquote(require("image"));
  map.resolution = parseNumber(require("resolution"), "resolution", err);
  if (!(map.resolution > 0.0)) err.fail("'resolution' must be > 0");

  const std::string& origin = require("origin");
  if (origin.size() < 2 || origin.front() != '[' || origin.back() != ']') {
    err.fail("'origin' must be a list [x, y, yaw], got '" + origin + "'");
  }
  std::vector<double> o;
  std::stringstream items(origin.substr(1, origin.size() - 2));
  for (std::string item; std::getline(items, item, ',');)
    o.push_back(parseNumber(item, "origin", err));
  if (o.size() != 3) err.fail("'origin' must have 3 entries [x, y, yaw]");
  map.origin_x = o[0];
  map.origin_y = o[1];
  map.origin_yaw = o[2];

  const std::string negate = unquote(require("negate"));
  if (negate == "0" || negate == "false") {
    map.negate = false;
  } else if (negate == "1" || negate == "true") {
    map.negate = true;
  } else {
    err.fail("'negate' must be 0 or 1, got '" + negate + "'");
  }
  map.occupied_thresh = parseNumber(require("occupied_thresh"), "occupied_thresh", err);
  map.free_thresh = parseNumber(require("free_thresh"), "free_thresh", err);
  if (map.free_thresh < 0.0 || map.occupied_thresh > 1.0 ||
      !(map.free_thresh < map.occupied_thresh)) {
    err.fail("thresholds must satisfy 0 <= free_thresh < occupied_thresh <= 1");
  }
  if (const auto it = keys.find("mode"); it != keys.end()) map.mode = unquote(it->second);
  if (map.mode != "trinary" && map.mode != "scale" && map.mode != "raw") {
    err.fail("unknown mode '" + map.mode + "' (trinary, scale or raw)");
  }

  namespace fs = std::filesystem;
  const fs::path image_p(image);
  map.image_path =
      image_p.is_absolute() ? image : (fs::path(yaml_path).parent_path() / image_p).string();
  std::vector<unsigned char> pixels = readPgm(map.image_path, map.width, map.height);

  map.occupancy.resize(pixels.size());
  for (int row = 0; row < map.height; ++row) {
    const int y = map.height - 1 - row;
    for (int x = 0; x < map.width; ++x) {
      const int v = pixels[static_cast<std::size_t>(row) * map.width + x];
      int value;
      if (map.mode == "raw") {
        value = v > 127 ? v - 256 : v;  // map_server stores the raw byte into int8 too
      } else {
        const int c = map.negate ? 255 - v : v;
        const double occ = (255 - c) / 255.0;
        if (occ > map.occupied_thresh) {
          value = 100;
        } else if (occ < map.free_thresh) {
          value = 0;
        } else if (map.mode == "trinary") {
          value = -1;
        } else {
          const double ratio = (occ - map.free_thresh) / (map.occupied_thresh - map.free_thresh);
          value = static_cast<int>(1 + 98 * ratio);
        }
      }
      map.occupancy[static_cast<std::size_t>(y) * map.width + x] = static_cast<std::int8_t>(value);
    }
  }
  return map;
}

}  // namespace sparse_nav::io
