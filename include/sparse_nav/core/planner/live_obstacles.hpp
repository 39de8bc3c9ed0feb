#pragma once
// What the laser sees now and the map does not: the live-obstacle layer of the planner.
//
// Each scan's returns (map frame) that lie farther than `unexplained_margin` from every map point
// and within `max_range` of the sensor become obstacle points, one per `cell` (the latest return
// in it). An obstacle is dropped when it was not seen for `persistence` seconds, and at once when
// a beam of a later scan passes through it (the laser sees through where it stood: a person who
// walked away, a door that opened). An obstacle is *moving* when it appeared within `moving_age`
// seconds near (`moving_radius`) a place that a beam saw through within that time: something
// left one place and is now at the next (a walking person). A static box seen from a driving
// robot gets new cells along its face too, but nothing behind them is seen through, so it does
// not count as moving. The layer is ROS-free and single-threaded; the Planner
// nodelet feeds it and hands its points to VoronoiPlanner::plan as temporary sites.
//
//   core::LiveObstacles live(config);
//   live.update(sensor_origin, returns, t, [&](const Eigen::Vector2d& p) {
//     return planner.clearanceAt(p);  // distance to the nearest map point
//   });
//   planner.plan(start, goal, live.points());

#include <tsl/robin_map.h>
#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace sparse_nav::core {

struct LiveObstaclesConfig {
  /// A return farther than this from every map point is unexplained (m). Above half the map's
  /// point spacing along a wall (eps_D / 2 = 0.1 m) plus the localization error.
  double unexplained_margin = 0.25;
  /// Only returns within this distance of the sensor count (m): the planner avoids what is near.
  double max_range = 4.0;
  /// Seconds an obstacle lives after it was last seen (a chair stays, a person's trail goes).
  double persistence = 2.0;
  /// Obstacles are kept one per cell of this size (m).
  double cell = 0.05;
  /// A beam clears an obstacle it passes at least this much short of its own return (m).
  double see_through_margin = 0.1;
  /// A scan older than the last one by more than this (s) means the clock jumped back (a bag
  /// restarted): the layer is cleared.
  double time_jump_tolerance = 1.0;
  /// An obstacle first seen this recently (s) near a place just seen through is moving.
  double moving_age = 1.0;
  /// How near (m) to a place seen through within moving_age.
  double moving_radius = 0.6;

  /// "" or a message naming the bad field.
  std::string validate() const;
};

class LiveObstacles {
 public:
  /// Throws std::invalid_argument when config.validate() fails.
  explicit LiveObstacles(const LiveObstaclesConfig& config);

  struct UpdateStats {
    int unexplained = 0;   ///< returns of this scan taken as obstacles
    int seen_through = 0;  ///< obstacles dropped because a beam passed through them
    int expired = 0;       ///< obstacles dropped for age
    bool cleared = false;  ///< the clock jumped back: everything was dropped first
  };
  /// One scan: the sensor's position and its returns in the map frame, its time (s), and the
  /// distance from a point to the nearest map point. Non-finite returns are skipped.
  UpdateStats update(const Eigen::Vector2d& origin, const std::vector<Eigen::Vector2d>& returns,
                     double time,
                     const std::function<double(const Eigen::Vector2d&)>& map_distance);
  /// Drops obstacles not seen since `time` - persistence (without a scan).
  int expire(double time);
  void clear();

  /// The obstacle points (map frame, m), one per occupied cell.
  std::vector<Eigen::Vector2d> points() const;
  /// The moving ones among them (see above), as of the last update.
  std::vector<Eigen::Vector2d> movingPoints() const;
  std::size_t size() const { return cells_.size(); }
  const LiveObstaclesConfig& config() const { return config_; }

 private:
  struct Cell {
    Eigen::Vector2d point = Eigen::Vector2d::Zero();
    double last_seen = 0.0;
    double first_seen = 0.0;
  };
  struct Vacated {
    Eigen::Vector2d point;
    double time;
  };
  std::int64_t keyOf(const Eigen::Vector2d& p) const;
  int clearSeenThrough(const Eigen::Vector2d& origin, const std::vector<Eigen::Vector2d>& returns);

  LiveObstaclesConfig config_;
  tsl::robin_map<std::int64_t, Cell> cells_;
  std::vector<Vacated> vacated_;  ///< obstacles seen through within moving_age
  double last_time_ = -std::numeric_limits<double>::infinity();
};

}  // namespace sparse_nav::core
