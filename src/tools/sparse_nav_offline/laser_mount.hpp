#pragma once
// --laser-mount: where the laser sits on the robot (laser_mount_calibration.hpp says why it
// matters). log: the log's own mounting (PARAM robot_frontlaser_offset, the ROBOTLASER1 laser
// pose, none = the odometry's reference point); X,Y,YAW: this mounting instead; estimate: fit it
// from a first front-end pass's registrations against the odometry, then map with it.

#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/slam/laser_mount_calibration.hpp"
#include "sparse_nav/io/json_writer.hpp"

namespace sparse_nav::offline {

struct LaserMountOption {
  enum class Mode { kLog, kGiven, kEstimate };
  Mode mode = Mode::kLog;
  core::Pose2 given;  ///< kGiven
};

/// Parses "log", "estimate" or "X,Y,YAW" (metres, radians); UsageError otherwise.
LaserMountOption parseLaserMount(const std::string& value);

/// What a front-end pass says about the mounting: the fit over its consecutive registered scans.
struct MountEvidence {
  std::vector<core::Pose2> odometry;  ///< per scan (only scans with odometry)
  std::vector<core::Pose2> poses;     ///< the front end's base pose per such scan
  std::vector<bool> registered;       ///< per such scan
  std::optional<core::Pose2> mount;   ///< the mounting the pass used (the first scan's)
  core::LaserMountFit fit(const core::LaserMountFitConfig& config = {}) const;
};

/// The fit is clear evidence that the mounting used is wrong: it moves the laser by more than
/// 0.1 m or 5 degrees and halves the mean step residual.
bool mountLooksWrong(const core::LaserMountFit& fit, const core::Pose2& used);

/// stats.json's "laser_mount": the mode, the mounting used, and the fit when there is one.
io::Json laserMountJson(const std::string& mode, const std::optional<core::Pose2>& used,
                        const std::optional<core::LaserMountFit>& fit);

}  // namespace sparse_nav::offline
