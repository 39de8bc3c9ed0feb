#pragma once
// The robot of `simmap`'s mapping tour: the simulator core's differential drive, noisy laser,
// drifting odometry and walking people, the robot's own navigation behaviour
// (core::control::NavigationExecutor, as the Controller nodelet runs it), and the Mapper that
// sees every scan and only the noisy odometry, as the Slam nodelet does.

#include <cstdint>
#include <memory>
#include <vector>

#include "sparse_nav/core/common/scan_points.hpp"
#include "sparse_nav/core/control/navigation_executor.hpp"
#include "sparse_nav/core/planner/voronoi_planner.hpp"
#include "sparse_nav/core/sim/diff_drive_base.hpp"
#include "sparse_nav/core/sim/laser_simulator.hpp"
#include "sparse_nav/core/sim/occupancy_world.hpp"
#include "sparse_nav/core/sim/odometry_noise.hpp"
#include "sparse_nav/core/sim/walking_people.hpp"
#include "sparse_nav/core/slam/backend/batch_pass.hpp"
#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/io/tum.hpp"

namespace sparse_nav::offline {

struct TourConfig {
  double robot_radius = 0.25;  ///< the planner's and the safety stop's (m)
  std::uint64_t seed = 1;      ///< laser and odometry noise
  bool quiet = false;          ///< no progress on stderr
  bool batch = true;           ///< record for the batch loop closure after the tour
  core::MapperConfig mapper;
  core::BatchLoopClosureConfig batch_config;
  core::sim::WalkingPeopleConfig people;  ///< count 0: nobody walks
};

struct TourLegs {
  int reached = 0, failed = 0;
  int escapes = 0;  ///< backing off a wall before a leg could be planned
};

class TourRobot {
 public:
  /// The robot at `start` (map frame = world frame); `planner` plans on the true world.
  TourRobot(const TourConfig& config, std::shared_ptr<const core::sim::OccupancyWorld> world,
            const core::VoronoiPlanner& planner, const core::FreeMask& free,
            const core::Pose2& start);

  /// Plans and drives a leg to each waypoint in turn.
  TourLegs run(const std::vector<core::Pose2>& waypoints);
  /// The batch loop closure of the tour (when config.batch); the live mapper's map is freed
  /// first (one map in memory, not two). Call once, after run().
  core::BatchPassResult finish();
  /// The final map: the batch pass's when it ran, else the live one.
  const core::Mapper& finalMap(const core::BatchPassResult& corrected) const;

  const core::MapperCounters& counters() const { return counters_; }  ///< the live front end's
  const core::sim::DiffDriveBase& base() const { return base_; }
  const core::sim::PeopleContacts& contacts() const { return people_contacts_; }
  double simulatedSeconds() const { return t_ - 1.0; }
  /// Per scan: |online estimate - truth| when the scan was processed (m), the simulator's pose,
  /// the front end's estimate.
  const std::vector<double>& errors() const { return errors_; }
  const std::vector<io::StampedPose>& truthPoses() const { return truth_poses_; }
  const std::vector<io::StampedPose>& onlinePoses() const { return online_poses_; }
  /// Per scan: the walking people's centres (empty without people).
  const std::vector<std::vector<Eigen::Vector2d>>& peopleTrack() const { return people_track_; }

 private:
  /// Drives `path` to `goal` (world frame, planned from the true pose) on the mapper's
  /// estimate, mapping every scan; true when the executor reports success before `deadline`
  /// (simulated s).
  bool drive(const std::vector<Eigen::Vector2d>& path, const core::Pose2& goal, double deadline);
  /// The pose the robot drives on: the mapper's last pose plus the odometry since that scan.
  core::Pose2 estimate() const;
  /// World-frame points in the estimate's frame (`correction` = estimate * truth^-1).
  static std::vector<core::control::PathPoint> inEstimateFrame(
      const std::vector<Eigen::Vector2d>& path, const core::Pose2& correction);
  /// One control period: the executor's step (and its replan on the true world's planner).
  void control();
  /// One physics step, then odometry and the scan when due.
  void stepWorld();

  TourConfig config_;
  std::shared_ptr<const core::sim::OccupancyWorld> world_;
  const core::VoronoiPlanner& planner_;
  const core::FreeMask& free_;
  core::sim::DiffDriveBase base_;
  core::sim::LaserSimulator laser_;
  core::sim::OdometryNoise odom_noise_;
  std::unique_ptr<core::sim::WalkingPeople> people_;
  core::sim::PeopleContacts people_contacts_;
  core::control::NavigationExecutor executor_;
  core::ScanPointsConfig scan_points_config_;
  core::BatchPass batch_;
  std::unique_ptr<core::Mapper> live_;
  core::MapperCounters counters_;
  core::Pose2 odom_, odom_at_scan_, truth_at_odom_;
  double t_ = 1.0;
  long step_ = 0;
  core::control::VelocityCommand command_;
  bool reached_ = false;  ///< of the leg being driven
  std::vector<double> errors_;
  std::vector<io::StampedPose> truth_poses_, online_poses_;
  std::vector<std::vector<Eigen::Vector2d>> people_track_;
};

}  // namespace sparse_nav::offline
