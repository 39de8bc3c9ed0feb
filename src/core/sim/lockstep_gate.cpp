#include "sparse_nav/core/sim/lockstep_gate.hpp"

#include <cmath>
#include <stdexcept>

namespace sparse_nav::core::sim {

LockstepGate::LockstepGate(double timeout_s) : timeout_s_(timeout_s) {
  if (!(std::isfinite(timeout_s) && timeout_s > 0.0))
    throw std::invalid_argument("lockstep timeout must be > 0 s");
}

void LockstepGate::scanPublished(double stamp, double wall_s) {
  if (free_) return;
  waiting_ = true;
  awaited_stamp_ = stamp;
  since_ = wall_s;
  ++waits_;
}

void LockstepGate::answered(double stamp, double wall_s) {
  free_ = false;
  // Stamps are the scan's own (the estimator copies them), so equality is exact; the tolerance
  // only guards a round trip through another representation.
  if (waiting_ && stamp >= awaited_stamp_ - 1e-6) {
    waiting_ = false;
    waited_s_ += wall_s - since_;
  }
}

bool LockstepGate::mayStep(double wall_s) {
  if (!waiting_) return true;
  if (wall_s - since_ < timeout_s_) return false;
  waiting_ = false;
  free_ = true;
  ++timeouts_;
  waited_s_ += wall_s - since_;
  return true;
}

}  // namespace sparse_nav::core::sim
