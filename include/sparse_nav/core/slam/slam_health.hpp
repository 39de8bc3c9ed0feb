#pragma once
// The Slam's health as one verdict a person can read: tracking / lost / relocalizing, the scan
// rate, the rejection rate of the recent scans, dropped input, caught exceptions, the map size.
// The Slam nodelet publishes it on /diagnostics (diagnostic_updater); the rules live here,
// ROS-free, so that they are tested without a roscore (test/core/slam/slam_health_test.cpp).
//
// Levels, the worst rule wins:
//   ERROR  lost (the front end's rule: lost_after rejections in a row; nothing is mapped)
//   WARN   relocalized and confirming; no scan for stale_after s (or none yet); more than
//          rejection_warn of the last `window` scans rejected or with too few points; clouds
//          dropped (wrong frame, no odometry, no map) or a callback exception caught within the
//          last `recent` s; localization mode still waiting for a map
//   OK     tracking

#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>
#include <utility>
#include <vector>

#include "sparse_nav/core/slam/mapper.hpp"

namespace sparse_nav::core {

struct SlamHealthConfig {
  int window = 50;              ///< recent scans the rejection and scan rates are taken over
  double rejection_warn = 0.1;  ///< fraction of the window not registered that warns
  double stale_after = 2.0;     ///< s without a scan that warns
  double recent = 10.0;         ///< s a dropped cloud or a caught exception keeps the warning
  std::string validate() const;
};

/// The levels of diagnostic_msgs/DiagnosticStatus, in the same order (OK 0 ... STALE 3).
enum class HealthLevel : std::uint8_t { kOk = 0, kWarn = 1, kError = 2, kStale = 3 };
const char* toString(HealthLevel level);

struct HealthReport {
  HealthLevel level = HealthLevel::kOk;
  std::string summary;  ///< one line: the worst problems, or "tracking"
  std::vector<std::pair<std::string, std::string>> values;  ///< key, value (units in the key)
};

/// What the caller knows at assessment time (copied under its lock).
struct SlamHealthContext {
  bool mapping = true;           ///< mapping mode (false: localization)
  bool waiting_for_map = false;  ///< localization without a map yet
  TrackingState tracking = TrackingState::kTracking;
  MapperCounters counters;     ///< the Mapper's totals since its start (or last reset)
  std::size_t time_jumps = 0;  ///< stamps that went back (a bag restarted)
  std::size_t map_points = 0;
  std::uint64_t callback_exceptions = 0;  ///< total caught by the nodelet's guard
};

enum class DroppedCloud : std::uint8_t { kBadCloud, kNoOdometry, kNoMap };

class SlamHealth {
 public:
  explicit SlamHealth(const SlamHealthConfig& config = SlamHealthConfig());

  const SlamHealthConfig& config() const { return config_; }
  /// One processed scan at time `now` (s, one monotonic clock for every call): its status, the
  /// tracking state after it and its registration time (ms).
  void recordScan(double now, ScanUpdate::Status status, TrackingState tracking, double ms = 0.0);
  /// A cloud that never reached the Mapper; returns how many of that kind so far.
  std::size_t recordDropped(double now, DroppedCloud why);
  /// The map was reset or replaced: the window starts again (the totals stay).
  void restart();
  /// The verdict at `now`. Not const: it notes when the exception count last grew.
  HealthReport assess(double now, const SlamHealthContext& context);

 private:
  struct Outcome {
    double time;
    ScanUpdate::Status status;
    double ms;
  };
  SlamHealthConfig config_;
  std::deque<Outcome> window_;  ///< the newest config_.window scans
  bool any_scan_ = false;
  std::size_t untracked_run_ = 0;  ///< scans in a row that ended lost or relocalizing
  double last_scan_ = 0.0;
  std::size_t dropped_[3] = {0, 0, 0};
  double last_dropped_[3] = {0.0, 0.0, 0.0};
  std::uint64_t exceptions_seen_ = 0;
  double exceptions_grew_at_ = 0.0;
};

}  // namespace sparse_nav::core
