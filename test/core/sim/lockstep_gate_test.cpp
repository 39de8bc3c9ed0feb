// The simulator's lockstep rule: the clock stops at a scan (lag 0) or where the next scan is due
// (lag 1) until the scan's estimate arrives, gives up after the timeout and then runs free until
// the estimator answers again.
#include <gtest/gtest.h>

#include <stdexcept>

#include "sparse_nav/core/sim/lockstep_gate.hpp"

namespace sparse_nav::core::sim {
namespace {

TEST(LockstepGate, WaitsForTheAnswerToTheScan) {
  LockstepGate gate(1.0);
  EXPECT_TRUE(gate.mayStep(0.0));
  gate.scanPublished(10.1, 0.0);
  EXPECT_FALSE(gate.mayStep(0.01));
  gate.answered(10.0, 0.02);  // an older scan's estimate does not release it
  EXPECT_FALSE(gate.mayStep(0.03));
  gate.answered(10.1, 0.05);
  EXPECT_TRUE(gate.mayStep(0.05));
  EXPECT_EQ(gate.waits(), 1u);
  EXPECT_EQ(gate.timeouts(), 0u);
  EXPECT_NEAR(gate.waitedSeconds(), 0.05, 1e-12);
}

TEST(LockstepGate, ALaterAnswerAlsoReleases) {
  LockstepGate gate(1.0);
  gate.scanPublished(5.0, 0.0);
  gate.answered(5.2, 0.1);  // the estimator skipped to a newer scan
  EXPECT_TRUE(gate.mayStep(0.1));
}

TEST(LockstepGate, RunsFreeAfterATimeoutUntilTheNextAnswer) {
  LockstepGate gate(0.5);
  gate.scanPublished(1.0, 0.0);
  EXPECT_FALSE(gate.mayStep(0.49));
  EXPECT_TRUE(gate.mayStep(0.51));
  EXPECT_EQ(gate.timeouts(), 1u);
  EXPECT_TRUE(gate.runningFree());
  gate.scanPublished(1.1, 0.6);  // free: no wait
  EXPECT_TRUE(gate.mayStep(0.6));
  EXPECT_EQ(gate.waits(), 1u);
  gate.answered(1.1, 0.7);  // the estimator is back: lockstep again
  EXPECT_FALSE(gate.runningFree());
  gate.scanPublished(1.2, 0.8);
  EXPECT_FALSE(gate.mayStep(0.81));
  EXPECT_EQ(gate.waits(), 2u);
}

TEST(LockstepGate, RefusesANonPositiveTimeoutAndALagOtherThanZeroOrOne) {
  EXPECT_THROW(LockstepGate(0.0), std::invalid_argument);
  EXPECT_THROW(LockstepGate(-1.0), std::invalid_argument);
  EXPECT_THROW(LockstepGate(1.0, 2), std::invalid_argument);
  EXPECT_THROW(LockstepGate(1.0, -1), std::invalid_argument);
}

TEST(LockstepGate, WithLagOneTheClockRunsOnAndStopsWhereTheNextScanIsDue) {
  LockstepGate gate(1.0, 1);
  gate.scanPublished(10.0, 0.0);
  EXPECT_TRUE(gate.mayStep(0.001));  // the steps between the scans go on
  EXPECT_FALSE(gate.waiting());
  gate.nextScanDue(0.004);
  EXPECT_TRUE(gate.waiting());
  EXPECT_FALSE(gate.mayStep(0.005));
  gate.answered(9.9, 0.005);  // an older scan's estimate does not release it
  EXPECT_FALSE(gate.mayStep(0.005));
  gate.answered(10.0, 0.006);
  EXPECT_TRUE(gate.mayStep(0.006));
  EXPECT_EQ(gate.waits(), 1u);
  EXPECT_NEAR(gate.waitedSeconds(), 0.002, 1e-12);
}

TEST(LockstepGate, WithLagOneAnAnswerBeforeTheNextScanCostsNoWait) {
  LockstepGate gate(1.0, 1);
  gate.scanPublished(10.0, 0.0);
  gate.answered(10.0, 0.002);
  gate.nextScanDue(0.004);
  EXPECT_FALSE(gate.waiting());
  EXPECT_TRUE(gate.mayStep(0.004));
  EXPECT_EQ(gate.waits(), 0u);
}

TEST(LockstepGate, WithLagOneAnUnansweredScanTimesOutFromWhereTheClockStopped) {
  LockstepGate gate(0.5, 1);
  gate.scanPublished(1.0, 0.0);
  gate.nextScanDue(0.1);
  EXPECT_FALSE(gate.mayStep(0.59));
  EXPECT_TRUE(gate.mayStep(0.61));
  EXPECT_TRUE(gate.runningFree());
  EXPECT_EQ(gate.timeouts(), 1u);
  gate.scanPublished(1.1, 0.7);  // free: nothing awaited
  gate.nextScanDue(0.8);
  EXPECT_TRUE(gate.mayStep(0.8));
}

}  // namespace
}  // namespace sparse_nav::core::sim
