// The Slam's health verdict (core/slam/slam_health.hpp): each rule raises its level, the worst
// wins and leads the summary, and warnings about the past expire.
#include "sparse_nav/core/slam/slam_health.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace sparse_nav::core;

namespace {

using Status = ScanUpdate::Status;

std::string valueOf(const HealthReport& r, const std::string& key) {
  for (const auto& [k, v] : r.values)
    if (k == key) return v;
  return "(missing)";
}

/// `n` registered scans at 10 Hz from t0.
void feedRegistered(SlamHealth& h, double t0, int n) {
  for (int i = 0; i < n; ++i)
    h.recordScan(t0 + 0.1 * i, Status::kRegistered, TrackingState::kTracking);
}

}  // namespace

TEST(SlamHealth, TrackingAtTenHertzIsOk) {
  SlamHealth h;
  feedRegistered(h, 0.0, 50);
  SlamHealthContext c;
  c.map_points = 1234;
  const HealthReport r = h.assess(5.0, c);
  EXPECT_EQ(r.level, HealthLevel::kOk);
  EXPECT_EQ(r.summary, "tracking, mapping");
  EXPECT_EQ(valueOf(r, "scan rate (Hz)"), "10.0");
  EXPECT_EQ(valueOf(r, "map points"), "1234");
  EXPECT_EQ(valueOf(r, "state"), "tracking");
}

TEST(SlamHealth, NoScanYetAndStaleScansWarn) {
  SlamHealth h;
  HealthReport r = h.assess(1.0, SlamHealthContext{});
  EXPECT_EQ(r.level, HealthLevel::kWarn);
  EXPECT_EQ(r.summary, "no scan yet");
  feedRegistered(h, 0.0, 10);  // last at 0.9 s
  EXPECT_EQ(h.assess(2.8, SlamHealthContext{}).level, HealthLevel::kOk);
  r = h.assess(3.5, SlamHealthContext{});  // 2.6 s > stale_after 2 s
  EXPECT_EQ(r.level, HealthLevel::kWarn);
  EXPECT_EQ(r.summary, "no scan for 2.6 s");
}

TEST(SlamHealth, LostIsAnErrorAndCountsItsScans) {
  SlamHealth h;
  feedRegistered(h, 0.0, 20);
  for (int i = 0; i < 3; ++i)
    h.recordScan(2.0 + 0.1 * i, Status::kRejected, TrackingState::kTracking);
  for (int i = 0; i < 4; ++i) h.recordScan(2.3 + 0.1 * i, Status::kRejected, TrackingState::kLost);
  SlamHealthContext c;
  c.tracking = TrackingState::kLost;
  const HealthReport r = h.assess(2.7, c);
  EXPECT_EQ(r.level, HealthLevel::kError);
  // The error leads; the rejection rate (7 of 27) follows as a warning.
  EXPECT_EQ(r.summary.rfind("lost for 4 scans: not mapping, relocalizing", 0), 0u) << r.summary;
  EXPECT_NE(r.summary.find("26 % of the last 27 scans not registered (7 rejected, 0 too few"),
            std::string::npos)
      << r.summary;
  // Relocalized: a warning until the next scans confirm it; tracking again: OK.
  h.recordScan(2.8, Status::kRegistered, TrackingState::kRelocalizing);
  c.tracking = TrackingState::kRelocalizing;
  EXPECT_EQ(h.assess(2.8, c).level, HealthLevel::kWarn);
  h.restart();  // e.g. ~reset: the window starts again
  h.recordScan(2.9, Status::kRegistered, TrackingState::kTracking);
  c.tracking = TrackingState::kTracking;
  EXPECT_EQ(h.assess(2.9, c).level, HealthLevel::kOk);
}

TEST(SlamHealth, RejectionRateAboveTheThresholdWarns) {
  SlamHealthConfig config;
  config.window = 20;
  config.rejection_warn = 0.1;
  SlamHealth h(config);
  feedRegistered(h, 0.0, 18);
  h.recordScan(1.8, Status::kRejected, TrackingState::kTracking);
  h.recordScan(1.9, Status::kTooFewPoints, TrackingState::kTracking);
  EXPECT_EQ(h.assess(2.0, SlamHealthContext{}).level, HealthLevel::kOk);  // 2 of 20 = 0.1
  h.recordScan(2.0, Status::kRejected, TrackingState::kTracking);         // 3 of the last 20
  const HealthReport r = h.assess(2.0, SlamHealthContext{});
  EXPECT_EQ(r.level, HealthLevel::kWarn);
  EXPECT_EQ(r.summary, "15 % of the last 20 scans not registered (2 rejected, 1 too few points)");
  // The window slides: 20 registered scans later it is OK again.
  feedRegistered(h, 2.1, 20);
  EXPECT_EQ(h.assess(4.1, SlamHealthContext{}).level, HealthLevel::kOk);
}

TEST(SlamHealth, DroppedCloudsAndExceptionsWarnWhileRecent) {
  SlamHealth h;  // recent = 10 s
  feedRegistered(h, 0.0, 10);
  h.recordDropped(0.5, DroppedCloud::kNoOdometry);
  h.recordDropped(0.6, DroppedCloud::kNoOdometry);
  SlamHealthContext c;
  c.callback_exceptions = 1;
  HealthReport r = h.assess(0.9, c);
  EXPECT_EQ(r.level, HealthLevel::kWarn);
  EXPECT_NE(r.summary.find("2 clouds without odometry (tf) dropped"), std::string::npos);
  EXPECT_NE(r.summary.find("1 callback exceptions caught"), std::string::npos);
  // 10 s later, scans going on: both are history (counted in the values, no longer a warning).
  feedRegistered(h, 1.0, 110);
  r = h.assess(12.0, c);
  EXPECT_EQ(r.level, HealthLevel::kOk) << r.summary;
  EXPECT_EQ(valueOf(r, "clouds without odometry (tf)"), "2");
  EXPECT_EQ(valueOf(r, "callback exceptions"), "1");
  c.callback_exceptions = 2;  // a new one warns again
  EXPECT_EQ(h.assess(12.1, c).level, HealthLevel::kWarn);
}

TEST(SlamHealth, LocalizationWaitingForAMap) {
  SlamHealth h;
  SlamHealthContext c;
  c.mapping = false;
  c.waiting_for_map = true;
  const HealthReport r = h.assess(1.0, c);
  EXPECT_EQ(r.level, HealthLevel::kWarn);
  EXPECT_EQ(r.summary, "localization without a map: call ~load_map or set ~map_file");
  feedRegistered(h, 1.0, 5);
  c.waiting_for_map = false;
  EXPECT_EQ(h.assess(1.5, c).summary, "tracking, localizing");
}

TEST(SlamHealth, ConfigIsValidated) {
  EXPECT_EQ(SlamHealthConfig().validate(), "");
  SlamHealthConfig c;
  c.window = 1;
  EXPECT_NE(c.validate(), "");
  c = SlamHealthConfig();
  c.rejection_warn = 0.0;
  EXPECT_NE(c.validate(), "");
  c = SlamHealthConfig();
  c.stale_after = -1.0;
  EXPECT_NE(c.validate(), "");
  c = SlamHealthConfig();
  c.recent = std::nan("");
  EXPECT_NE(c.validate(), "");
}
