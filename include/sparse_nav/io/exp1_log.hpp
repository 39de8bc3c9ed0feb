#pragma once
// CoreSLAM / BreezySLAM logs (examples/exp1.dat): Hokuyo URG-04LX scans with wheel encoder ticks.
//
// One line per scan, 707 whitespace-separated numbers:
//   timestamp_us  ?  left_ticks  right_ticks  <20 other sensor fields>  <682 ranges in mm>  <x>
// The last field is ignored, as BreezySLAM's mines.py does (it looks like a 683rd reading).
//
// Scan: beam j of the 682 is URG-04LX step 44 + j, at (step - 384) * 2*pi/1024 (the sensor's
//   protocol geometry: 1024 steps a turn, step 384 straight ahead, steps 44..725 measured, about
//   240 degrees; BreezySLAM spreads the beams evenly over exactly 240 degrees instead, which
//   differs by less than 0.5 degree). The first and last kExp1DetectionMargin beams are dropped
//   (BreezySLAM's URG04LX(70, 145) does not use them either), so a scan holds 542 beams.
//   Ranges mm -> m; 0 means no return and becomes range_max. Readings of 1..19 mm are URG error
//   codes; range_min = 0.02 m leaves them to the SLAM's filter. range_max = 5.6 m (URG-04LX).
//   stamp = timestamp_us * 1e-6 (not shifted to start at zero). laser_in_base = (0.145, 0, 0).
// Odometry: differential drive integrated from the tick differences, starting at (0, 0, 0):
//   a tick is 2*pi*77 mm / 2000 of wheel travel, the wheels are 2 * 165 mm apart; the left wheel
//   is field 3, the right wheel field 4, and ticks grow when the robot drives forward.
//
// Errors (core::InputError "exp1.dat:12: ..."): a field count other than 707, non-numbers, and
// timestamps or ticks that are not integers.

#include <memory>
#include <string_view>

#include "sparse_nav/io/line_source.hpp"
#include "sparse_nav/io/log_reader.hpp"

namespace sparse_nav::io {

inline constexpr std::size_t kExp1Fields = 707;
inline constexpr std::size_t kExp1FirstRange = 24;  ///< 0-based field index of the first range
inline constexpr std::size_t kExp1Beams = 682;
inline constexpr std::size_t kExp1DetectionMargin = 70;
inline constexpr double kExp1WheelRadius = 0.077;  ///< metres
inline constexpr double kExp1HalfAxle = 0.165;     ///< metres
inline constexpr double kExp1TicksPerRevolution = 2000.0;
inline constexpr double kExp1LaserX = 0.145;  ///< laser ahead of the axle, metres
inline constexpr double kExp1RangeMin = 0.02;
inline constexpr double kExp1RangeMax = 5.6;

/// True if the first non-comment line of a log looks like exp1.dat: an integer first field and
/// at least 600 numeric fields.
bool looksLikeExp1(std::string_view first_content_line);

/// A reader over `lines` (already rewound to the start).
std::unique_ptr<LogReader> makeExp1Reader(std::unique_ptr<LineSource> lines);

}  // namespace sparse_nav::io
