// Kinematic closed-loop benchmark of the two-stage controller: a grid of start poses (rings of
// radii around each goal x bearings x headings) on an ideal unicycle at the controller rate,
// each along a straight path to the goal. Prints how many reach the goal pose within the
// tolerances, the time to goal, the largest |v|, |w|, |dv/dt|, |dw/dt| seen against the limits,
// and the stage-2 oscillation count (sign changes of w after the switch).
//
//   build/bin/controller_kinematic [--rate 20]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "sparse_nav/core/control/kinematic_rollout.hpp"

using namespace sparse_nav::core;
using namespace sparse_nav::core::control;

namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * (v.size() - 1) + 0.5)];
}

}  // namespace

int main(int argc, char** argv) {
  double rate = 20.0;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--rate") == 0) rate = std::atof(argv[i + 1]);
  const double period = 1.0 / rate;
  const TwoStageControllerConfig config;
  const std::vector<Pose2> goals = {{0.0, 0.0, 0.0}, {3.0, -2.0, 2.2}};
  const std::vector<double> radii = {0.05, 0.2, 0.4, 0.7, 1.0, 2.0, 4.0};
  const int bearings = 12, headings = 12;

  std::printf(
      "controller_kinematic: rate %.0f Hz, %zu goals x %zu radii x %d bearings x %d "
      "headings\n",
      rate, goals.size(), radii.size(), bearings, headings);
  std::printf(
      "limits: v %.2f (reverse %.2f) m/s, w %.2f rad/s, a %.2f m/s^2, alpha %.2f "
      "rad/s^2; tolerances %.2f m, %.1f deg\n\n",
      config.limits.max_linear_velocity, config.limits.max_reverse_velocity,
      config.limits.max_angular_velocity, config.limits.max_linear_acceleration,
      config.limits.max_angular_acceleration, config.xy_tolerance,
      config.yaw_tolerance * 180.0 / M_PI);
  std::printf(
      "| radius m | runs | reached | time median / max s | max xy err m | max yaw err "
      "deg | max |v| | max |w| | max |a| | max |alpha| | reverse runs | stage-2 w sign "
      "changes median / max |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  const auto wall_start = std::chrono::steady_clock::now();
  int total = 0, total_reached = 0;
  double all_v = 0, all_w = 0, all_a = 0, all_alpha = 0;
  for (double radius : radii) {
    int runs = 0, reached = 0, reverse_runs = 0;
    std::vector<double> times, sign_changes;
    double max_xy = 0, max_yaw = 0, max_v = 0, max_w = 0, max_a = 0, max_alpha = 0;
    for (const Pose2& goal : goals) {
      for (int b = 0; b < bearings; ++b) {
        const double bearing = 2.0 * M_PI * b / bearings;
        for (int h = 0; h < headings; ++h) {
          const Pose2 start(goal.x + radius * std::cos(bearing),
                            goal.y + radius * std::sin(bearing), -M_PI + 2.0 * M_PI * h / headings);
          const RolloutResult r =
              rolloutKinematic(config, start, goal, straightPath(start, goal), period, 120.0);
          ++runs;
          if (r.reached) {
            ++reached;
            times.push_back(r.time);
          } else {
            std::printf(
                "  NOT REACHED: start (%.2f, %.2f, %.2f) goal (%.2f, %.2f, %.2f): xy %.3f "
                "yaw %.2f deg\n",
                start.x, start.y, start.yaw, goal.x, goal.y, goal.yaw, r.final_xy_error,
                r.final_yaw_error * 180 / M_PI);
          }
          if (r.used_reverse) ++reverse_runs;
          sign_changes.push_back(r.stage2_w_sign_changes);
          max_xy = std::max(max_xy, r.final_xy_error);
          max_yaw = std::max(max_yaw, std::abs(r.final_yaw_error) * 180.0 / M_PI);
          max_v = std::max(max_v, r.max_abs_v);
          max_w = std::max(max_w, r.max_abs_w);
          max_a = std::max(max_a, r.max_abs_linear_acceleration);
          max_alpha = std::max(max_alpha, r.max_abs_angular_acceleration);
        }
      }
    }
    std::printf(
        "| %.2f | %d | %d | %.2f / %.2f | %.3f | %.2f | %.3f | %.3f | %.3f | %.3f | %d | "
        "%.0f / %.0f |\n",
        radius, runs, reached, percentile(times, 0.5), percentile(times, 1.0), max_xy, max_yaw,
        max_v, max_w, max_a, max_alpha, reverse_runs, percentile(sign_changes, 0.5),
        percentile(sign_changes, 1.0));
    total += runs;
    total_reached += reached;
    all_v = std::max(all_v, max_v);
    all_w = std::max(all_w, max_w);
    all_a = std::max(all_a, max_a);
    all_alpha = std::max(all_alpha, max_alpha);
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const VelocityLimits& l = config.limits;
  const bool within = all_v <= std::max(l.max_linear_velocity, l.max_reverse_velocity) + 1e-9 &&
                      all_w <= l.max_angular_velocity + 1e-9 &&
                      all_a <= l.max_linear_acceleration + 1e-6 &&
                      all_alpha <= l.max_angular_acceleration + 1e-6;
  std::printf("\ntotal: %d of %d reached; limits %s; %.2f s wall for all rollouts\n", total_reached,
              total, within ? "never exceeded" : "EXCEEDED", wall);
  return total_reached == total && within ? 0 : 1;
}
