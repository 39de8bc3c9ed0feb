// The PCD reader of io/pcd.hpp. The header is validated completely before the body is touched,
// and every size is checked against the bytes present before anything is allocated, so a
// corrupt POINTS line cannot make the reader allocate gigabytes.

#include <cstdint>
#include <cstring>
#include <limits>
#include <string_view>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/atomic_file.hpp"
#include "sparse_nav/io/number_format.hpp"
#include "sparse_nav/io/pcd.hpp"

namespace sparse_nav::io {
namespace {

constexpr std::size_t kMaxHeaderBytes = 1 << 16;

struct Field {
  std::string name;
  std::size_t size = 4, count = 1;
  char type = 'F';
  std::size_t offset = 0;  ///< bytes (binary) or tokens (ascii) from the start of a point
};

struct Header {
  std::vector<Field> fields;
  std::size_t width = 0, height = 0, points = 0;
  bool has_points = false, has_width = false;
  std::string data;
  std::size_t body = 0;  ///< offset of the first body byte
  std::size_t stride_bytes = 0, stride_tokens = 0;
  int xyz[3] = {-1, -1, -1};
};

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

std::size_t parseCount(std::string_view token, const std::string& what, const std::string& name) {
  double v = 0.0;
  if (!parseDouble(token, v) || !(v >= 0.0) || v > 4e9 ||
      v != static_cast<double>(static_cast<std::uint64_t>(v)))
    throw core::InputError(name + ": " + what + " is not a count: '" + std::string(token) + "'");
  return static_cast<std::size_t>(v);
}

/// SIZE, TYPE or COUNT: one entry per field.
void parseFieldList(const std::vector<std::string_view>& t, Header& h, const std::string& name) {
  if (h.fields.empty()) throw core::InputError(name + ": " + std::string(t[0]) + " before FIELDS");
  if (t.size() != h.fields.size() + 1)
    throw core::InputError(name + ": " + std::string(t[0]) + " has " +
                           std::to_string(t.size() - 1) + " entries for " +
                           std::to_string(h.fields.size()) + " fields");
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    Field& f = h.fields[i];
    if (t[0] == "TYPE") {
      if (t[i + 1].size() != 1 || std::string_view("FIU").find(t[i + 1][0]) == std::string::npos)
        throw core::InputError(name + ": TYPE must be F, I or U, got '" + std::string(t[i + 1]) +
                               "'");
      f.type = t[i + 1][0];
    } else if (t[0] == "SIZE") {
      f.size = parseCount(t[i + 1], "SIZE", name);
      if (f.size != 1 && f.size != 2 && f.size != 4 && f.size != 8)
        throw core::InputError(name + ": SIZE must be 1, 2, 4 or 8, got " + std::string(t[i + 1]));
    } else {
      f.count = parseCount(t[i + 1], "COUNT", name);
      if (f.count == 0 || f.count > 1 << 20)
        throw core::InputError(name + ": COUNT must be in [1, 2^20], got " + std::string(t[i + 1]));
    }
  }
}

void finishHeader(Header& h, const std::string& name) {
  if (h.fields.empty()) throw core::InputError(name + ": no FIELDS line");
  static const char* kAxes[3] = {"x", "y", "z"};
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    Field& f = h.fields[i];
    f.offset = h.stride_bytes;
    h.stride_bytes += f.size * f.count;
    h.stride_tokens += f.count;
    for (int a = 0; a < 3; ++a)
      if (f.name == kAxes[a]) h.xyz[a] = static_cast<int>(i);
  }
  for (int a = 0; a < 3; ++a) {
    if (h.xyz[a] < 0) throw core::InputError(name + ": no field " + kAxes[a]);
    const Field& f = h.fields[static_cast<std::size_t>(h.xyz[a])];
    if (f.type != 'F' || (f.size != 4 && f.size != 8) || f.count != 1)
      throw core::InputError(name + ": field " + kAxes[a] +
                             " must be TYPE F, SIZE 4 or 8, COUNT 1");
  }
  if (!h.has_width) throw core::InputError(name + ": no WIDTH line");
  if (h.height == 0) h.height = 1;
  if (h.width > std::numeric_limits<std::uint32_t>::max() / h.height)
    throw core::InputError(name + ": WIDTH * HEIGHT is too large");
  if (!h.has_points) h.points = h.width * h.height;
  if (h.points != h.width * h.height)
    throw core::InputError(name + ": POINTS " + std::to_string(h.points) + " != WIDTH * HEIGHT " +
                           std::to_string(h.width * h.height));
}

Header parseHeader(const std::string& bytes, const std::string& name) {
  Header h;
  std::size_t start = 0;
  while (h.data.empty()) {
    if (start >= bytes.size() || start > kMaxHeaderBytes)
      throw core::InputError(name + ": no DATA line (not a PCD file, or a truncated header)");
    std::size_t end = bytes.find('\n', start);
    if (end == std::string::npos) end = bytes.size();
    const auto t = split(std::string_view(bytes).substr(start, end - start));
    start = std::min(end + 1, bytes.size());
    if (t.empty() || t[0][0] == '#') continue;
    const std::string key(t[0]);
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS" || key == "COLUMNS") {
      for (std::size_t i = 1; i < t.size(); ++i) h.fields.push_back(Field{std::string(t[i])});
    } else if (key == "SIZE" || key == "TYPE" || key == "COUNT") {
      parseFieldList(t, h, name);
    } else if ((key == "WIDTH" || key == "HEIGHT" || key == "POINTS") && t.size() == 2) {
      const std::size_t v = parseCount(t[1], key, name);
      if (key == "WIDTH") h.width = v, h.has_width = true;
      if (key == "HEIGHT") h.height = v;
      if (key == "POINTS") h.points = v, h.has_points = true;
    } else if (key == "DATA" && t.size() == 2) {
      h.data = std::string(t[1]);
      if (h.data == "binary_compressed")
        throw core::InputError(name +
                               ": DATA binary_compressed is not supported (convert it, e.g. "
                               "pcl_convert_pcd_ascii_binary IN OUT 1)");
      if (h.data != "ascii" && h.data != "binary")
        throw core::InputError(name + ": DATA must be ascii or binary, got '" + h.data + "'");
    } else {
      throw core::InputError(name + ": unexpected header line starting with '" + key + "'");
    }
  }
  h.body = start;
  finishHeader(h, name);
  return h;
}

float readFloat(const char* p, std::size_t size) {
  if (size == 8) {
    double d;
    std::memcpy(&d, p, sizeof d);
    return static_cast<float>(d);
  }
  float f;
  std::memcpy(&f, p, sizeof f);
  return f;
}

void readBinary(const std::string& bytes, const Header& h, const std::string& name,
                PcdCloud& cloud) {
  const std::size_t available = bytes.size() - h.body;
  if (h.stride_bytes == 0 || h.points > available / h.stride_bytes)
    throw core::InputError(name + ": truncated: " + std::to_string(h.points) + " points of " +
                           std::to_string(h.stride_bytes) + " bytes need " +
                           std::to_string(h.points * h.stride_bytes) + " bytes, the file has " +
                           std::to_string(available) + " after the header");
  cloud.points.resize(h.points);
  const char* base = bytes.data() + h.body;
  const Field* f[3];
  for (int a = 0; a < 3; ++a) f[a] = &h.fields[static_cast<std::size_t>(h.xyz[a])];
  for (std::size_t i = 0; i < h.points; ++i) {
    const char* p = base + i * h.stride_bytes;
    for (int a = 0; a < 3; ++a) cloud.points[i][a] = readFloat(p + f[a]->offset, f[a]->size);
  }
}

void readAscii(const std::string& bytes, const Header& h, const std::string& name,
               PcdCloud& cloud) {
  // The token index of x, y and z within a point's line (fields with COUNT > 1 span several).
  std::size_t token_of[3];
  for (int a = 0; a < 3; ++a) {
    std::size_t t = 0;
    for (int i = 0; i < h.xyz[a]; ++i) t += h.fields[static_cast<std::size_t>(i)].count;
    token_of[a] = t;
  }
  cloud.points.reserve(std::min(h.points, (bytes.size() - h.body) / 6 + 1));
  std::size_t start = h.body;
  while (cloud.points.size() < h.points) {
    if (start >= bytes.size())
      throw core::InputError(name + ": truncated: " + std::to_string(cloud.points.size()) + " of " +
                             std::to_string(h.points) + " points");
    std::size_t end = bytes.find('\n', start);
    if (end == std::string::npos) end = bytes.size();
    const auto t = split(std::string_view(bytes).substr(start, end - start));
    start = end + 1;
    if (t.empty()) continue;
    const std::size_t index = cloud.points.size();
    if (t.size() != h.stride_tokens)
      throw core::InputError(name + ": point " + std::to_string(index) + " has " +
                             std::to_string(t.size()) + " values, expected " +
                             std::to_string(h.stride_tokens));
    Eigen::Vector3f p;
    for (int a = 0; a < 3; ++a) {
      double v = 0.0;
      if (!parseDouble(t[token_of[a]], v))
        throw core::InputError(name + ": point " + std::to_string(index) + ": bad number '" +
                               std::string(t[token_of[a]]) + "'");
      p[a] = static_cast<float>(v);
    }
    cloud.points.push_back(p);
  }
}

}  // namespace

PcdCloud parsePcd(const std::string& bytes, const std::string& name_for_errors) {
  const Header h = parseHeader(bytes, name_for_errors);
  PcdCloud cloud;
  cloud.width = h.width;
  cloud.height = h.height;
  cloud.binary = h.data == "binary";
  for (const Field& f : h.fields) cloud.fields.push_back(f.name);
  if (cloud.binary)
    readBinary(bytes, h, name_for_errors, cloud);
  else
    readAscii(bytes, h, name_for_errors, cloud);
  return cloud;
}

PcdCloud readPcd(const std::string& path) { return parsePcd(readFileBytes(path), path); }

}  // namespace sparse_nav::io
