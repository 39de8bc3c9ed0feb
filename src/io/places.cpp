#include "sparse_nav/io/places.hpp"

#include <cctype>
#include <cmath>
#include <sstream>
#include <vector>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/atomic_file.hpp"
#include "sparse_nav/io/number_format.hpp"

namespace sparse_nav::io {
namespace {

std::string trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

/// The line without a trailing comment ('#' preceded by whitespace or at the start).
std::string stripComment(const std::string& line) {
  for (std::size_t i = 0; i < line.size(); ++i)
    if (line[i] == '#' && (i == 0 || std::isspace(static_cast<unsigned char>(line[i - 1]))))
      return line.substr(0, i);
  return line;
}

bool validName(const std::string& name) {
  if (name.empty() || !std::isalpha(static_cast<unsigned char>(name[0]))) return false;
  for (char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  return true;
}

}  // namespace

Places parsePlaces(const std::string& text, const std::string& name_for_errors) {
  Places places;
  std::istringstream in(text);
  std::string raw;
  int line_no = 0;
  bool seen_header = false;
  const auto fail = [&](const std::string& why) {
    throw core::InputError(name_for_errors + ":" + std::to_string(line_no) + ": " + why);
  };
  while (std::getline(in, raw)) {
    ++line_no;
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    const std::string line = stripComment(raw);
    const std::string body = trim(line);
    if (body.empty()) continue;
    if (line.find('\t') != std::string::npos) fail("tab character (YAML indents with spaces)");
    const bool indented = std::isspace(static_cast<unsigned char>(line[0]));
    if (!indented) {
      if (body != "places:") fail("expected 'places:', got '" + body + "'");
      if (seen_header) fail("second 'places:' key");
      seen_header = true;
      continue;
    }
    if (!seen_header) fail("indented entry before 'places:'");
    const std::size_t colon = body.find(':');
    if (colon == std::string::npos) fail("expected 'Name: [x, y, yaw]', got '" + body + "'");
    const std::string name = trim(body.substr(0, colon));
    const std::string value = trim(body.substr(colon + 1));
    if (!validName(name))
      fail("bad place name '" + name + "' (letters, digits, '_', starting with a letter)");
    if (places.count(name)) fail("place '" + name + "' defined twice");
    if (value.size() < 2 || value.front() != '[' || value.back() != ']')
      fail("place '" + name + "': expected [x, y, yaw], got '" + value + "'");
    std::vector<double> numbers;
    std::istringstream items(value.substr(1, value.size() - 2));
    std::string item;
    while (std::getline(items, item, ',')) {
      double v = 0.0;
      const std::string t = trim(item);
      if (!parseDouble(t, v) || !std::isfinite(v))
        fail("place '" + name + "': '" + t + "' is not a finite number");
      numbers.push_back(v);
    }
    if (numbers.size() != 3)
      fail("place '" + name + "': expected 3 numbers [x, y, yaw], got " +
           std::to_string(numbers.size()));
    places[name] = core::Pose2(numbers[0], numbers[1], numbers[2]);
  }
  if (!seen_header) {
    line_no = std::max(line_no, 1);
    fail("no 'places:' key");
  }
  return places;
}

Places readPlaces(const std::string& path) { return parsePlaces(readFileBytes(path), path); }

bool isValidPlaceName(const std::string& name) { return validName(name); }

std::string formatPlaces(const Places& places) {
  std::string out = "# Named places in the map frame (m, rad)\nplaces:\n";
  for (const auto& [name, pose] : places)
    out += "  " + name + ": [" + formatDouble(pose.x) + ", " + formatDouble(pose.y) + ", " +
           formatDouble(pose.yaw) + "]\n";
  return out;
}

void writePlaces(const std::string& path, const Places& places) {
  writeFileAtomically(path, formatPlaces(places));
}

}  // namespace sparse_nav::io
