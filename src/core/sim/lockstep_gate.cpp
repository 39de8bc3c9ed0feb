#include "sparse_nav/core/sim/lockstep_gate.hpp"

#include <cmath>
#include <stdexcept>

namespace sparse_nav::core::sim {

LockstepGate::LockstepGate(double timeout_s, int lag_scans)
    : timeout_s_(timeout_s), lag_scans_(lag_scans) {
  if (!(std::isfinite(timeout_s) && timeout_s > 0.0))
    throw std::invalid_argument("lockstep timeout must be > 0 s");
  if (lag_scans != 0 && lag_scans != 1)
    throw std::invalid_argument("lockstep lag must be 0 or 1 scans");
}

void LockstepGate::startWaiting(double wall_s) {
  waiting_ = true;
  since_ = wall_s;
  ++waits_;
}

void LockstepGate::scanPublished(double stamp, double wall_s) {
  if (free_) return;
  pending_ = true;
  awaited_stamp_ = stamp;
  if (lag_scans_ == 0) startWaiting(wall_s);
}

void LockstepGate::nextScanDue(double wall_s) {
  if (lag_scans_ == 1 && pending_ && !waiting_ && !free_) startWaiting(wall_s);
}

void LockstepGate::answered(double stamp, double wall_s) {
  free_ = false;
  // Stamps are the scan's own (the estimator copies them), so equality is exact; the tolerance
  // only guards a round trip through another representation.
  if (pending_ && stamp >= awaited_stamp_ - 1e-6) {
    pending_ = false;
    if (waiting_) {
      waiting_ = false;
      waited_s_ += wall_s - since_;
    }
  }
}

bool LockstepGate::mayStep(double wall_s) {
  if (!waiting_) return true;
  if (wall_s - since_ < timeout_s_) return false;
  waiting_ = false;
  pending_ = false;
  free_ = true;
  ++timeouts_;
  waited_s_ += wall_s - since_;
  return true;
}

}  // namespace sparse_nav::core::sim
