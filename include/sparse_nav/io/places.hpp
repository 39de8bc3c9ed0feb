#pragma once
// Named places ("Fridge", "FrontDoor") in the map frame, from a small YAML file that is also
// what the ROS planner `rosparam load`s:
//
//   # Named places in the map frame (m, rad)
//   places:
//     FrontDoor: [1.0, 0.5, 0.0]
//     Fridge: [6.2, 3.1, 1.57]
//
// The reader is strict, not a YAML parser: exactly this shape (a `places:` line, then one
// indented `Name: [x, y, yaw]` per line; comments and blank lines anywhere), names that are ROS
// graph-name tokens ([A-Za-z][A-Za-z0-9_]*), unique, finite numbers. Anything else is an error
// naming file:line, so a typo never silently moves the robot to (0, 0).

#include <map>
#include <string>

#include "sparse_nav/core/common/pose2.hpp"

namespace sparse_nav::io {

using Places = std::map<std::string, core::Pose2>;

/// Parses `text`; `name_for_errors` prefixes messages ("places.yaml:3: ..."). Throws
/// core::InputError.
Places parsePlaces(const std::string& text, const std::string& name_for_errors);
/// Reads and parses `path`. Throws core::InputError.
Places readPlaces(const std::string& path);
/// True when `name` may be a place's name ([A-Za-z][A-Za-z0-9_]*).
bool isValidPlaceName(const std::string& name);
/// The file text for `places` (the format above, full precision: parsePlaces gives them back).
std::string formatPlaces(const Places& places);
/// Writes formatPlaces(places) to `path` atomically (io/atomic_file.hpp): a reader sees the old
/// file or the new one, never half of it. Throws core::InputError when it cannot be written.
void writePlaces(const std::string& path, const Places& places);

}  // namespace sparse_nav::io
