#include "laser_mount.hpp"

#include <cmath>
#include <cstdio>

#include "args.hpp"

namespace sparse_nav::offline {

LaserMountOption parseLaserMount(const std::string& value) {
  LaserMountOption o;
  if (value == "log") return o;
  if (value == "estimate") {
    o.mode = LaserMountOption::Mode::kEstimate;
    return o;
  }
  double v[3];
  char tail = 0;
  if (std::sscanf(value.c_str(), "%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &tail) != 3 ||
      !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
    throw UsageError("--laser-mount needs log, estimate or X,Y,YAW (m, m, rad), got '" + value +
                     "'");
  o.mode = LaserMountOption::Mode::kGiven;
  o.given = core::Pose2(v[0], v[1], v[2]);
  return o;
}

core::LaserMountFit MountEvidence::fit(const core::LaserMountFitConfig& config) const {
  const core::Pose2 used = mount.value_or(core::Pose2());
  return core::fitLaserMount(core::laserMountSteps(poses, odometry, registered, used), used,
                             config);
}

bool mountLooksWrong(const core::LaserMountFit& fit, const core::Pose2& used) {
  if (!fit.ok) return false;
  const core::Pose2 d = core::Pose2::between(used, fit.mount);
  const bool moved = d.translation().norm() > 0.1 || std::abs(d.yaw) > 5.0 * M_PI / 180.0;
  return moved && fit.residual_m < 0.5 * fit.residual_assumed_m;
}

io::Json laserMountJson(const std::string& mode, const std::optional<core::Pose2>& used,
                        const std::optional<core::LaserMountFit>& fit) {
  io::Json j = io::Json::object();
  j["mode"] = mode;
  if (used) {
    j["x"] = used->x;
    j["y"] = used->y;
    j["yaw"] = used->yaw;
  }
  if (fit) {
    io::Json f = io::Json::object();
    f["ok"] = fit->ok;
    if (!fit->ok) f["reason"] = fit->reason;
    if (fit->ok) {
      f["x"] = fit->mount.x;
      f["y"] = fit->mount.y;
      f["yaw"] = fit->mount.yaw;
      f["residual_m"] = fit->residual_m;
      f["residual_used_mount_m"] = fit->residual_assumed_m;
    }
    f["steps"] = fit->steps;
    f["steps_used"] = fit->used;
    f["turn_squared_rad2"] = fit->turn_squared;
    j["fit"] = f;
  }
  return j;
}

}  // namespace sparse_nav::offline
