#include "simmap_tour.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace sparse_nav::offline {
namespace {

namespace ctl = core::control;

constexpr double kPhysicsStep = 0.01;  // s
constexpr int kControlEvery = 5;       // 20 Hz
constexpr int kScanEvery = 10;         // 10 Hz
constexpr int kOdomEvery = 2;          // 50 Hz
/// The simulated base's footprint (m); the planner plans with TourConfig::robot_radius.
constexpr double kBaseRadius = 0.2;

core::sim::DiffDriveConfig baseConfig() {
  core::sim::DiffDriveConfig c;
  c.robot_radius = kBaseRadius;
  return c;
}

/// The robot's own navigation behaviour (safety stop, replanning, recoveries, supervision), as
/// the Controller nodelet runs it with config/controller.yaml's defaults.
ctl::NavigationExecutorConfig navigationConfig(double robot_radius) {
  ctl::NavigationExecutorConfig c;
  c.controller.nominal_period = kControlEvery * kPhysicsStep;
  c.safety.robot_radius = robot_radius;
  c.safety.max_deceleration = c.controller.limits.max_linear_acceleration;
  c.control_rate = 1.0 / (kControlEvery * kPhysicsStep);
  c.recovery.clear_obstacles = false;  // the planner here has no live obstacles
  return c;
}

Eigen::Vector2d roomiestPointAround(const core::VoronoiPlanner& planner, const core::FreeMask& free,
                                    const Eigen::Vector2d& here, double step) {
  Eigen::Vector2d best = here;
  for (int k = 0; k < 16; ++k) {
    const Eigen::Vector2d c =
        here + step * Eigen::Vector2d(std::cos(k * M_PI / 8.0), std::sin(k * M_PI / 8.0));
    if (free.isFree(c) && planner.clearanceAt(c) > planner.clearanceAt(best)) best = c;
  }
  return best;
}

}  // namespace

TourRobot::TourRobot(const TourConfig& config,
                     std::shared_ptr<const core::sim::OccupancyWorld> world,
                     const core::VoronoiPlanner& planner, const core::FreeMask& free,
                     const core::Pose2& start)
    : config_(config),
      world_(std::move(world)),
      planner_(planner),
      free_(free),
      base_(baseConfig(), world_, start),
      laser_(core::sim::LaserSimConfig{}, config.seed),
      odom_noise_(core::sim::OdometryNoiseConfig{}, config.seed + 1),
      people_contacts_(kBaseRadius),
      executor_(navigationConfig(config.robot_radius)),
      batch_(config.batch_config),
      live_(std::make_unique<core::Mapper>(config.mapper)),
      truth_at_odom_(start) {
  // Walking people (the Simulator nodelet's), seen by the laser and mapped like anything else.
  if (config_.people.count > 0)
    people_ = std::make_unique<core::sim::WalkingPeople>(config_.people, world_,
                                                         start.translation(), kBaseRadius);
  // The map frame is the world frame, so places stay valid. The odometry reading at the start
  // matters: the robot moves before its first scan, and that motion belongs in the first prior.
  live_->setPose(start, odom_);
}

TourLegs TourRobot::run(const std::vector<core::Pose2>& waypoints) {
  TourLegs legs;
  const double radius = config_.robot_radius;
  const double max_speed = executor_.config().controller.limits.max_linear_velocity;
  for (const core::Pose2& waypoint : waypoints) {
    core::PlanResult plan = planner_.plan(base_.pose().translation(), waypoint.translation());
    if (!plan.ok() && planner_.clearanceAt(base_.pose().translation()) < radius + 0.05) {
      // A leg that ended against a wall leaves the robot closer to it than the planner accepts
      // a start: back off to where it has room, then plan again.
      const Eigen::Vector2d here = base_.pose().translation();
      const Eigen::Vector2d best = roomiestPointAround(planner_, free_, here, 0.3);
      ++legs.escapes;
      drive({here, best}, core::Pose2(best.x(), best.y(), base_.pose().yaw), t_ + 20.0);
      plan = planner_.plan(base_.pose().translation(), waypoint.translation());
    }
    if (!plan.ok()) {
      ++legs.failed;
      if (!config_.quiet)
        std::fprintf(stderr, "simmap: leg to (%.2f, %.2f) skipped: %s\n", waypoint.x, waypoint.y,
                     plan.reason.c_str());
      continue;
    }
    // A mapping tour needs no heading at its waypoints (the laser sees all round): arrive in
    // the direction of travel instead of turning on the spot, where scan matching drifts most.
    core::Pose2 goal = waypoint;
    if (plan.path.size() >= 2) {
      const Eigen::Vector2d d = plan.path.back() - plan.path[plan.path.size() - 2];
      goal.yaw = std::atan2(d.y(), d.x());
    }
    const bool reached = drive(plan.path, goal, t_ + 60.0 + 4.0 * plan.length / max_speed);
    reached ? ++legs.reached : ++legs.failed;
    if (!config_.quiet)
      std::fprintf(
          stderr,
          "simmap: leg to (%.2f, %.2f, %.2f): %s at (%.2f, %.2f, %.2f), %llu collisions so far\n",
          goal.x, goal.y, goal.yaw, reached ? "reached" : "NOT reached", base_.pose().x,
          base_.pose().y, base_.pose().yaw, static_cast<unsigned long long>(base_.collisions()));
  }
  return legs;
}

core::Pose2 TourRobot::estimate() const {
  return live_->pose() * core::Pose2::between(odom_at_scan_, odom_);
}

std::vector<ctl::PathPoint> TourRobot::inEstimateFrame(const std::vector<Eigen::Vector2d>& path,
                                                       const core::Pose2& correction) {
  std::vector<ctl::PathPoint> out;
  out.reserve(path.size());
  for (const Eigen::Vector2d& p : path) {
    const Eigen::Vector2d q = correction.transform(p);
    out.push_back({q.x(), q.y()});
  }
  return out;
}

bool TourRobot::drive(const std::vector<Eigen::Vector2d>& path, const core::Pose2& goal,
                      double deadline) {
  // The driver (the tour's planner) knows where the robot truly is, as a user who maps a
  // building sees it; the robot drives on its estimate. A path planned in the world frame would
  // sit off the walls the robot sees by its estimate's error (0.2 m after a corridor slip: the
  // braking corridor then finds the wall at a corner and the leg ends blocked). Planned from
  // the true pose and handed over in the estimate's frame, it is where a map of the robot's
  // own (locally consistent with its estimate, as in the nodelets) would put it.
  const core::Pose2 correction = estimate() * base_.pose().inverse();
  if (const std::string refused =
          executor_.followPath(inEstimateFrame(path, correction), correction * goal, t_);
      !refused.empty()) {
    if (!config_.quiet) std::fprintf(stderr, "simmap: path refused: %s\n", refused.c_str());
    return false;
  }
  reached_ = false;
  while (t_ < deadline && executor_.active()) {
    if (step_ % kControlEvery == 0) control();
    stepWorld();
  }
  if (executor_.active()) {
    executor_.cancel();  // the leg's deadline
    if (!config_.quiet) std::fprintf(stderr, "simmap: leg ended: its deadline passed\n");
  }
  return reached_;
}

void TourRobot::control() {
  // The robot drives on the mapper's estimate plus the odometry since its last scan, as the
  // nodelets do through tf map -> odom -> base_link.
  const core::Pose2 here = estimate();
  executor_.updateVelocity(base_.velocity(), t_);
  ctl::NavigationStep s = executor_.step(t_, here, t_);
  if (s.request_plan && s.outcome == ctl::NavigationOutcome::kNone) {
    // Replanned as drive() plans: from the true pose, handed over in the estimate's frame. The
    // goal stays where the executor has it (moving it would restart the leg's supervision).
    const core::Pose2 correction = here * base_.pose().inverse();
    const core::PlanResult replan = planner_.plan(
        base_.pose().translation(), correction.inverse().transform(executor_.goal().translation()));
    const ctl::NavigationStep answer =
        executor_.planResult(inEstimateFrame(replan.path, correction), replan.reason, t_);
    if (answer.outcome != ctl::NavigationOutcome::kNone) s = answer;
  }
  if (!config_.quiet)
    for (const ctl::NavigationEvent& e : s.events)
      std::fprintf(stderr, "simmap: t=%.1f s at (%.2f, %.2f): %s\n", t_, base_.pose().x,
                   base_.pose().y, e.text.c_str());
  command_ = s.publish ? s.command : ctl::VelocityCommand{0.0, 0.0};
  if (s.outcome != ctl::NavigationOutcome::kNone) {
    reached_ = s.outcome == ctl::NavigationOutcome::kSucceeded;
    if (!reached_ && !config_.quiet)
      std::fprintf(stderr, "simmap: leg ended: %s\n", s.outcome_text.c_str());
  }
}

void TourRobot::stepWorld() {
  base_.step(command_, kPhysicsStep);
  if (people_) {
    people_->step(t_, kPhysicsStep, base_.pose().translation());
    people_contacts_.update(base_.pose(), base_.velocity().v, people_->people(),
                            config_.people.radius);
  }
  t_ += kPhysicsStep;
  ++step_;
  if (step_ % kOdomEvery == 0) {
    odom_ = odom_noise_.apply(odom_, core::Pose2::between(truth_at_odom_, base_.pose()));
    truth_at_odom_ = base_.pose();
  }
  if (step_ % kScanEvery != 0) return;
  const core::LaserScan scan = laser_.scan(
      *world_, base_.pose(), t_, people_ ? people_->discs() : std::vector<core::sim::Disc>{});
  executor_.updateScan(core::scanToPoints(scan, scan_points_config_).points, t_);
  const core::ScanUpdate up = live_->processScan(scan, odom_);
  if (config_.batch) batch_.record(scan, up, odom_, *live_);
  odom_at_scan_ = odom_;
  errors_.push_back((up.pose.translation() - base_.pose().translation()).norm());
  truth_poses_.push_back({t_, base_.pose()});
  online_poses_.push_back({t_, up.pose});
  if (people_) {
    std::vector<Eigen::Vector2d> centres;
    for (const core::sim::Disc& d : people_->discs()) centres.push_back(d.centre);
    people_track_.push_back(std::move(centres));
  }
}

core::BatchPassResult TourRobot::finish() {
  counters_ = live_->counters();
  core::BatchPassResult corrected;
  if (!config_.batch) return corrected;
  // The odometry edges take the front end's noise estimate (one model, one source).
  const core::OdometryNoiseAlphas noise = live_->odometryNoise().odometryOnly(
      config_.mapper.info_floor_xy, config_.mapper.info_floor_yaw);
  live_.reset();  // its map is rebuilt anyway: one map in memory, not two
  corrected = batch_.run(config_.mapper, &noise);
  return corrected;
}

const core::Mapper& TourRobot::finalMap(const core::BatchPassResult& corrected) const {
  return corrected.map ? *corrected.map : *live_;
}

}  // namespace sparse_nav::offline
