#pragma once
// Lockstep between the simulator's clock and the estimator that consumes its scans. Without it,
// a simulator running at N x real time on a loaded machine keeps its clock going while the SLAM
// is still on an older scan: the planner and the controller then act on a pose that is several
// sim-scans old, and what a benchmark measures depends on the machine's load. With it, the clock
// stops at each scan until the estimate for that scan is published (or `timeout_s` of wall time
// passes: then the gate runs free, counted, until the estimator answers again, so a dead or
// map-less SLAM slows nothing down for ever). With a lag of one scan the clock runs on after a
// scan and stops only where the next scan is due, until the last one is answered: the estimate
// is then at most one scan period old (as on a robot whose SLAM takes up to a scan period), and
// the estimator's work overlaps the simulation's instead of adding to it. Time is the caller's
// (wall seconds, sim stamps); no clock is read here, so the rule is testable without waiting.

#include <cstddef>

namespace sparse_nav::core::sim {

class LockstepGate {
 public:
  /// `timeout_s`: wall seconds to wait for an answer before running free (> 0). `lag_scans`:
  /// 0 (the clock stops at each scan until it is answered) or 1 (it stops where the next scan is
  /// due until the last one is answered).
  explicit LockstepGate(double timeout_s, int lag_scans = 0);

  /// A scan stamped `stamp` (sim s) went out at wall time `wall_s`: it awaits its answer; with
  /// lag 0 the clock waits for it now (unless running free after a timeout).
  void scanPublished(double stamp, double wall_s);
  /// The next step would publish a scan (wall time `wall_s`): with lag 1 the clock waits here
  /// while the last scan is unanswered. No effect with lag 0 (it waited at the scan itself).
  void nextScanDue(double wall_s);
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
  void startWaiting(double wall_s);

  double timeout_s_;
  int lag_scans_;
  bool pending_ = false;  ///< a published scan is not answered yet
  bool waiting_ = false, free_ = false;
  double awaited_stamp_ = 0.0, since_ = 0.0;
  std::size_t waits_ = 0, timeouts_ = 0;
  double waited_s_ = 0.0;
};

}  // namespace sparse_nav::core::sim
