#pragma once
// Lockstep between the simulator's clock and the estimator that consumes its scans. Without it,
// a simulator running at N x real time on a loaded machine keeps its clock going while the SLAM
// is still on an older scan: the planner and the controller then act on a pose that is several
// sim-scans old, and what a benchmark measures depends on the machine's load. With it, the clock
// stops at each scan until the estimate for that scan is published (or `timeout_s` of wall time
// passes: then the gate runs free, counted, until the estimator answers again, so a dead or
// map-less SLAM slows nothing down for ever). Time is the caller's (wall seconds, sim stamps);
// no clock is read here, so the rule is testable without waiting.

#include <cstddef>

namespace sparse_nav::core::sim {

class LockstepGate {
 public:
  /// `timeout_s`: wall seconds to wait for an answer before running free (> 0).
  explicit LockstepGate(double timeout_s);

  /// A scan stamped `stamp` (sim s) went out at wall time `wall_s`: the clock waits for its
  /// answer (unless running free after a timeout).
  void scanPublished(double stamp, double wall_s);
  /// An estimate stamped `stamp` arrived at `wall_s`: the wait ends when it answers the awaited
  /// scan (stamp at or after it); any answer ends running free.
  void answered(double stamp, double wall_s);
  /// Whether the clock may advance at wall time `wall_s` (false while a scan waits for its
  /// answer and the timeout has not passed).
  bool mayStep(double wall_s);

  bool waiting() const { return waiting_; }
  bool runningFree() const { return free_; }
  std::size_t waits() const { return waits_; }        ///< scans that waited for their answer
  std::size_t timeouts() const { return timeouts_; }  ///< waits given up after timeout_s
  double waitedSeconds() const { return waited_s_; }  ///< wall time the clock stood still

 private:
  double timeout_s_;
  bool waiting_ = false, free_ = false;
  double awaited_stamp_ = 0.0, since_ = 0.0;
  std::size_t waits_ = 0, timeouts_ = 0;
  double waited_s_ = 0.0;
};

}  // namespace sparse_nav::core::sim
