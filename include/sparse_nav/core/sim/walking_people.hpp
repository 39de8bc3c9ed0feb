#pragma once
// Walking people for the simulator: discs that walk between random places of the world's free
// space, each at its own speed (seeded), with just enough avoidance to look like people:
//  - a person walks only along straight legs whose whole swept disc is free in the world grid
//    (so never through a wall), picking the next place among random free cells it can reach in
//    a straight line, and pauses there for a moment;
//  - a person keeps `personal_space` from the others and from the robot in its walking
//    direction: it stops and waits while one is that close ahead, and after `give_up_after`
//    seconds of waiting picks another place whose way does not lead towards them (people step
//    aside, or turn back in a corridor).
// People are not obstacles for the base's motion (DiffDriveBase stops only at the grid's walls):
// a contact is counted and classified by PeopleContacts instead, so a benchmark can tell a robot
// that drove into a person from a person who walked into a standing robot.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/sim/occupancy_world.hpp"

namespace sparse_nav::core::sim {

struct Disc {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0;
};

/// Distance along the unit `direction` from `origin` to the first point of `disc`, +inf when the
/// ray misses it (0 when `origin` is inside).
double rayDiscDistance(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction,
                       const Disc& disc);

struct WalkingPeopleConfig {
  int count = 3;
  double radius = 0.20;         ///< m: a person seen from above by a laser at knee height
  double min_speed = 0.3;       ///< m/s
  double max_speed = 1.2;       ///< m/s
  double max_pause = 3.0;       ///< s standing at each place (uniform in [0, max_pause])
  double personal_space = 0.5;  ///< m kept free ahead (between the discs' edges)
  double give_up_after = 4.0;   ///< s of waiting before choosing another place
  double max_leg = 8.0;         ///< m: the longest straight leg considered
  std::uint64_t seed = 1;
  std::string validate() const;
};

struct Person {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  Eigen::Vector2d target = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  ///< m/s, what it did in the last step
  double speed = 0.0;                                  ///< m/s when walking
  double pause_until = 0.0;                            ///< s: standing at its place until then
  double waiting_since = -1;  ///< s: stopped for someone ahead since (< 0: not waiting)
};

class WalkingPeople {
 public:
  /// Places `config.count` people in free cells at least 1 m from `robot` (throws
  /// std::invalid_argument for a bad config, core::InputError when the world has no room).
  WalkingPeople(const WalkingPeopleConfig& config, std::shared_ptr<const OccupancyWorld> world,
                const Eigen::Vector2d& robot, double robot_radius);
  /// Advances everyone by dt at time t (s); `robot` is the base's true position.
  void step(double t, double dt, const Eigen::Vector2d& robot);
  /// A changed world (a box added, a door closed): legs are checked against it from now on.
  void setWorld(std::shared_ptr<const OccupancyWorld> world) { world_ = std::move(world); }
  const std::vector<Person>& people() const { return people_; }
  std::vector<Disc> discs() const;
  const WalkingPeopleConfig& config() const { return config_; }

 private:
  bool legIsFree(const Eigen::Vector2d& from, const Eigen::Vector2d& to) const;
  /// A new place to walk to; with `away_from`, one whose leg does not head towards that point.
  void pickTarget(Person& p, double t, const Eigen::Vector2d* away_from = nullptr);
  Eigen::Vector2d randomFreePoint();

  WalkingPeopleConfig config_;
  std::shared_ptr<const OccupancyWorld> world_;
  double robot_radius_;
  std::vector<Person> people_;
  std::mt19937_64 rng_;
};

/// Counts the robot's contacts with people, once per contact (a new overlap of the discs), and
/// says whose fault each was: the robot's when, at contact, it was driving towards the person
/// (its velocity along the line to the person above `moving_speed`), of which those with a person
/// standing still are counted again on their own; otherwise the person walked into the robot.
struct PeopleContactCounts {
  std::uint64_t robot_fault = 0;           ///< the robot drove into a person
  std::uint64_t robot_fault_standing = 0;  ///< ... who was standing still (a subset)
  std::uint64_t person_fault = 0;          ///< a person walked into a stopped or retreating robot
  std::uint64_t total() const { return robot_fault + person_fault; }
};

class PeopleContacts {
 public:
  explicit PeopleContacts(double robot_radius, double moving_speed = 0.02)
      : robot_radius_(robot_radius), moving_speed_(moving_speed) {}
  /// One step: the robot's true pose and signed linear velocity, and everyone's state.
  void update(const Pose2& robot, double v, const std::vector<Person>& people, double radius);
  const PeopleContactCounts& counts() const { return counts_; }

 private:
  double robot_radius_;
  double moving_speed_;
  std::vector<bool> touching_;
  PeopleContactCounts counts_;
};

}  // namespace sparse_nav::core::sim
