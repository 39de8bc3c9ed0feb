// nav_benchmark: the closed-loop benchmark's driver (bench/closed_loop.launch). With the whole
// stack running in the Simulator (sim.launch, localization on a map the stack built), it sends
// `~goals` seeded random goal poses in free space one after the other as move_base action goals
// (each goal's start is where the last one ended) and measures against the simulator's ground
// truth: reached within ~xy_tolerance / ~yaw_tolerance, time to goal (sim s), driven length,
// minimum clearance of the robot centre to the true walls (exact Euclidean distance transform of
// the world), collisions (the simulator's count), and stage-2 oscillation (sign changes of the
// commanded w while the true distance to the goal is below ~stage2_distance). A goal that fails
// is checked with an 8-connected grid search on the true world (cells with clearance >= robot
// radius): "grid-reachable" failures are the ones the target forbids. With ~box_on_line, each goal
// gets a box the map does not know (simulator/add_obstacle, removed again before the next goal)
// on the straight line to it, at the point nearest the line's middle (between 1 m from either
// end) where a way to the goal keeps ~box_clearance (robot radius + the planner's safety margin)
// from the walls and the box (a grid search on the true world); a goal with no such point gets
// none. The way may be beside the box or another way round. Per goal it also measures the
// stack's own localization against the truth (tf ~map_frame -> ~base_frame at its latest stamp,
// against the ground truth of that stamp): the largest error while the goal ran and the error
// at its end, so that a goal "reached" off the truth says whether the estimate or the control
// was off. Writes ~out (JSON) and exits 0 (the launch file marks it required, so roslaunch then
// ends). With ~goals_on_map (the soak's mapping phases) a goal is drawn only where the stack's
// own `map` grid shows observed free space (as much as the robot's disc needs): the places a user
// could pick in rviz while the robot maps; the rest of the world is not known to the stack yet.

#include <actionlib/client/simple_action_client.h>
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/Twist.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_msgs/UInt32.h>
#include <std_msgs/UInt32MultiArray.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <queue>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/io/json_writer.hpp"
#include "sparse_nav/io/map_server_map.hpp"
#include "sparse_nav/io/planner_map.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/params.hpp"
#include "sparse_nav/ros/planner_conversions.hpp"
#include "world_clearance.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;

class Benchmark {
 public:
  Benchmark() : pnh_("~") {
    // A missing parameter keeps its default; a wrong type or value is an error (exit 2).
    for (const std::string& error : {
             ros_params::get(pnh_, "goals", goals_),
             ros_params::get(pnh_, "seed", seed_),
             ros_params::get(pnh_, "world", world_),
             ros_params::get(pnh_, "out", out_),
             ros_params::get(pnh_, "min_goal_clearance", min_goal_clearance_),
             ros_params::get(pnh_, "robot_radius", robot_radius_),
             // s of sim time for a goal: at least goal_timeout, and route_time_factor times
             // the time its shortest route on the true world takes at max_speed (the
             // Controller's max_linear_velocity; 0: goal_timeout alone). A fixed 180 s ended
             // two of the maze's goals with routes of 80+ m while the robot still drove at
             // 0.45 m/s (bench/RESULTS.md, session 17).
             ros_params::get(pnh_, "goal_timeout", goal_timeout_),
             ros_params::get(pnh_, "route_time_factor", route_time_factor_),
             ros_params::get(pnh_, "max_speed", max_speed_),
             ros_params::get(pnh_, "xy_tolerance", xy_tolerance_),
             ros_params::get(pnh_, "yaw_tolerance", yaw_tolerance_),
             ros_params::get(pnh_, "stage2_distance", stage2_distance_),
             ros_params::get(pnh_, "max_goal_distance", max_goal_distance_),
             ros_params::get(pnh_, "box_on_line", box_on_line_),
             ros_params::get(pnh_, "goals_on_map", goals_on_map_),
             // s of sim time: no new goal after this (0: none); for the soak (bench/soak.sh),
             // which asks for more goals than fit and ends by time.
             ros_params::get(pnh_, "max_sim_duration", max_sim_duration_),
             ros_params::get(pnh_, "box_radius", box_radius_),  // the simulator's obstacle_radius
             // robot_radius + the planner's safety_margin (config/planner.yaml): a way round the
             // box that the planner may use.
             ros_params::get(pnh_, "box_clearance", box_clearance_),
             ros_params::get(pnh_, "map_frame", map_frame_),
             ros_params::get(pnh_, "base_frame", base_frame_),
         })
      if (!error.empty()) throw std::runtime_error(error);
    if (world_.empty()) throw std::runtime_error("parameter world must name a map_server YAML");
    if (goals_ < 0) throw std::runtime_error("parameter goals must be >= 0");
    if (!(goal_timeout_ > 0.0)) throw std::runtime_error("parameter goal_timeout must be > 0 s");
    if (!(route_time_factor_ >= 0.0) || !(max_speed_ > 0.0))
      throw std::runtime_error("parameters route_time_factor must be >= 0 and max_speed > 0");
    add_box_pub_ = nh_.advertise<geometry_msgs::PointStamped>("simulator/add_obstacle", 1);
    remove_box_pub_ = nh_.advertise<geometry_msgs::PointStamped>("simulator/remove_obstacle", 1);
    gt_sub_ = nh_.subscribe("ground_truth", 10, &Benchmark::onTruth, this);
    collisions_sub_ = nh_.subscribe("collisions", 10, &Benchmark::onCollisions, this);
    // Only when the simulator has walking people (~people > 0).
    people_sub_ = nh_.subscribe("simulator/people_contacts", 10, &Benchmark::onPeople, this);
    // Where they are, for the goals that fail (a person on the goal, or in a door).
    people_pos_sub_ = nh_.subscribe("simulator/people", 2, &Benchmark::onPeoplePositions, this);
    cmd_sub_ = nh_.subscribe("cmd_vel", 100, &Benchmark::onCmd, this);
    if (goals_on_map_) map_sub_ = nh_.subscribe("map", 1, &Benchmark::onMap, this);
  }

  /// The subscribers' callbacks run on the AsyncSpinner's threads: each subscription is shut
  /// down (which waits for a callback in flight) before the members they write are destroyed.
  ~Benchmark() {
    for (ros::Subscriber* s :
         {&gt_sub_, &collisions_sub_, &people_sub_, &people_pos_sub_, &cmd_sub_, &map_sub_})
      s->shutdown();
  }
  Benchmark(const Benchmark&) = delete;
  Benchmark& operator=(const Benchmark&) = delete;

  int run() {
    const io::MapServerMap world = io::readMapServerMap(world_);
    const Clearance clearance(world);
    Client client("move_base", true);
    if (!client.waitForServer(ros::Duration(60.0))) {
      ROS_ERROR("nav_benchmark: no move_base action server");
      return 1;
    }
    if (!waitWall([&] { return have_truth_; }, 60.0)) {
      ROS_ERROR("nav_benchmark: no ground_truth");
      return 1;
    }
    if (goals_on_map_ && !waitWall([&] { return known_free_ != nullptr; }, 60.0)) {
      ROS_ERROR("nav_benchmark: goals_on_map, but no map grid on 'map'");
      return 1;
    }
    ros::WallDuration(3.0).sleep();  // the planner builds its graph from the latched map

    std::mt19937_64 rng(static_cast<std::uint64_t>(seed_));
    const double x0 = world.origin_x, y0 = world.origin_y;
    GoalSampler sampler{
        std::uniform_real_distribution<double>(x0, x0 + world.width * world.resolution),
        std::uniform_real_distribution<double>(y0, y0 + world.height * world.resolution),
        std::uniform_real_distribution<double>(-M_PI, M_PI)};
    Tally tally;
    const ros::WallTime wall0 = ros::WallTime::now();
    const ros::Time sim0 = ros::Time::now();
    for (int i = 0; i < goals_ && ros::ok(); ++i) {
      if (max_sim_duration_ > 0.0 && (ros::Time::now() - sim0).toSec() >= max_sim_duration_) {
        ROS_INFO("nav_benchmark: max_sim_duration %.0f s reached after %d goals", max_sim_duration_,
                 i);
        break;
      }
      const core::Pose2 start = truth();
      const core::Pose2 goal = pickGoal(clearance, rng, sampler, start);
      // The shortest route on the true world at robot_radius (+inf: not grid-reachable).
      const double route =
          clearance.routeLength(start.translation(), goal.translation(), robot_radius_);
      const std::optional<Eigen::Vector2d> box =
          box_on_line_ ? replaceBox(clearance, start, goal) : std::nullopt;
      tally.results.push_back(runGoal(i, client, clearance, start, goal, route, box, tally));
    }
    report(tally, (ros::WallTime::now() - wall0).toSec(), (ros::Time::now() - sim0).toSec());
    return 0;
  }

 private:
  using Client = actionlib::SimpleActionClient<move_base_msgs::MoveBaseAction>;

  struct GoalSampler {
    std::uniform_real_distribution<double> x, y, yaw;
  };
  /// What the goals so far added up to.
  struct Tally {
    io::Json results = io::Json::array();
    int reached = 0, failed_reachable = 0, collisions = 0, oscillations = 0;
    std::vector<double> times;  ///< of the goals reached (sim s)
  };

  /// A random goal with min_goal_clearance from the walls, within max_goal_distance of the
  /// start (when set) and reachable from it on the true world's grid (else the last one tried).
  core::Pose2 pickGoal(const Clearance& clearance, std::mt19937_64& rng, GoalSampler& sampler,
                       const core::Pose2& start) {
    std::shared_ptr<const core::FreeMask> known_free;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      known_free = known_free_;
    }
    core::Pose2 goal;
    for (int tries = 0; tries < 100000; ++tries) {
      goal = core::Pose2(sampler.x(rng), sampler.y(rng), sampler.yaw(rng));
      if (clearance.at(goal.x, goal.y) < min_goal_clearance_) continue;
      if (max_goal_distance_ > 0.0 &&
          (goal.translation() - start.translation()).norm() > max_goal_distance_)
        continue;
      if (known_free && !discKnownFree(*known_free, goal.translation())) continue;
      if (clearance.reachable(start.translation(), goal.translation(), robot_radius_)) break;
    }
    return goal;
  }

  /// The goal and the robot's disc round it (centre and 8 points on its rim) in observed free
  /// space of the stack's map.
  bool discKnownFree(const core::FreeMask& mask, const Eigen::Vector2d& p) const {
    if (!mask.isFree(p)) return false;
    for (int k = 0; k < 8; ++k) {
      const double a = k * M_PI / 4.0;
      if (!mask.isFree(p + robot_radius_ * Eigen::Vector2d(std::cos(a), std::sin(a)))) return false;
    }
    return true;
  }

  /// The last goal's box leaves the world; a new one goes on the line to this goal when it fits.
  std::optional<Eigen::Vector2d> replaceBox(const Clearance& clearance, const core::Pose2& start,
                                            const core::Pose2& goal) {
    if (last_box_) publishBox(remove_box_pub_, *last_box_);
    last_box_.reset();
    std::optional<Eigen::Vector2d> box =
        boxOnLine(clearance, start.translation(), goal.translation());
    if (box) {
      publishBox(add_box_pub_, *box);
      last_box_ = box;
      ++goals_with_box_;
    }
    ros::WallDuration(0.5).sleep();  // the simulator's queue
    return box;
  }

  /// Sends one move_base goal, waits for its end (or its time limit), and measures it. `route`:
  /// the goal's shortest route on the true world (m; +inf when the grid does not reach it).
  io::Json runGoal(int i, Client& client, const Clearance& clearance, const core::Pose2& start,
                   const core::Pose2& goal, double route, const std::optional<Eigen::Vector2d>& box,
                   Tally& tally) {
    const bool grid_ok = std::isfinite(route);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      tracking_ = true;
      goal_ = goal;
      length_ = 0.0;
      min_clearance_ = std::numeric_limits<double>::infinity();
      sign_changes_ = 0;
      last_w_sign_ = 0;
      collisions_at_start_ = collisions_;
      people_at_start_ = people_;
      clearance_ = &clearance;
    }
    move_base_msgs::MoveBaseGoal g;
    g.target_pose.header.frame_id = "map";
    g.target_pose.header.stamp = ros::Time::now();
    g.target_pose.pose = conv::toPoseMsg(goal);
    const double time_limit =
        grid_ok ? std::max(goal_timeout_, route_time_factor_ * route / max_speed_) : goal_timeout_;
    const ros::Time t0 = ros::Time::now();
    client.sendGoal(g);
    bool done = false;
    LocalizationError loc;
    while (ros::ok() && !(done = client.getState().isDone()) &&
           (ros::Time::now() - t0).toSec() < time_limit) {
      sampleLocalization(loc);
      ros::WallDuration(0.01).sleep();
    }
    if (!done) client.cancelGoal();
    const double elapsed = (ros::Time::now() - t0).toSec();
    ros::WallDuration(0.3).sleep();  // the last ground truth and collision messages
    sampleLocalization(loc);
    const core::Pose2 end = truth();
    double length, min_clear;
    int osc, coll;
    std::array<std::uint32_t, 3> people{};
    {
      std::lock_guard<std::mutex> lock(mutex_);
      tracking_ = false;
      length = length_;
      min_clear = min_clearance_;
      osc = sign_changes_;
      coll = static_cast<int>(collisions_ - collisions_at_start_);
      for (std::size_t k = 0; k < 3; ++k) people[k] = people_[k] - people_at_start_[k];
    }
    const double xy_err = (end.translation() - goal.translation()).norm();
    const double yaw_err = std::abs(core::normalizeAngle(end.yaw - goal.yaw));
    const std::string state = done ? client.getState().toString() : "TIMEOUT";
    const bool ok = state == "SUCCEEDED" && xy_err <= xy_tolerance_ && yaw_err <= yaw_tolerance_;
    tally.reached += ok;
    if (!ok && grid_ok) ++tally.failed_reachable;
    tally.collisions += coll;
    tally.oscillations += osc;
    if (ok) tally.times.push_back(elapsed);
    io::Json r = io::Json::object();
    r["goal"] = io::Json::array();
    r["goal"].push_back(goal.x);
    r["goal"].push_back(goal.y);
    r["goal"].push_back(goal.yaw);
    r["state"] = state;
    r["text"] =
        done ? client.getState().getText() : std::string("no result within the goal's time limit");
    r["reached"] = ok;
    r["xy_error_m"] = xy_err;
    r["yaw_error_deg"] = yaw_err * 180.0 / M_PI;
    r["time_s"] = elapsed;
    r["length_m"] = length;
    r["straight_m"] = (goal.translation() - start.translation()).norm();
    r["route_m"] = grid_ok ? route : -1.0;  // shortest on the true world's grid
    r["time_limit_s"] = time_limit;
    r["min_clearance_m"] = min_clear;
    r["collisions"] = coll;
    r["people_contacts_robot_fault"] = people[0];
    r["people_contacts_robot_fault_standing"] = people[1];
    r["people_contacts_person_fault"] = people[2];
    r["stage2_w_sign_changes"] = osc;
    r["grid_reachable"] = grid_ok;
    if (const auto near = nearestPeople(end, goal)) {
      r["nearest_person_to_robot_m"] = near->first;  // at the end, centre to centre
      r["nearest_person_to_goal_m"] = near->second;
    }
    if (loc.samples > 0) {
      r["localization_error_max_m"] = loc.max_xy;
      r["localization_yaw_error_max_deg"] = loc.max_yaw * 180.0 / M_PI;
      r["localization_error_end_m"] = loc.end_xy;
      r["localization_yaw_error_end_deg"] = loc.end_yaw * 180.0 / M_PI;
    }
    if (box) {
      r["box"] = io::Json::array();
      r["box"].push_back(box->x());
      r["box"].push_back(box->y());
      reached_with_box_ += ok;
    }
    ROS_INFO(
        "nav_benchmark: goal %d/%d (%.2f, %.2f, %.0f deg): %s%s, error %.3f m %.1f deg, "
        "%.1f s, %.2f m, clearance %.3f m, %d collisions, %d w sign changes, localization "
        "error at the end %.3f m %.1f deg (max %.3f m %.1f deg)",
        i + 1, goals_, goal.x, goal.y, goal.yaw * 180 / M_PI, state.c_str(),
        ok ? "" : " (not reached)", xy_err, yaw_err * 180 / M_PI, elapsed, length, min_clear, coll,
        osc, loc.end_xy, loc.end_yaw * 180 / M_PI, loc.max_xy, loc.max_yaw * 180 / M_PI);
    return r;
  }

  /// Writes ~out (the summary and every goal) and prints the summary lines.
  void report(Tally& tally, double wall, double sim) {
    std::vector<double>& times = tally.times;
    std::sort(times.begin(), times.end());
    goals_ = static_cast<int>(tally.results.size());  // the goals run (fewer when stopped early)
    const int reached = tally.reached;
    io::Json summary = io::Json::object();
    summary["world"] = world_;
    summary["goals"] = goals_;
    summary["reached"] = reached;
    summary["success_rate"] = goals_ > 0 ? static_cast<double>(reached) / goals_ : 0.0;
    summary["failed_but_grid_reachable"] = tally.failed_reachable;
    summary["collisions"] = tally.collisions;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      summary["people_contacts_robot_fault"] = people_[0];
      summary["people_contacts_robot_fault_standing"] = people_[1];
      summary["people_contacts_person_fault"] = people_[2];
    }
    summary["stage2_w_sign_changes_total"] = tally.oscillations;
    summary["time_to_goal_median_s"] = times.empty() ? 0.0 : times[times.size() / 2];
    summary["time_to_goal_max_s"] = times.empty() ? 0.0 : times.back();
    summary["sim_s"] = sim;
    summary["wall_s"] = wall;
    summary["real_time_factor"] = wall > 0.0 ? sim / wall : 0.0;
    summary["box_on_line"] = box_on_line_;
    summary["goals_on_map"] = goals_on_map_;
    summary["goals_with_box"] = goals_with_box_;
    summary["reached_with_box"] = reached_with_box_;
    summary["goals_detail"] = tally.results;
    if (!out_.empty()) io::writeJson(out_, summary);
    std::printf(
        "nav_benchmark: %s: %d/%d reached (%.1f %%), %d failed but grid-reachable, %d "
        "collisions, median time to goal %.1f s, %d stage-2 w sign changes, %.0f sim s in "
        "%.0f wall s (%.1fx)\n",
        world_.c_str(), reached, goals_, 100.0 * reached / std::max(goals_, 1),
        tally.failed_reachable, tally.collisions, times.empty() ? 0.0 : times[times.size() / 2],
        tally.oscillations, sim, wall, wall > 0 ? sim / wall : 0.0);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (have_people_)
        std::printf(
            "nav_benchmark: %s: contacts with walking people: the robot drove into one %u times "
            "(%u of them standing still), a person walked into the robot %u times\n",
            world_.c_str(), people_[0], people_[1], people_[2]);
    }
    if (box_on_line_)
      std::printf("nav_benchmark: %s: boxes on the line to %d of the goals, %d of those reached\n",
                  world_.c_str(), goals_with_box_, reached_with_box_);
  }

  /// The point of the segment a-b nearest its middle, at least 1 m from both ends, where a box
  /// leaves a way to the goal for the planner's clearance (~box_clearance from the walls and the
  /// box, an 8-connected grid search on the true world); nullopt when there is none.
  std::optional<Eigen::Vector2d> boxOnLine(const Clearance& clearance, const Eigen::Vector2d& a,
                                           const Eigen::Vector2d& b) const {
    const double length = (b - a).norm();
    if (length < 2.5) return std::nullopt;
    for (double offset = 0.0; offset <= 0.5 * length - 1.0; offset += 0.1)
      for (const double sign : {1.0, -1.0}) {
        const Eigen::Vector2d p = a + (b - a) * (0.5 + sign * offset / length);
        if (clearance.at(p.x(), p.y()) < box_radius_ + 0.05) continue;  // the box must fit
        if (clearance.reachable(a, b, box_clearance_, &p, box_radius_)) return p;
      }
    return std::nullopt;
  }
  void publishBox(ros::Publisher& pub, const Eigen::Vector2d& at) {
    geometry_msgs::PointStamped p;
    p.header.frame_id = "map";
    p.header.stamp = ros::Time::now();
    p.point.x = at.x();
    p.point.y = at.y();
    pub.publish(p);
  }

  template <typename F>
  bool waitWall(F f, double s) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(s);
    while (ros::ok() && ros::WallTime::now() < end) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (f()) return true;
      }
      ros::WallDuration(0.05).sleep();
    }
    return false;
  }
  core::Pose2 truth() {
    std::lock_guard<std::mutex> lock(mutex_);
    return truth_;
  }
  void onTruth(const nav_msgs::Odometry::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    const core::Pose2 p = conv::fromPoseMsg(m->pose.pose);
    if (tracking_ && have_truth_) {
      length_ += (p.translation() - truth_.translation()).norm();
      if (clearance_) min_clearance_ = std::min(min_clearance_, clearance_->at(p.x, p.y));
    }
    truth_ = p;
    have_truth_ = true;
    truth_history_.emplace_back(m->header.stamp, p);
    while (truth_history_.size() > 2 &&
           (truth_history_.back().first - truth_history_.front().first).toSec() > 5.0)
      truth_history_.pop_front();
  }

  struct LocalizationError {
    int samples = 0;
    double max_xy = 0.0, max_yaw = 0.0, end_xy = 0.0, end_yaw = 0.0;
    ros::Time last_stamp;
  };
  /// The stack's latest map -> base estimate against the truth at its stamp (the nearest truth
  /// message, at most half a truth period away); nothing when there is no new estimate.
  void sampleLocalization(LocalizationError& e) {
    geometry_msgs::TransformStamped t;
    try {
      t = tf_buffer_.lookupTransform(map_frame_, base_frame_, ros::Time(0));
    } catch (const tf2::TransformException&) {
      return;  // no estimate yet (or lost): nothing to compare
    }
    if (t.header.stamp <= e.last_stamp) return;
    std::lock_guard<std::mutex> lock(mutex_);
    const std::pair<ros::Time, core::Pose2>* nearest = nullptr;
    double best = 0.05;  // s: the truth comes at odom_rate (50 Hz)
    for (const auto& h : truth_history_) {
      const double dt = std::abs((h.first - t.header.stamp).toSec());
      if (dt < best) best = dt, nearest = &h;
    }
    if (!nearest) return;
    e.last_stamp = t.header.stamp;
    const core::Pose2 est = conv::fromTransformMsg(t.transform);
    e.end_xy = (est.translation() - nearest->second.translation()).norm();
    e.end_yaw = std::abs(core::normalizeAngle(est.yaw - nearest->second.yaw));
    e.max_xy = std::max(e.max_xy, e.end_xy);
    e.max_yaw = std::max(e.max_yaw, e.end_yaw);
    ++e.samples;
  }

  /// The stack's map grid, as the Planner reads it (observed free = map_saver's free range).
  void onMap(const nav_msgs::OccupancyGrid::ConstPtr& m) {
    io::MapServerMap grid;
    std::string error;
    if (m->header.frame_id != map_frame_)
      error = "frame '" + m->header.frame_id + "' is not map_frame '" + map_frame_ + "'";
    if (!error.empty() || !conv::fromOccupancyGridMsg(*m, grid, &error)) {
      ROS_WARN_THROTTLE(10.0, "nav_benchmark: map grid ignored: %s", error.c_str());
      return;
    }
    auto mask = std::make_shared<const core::FreeMask>(io::freeMaskFromMapServer(grid));
    std::lock_guard<std::mutex> lock(mutex_);
    known_free_ = std::move(mask);
  }
  void onCollisions(const std_msgs::UInt32::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    collisions_ = m->data;
  }
  void onPeoplePositions(const visualization_msgs::MarkerArray::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    people_positions_.clear();
    for (const auto& marker : m->markers)
      if (marker.action == visualization_msgs::Marker::ADD)
        people_positions_.emplace_back(marker.pose.position.x, marker.pose.position.y);
  }
  /// The distances from `robot` and from `goal` to the nearest walking person; none without.
  std::optional<std::pair<double, double>> nearestPeople(const core::Pose2& robot,
                                                         const core::Pose2& goal) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (people_positions_.empty()) return std::nullopt;
    double to_robot = std::numeric_limits<double>::infinity(), to_goal = to_robot;
    for (const Eigen::Vector2d& p : people_positions_) {
      to_robot = std::min(to_robot, (p - robot.translation()).norm());
      to_goal = std::min(to_goal, (p - goal.translation()).norm());
    }
    return std::make_pair(to_robot, to_goal);
  }
  void onPeople(const std_msgs::UInt32MultiArray::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (m->data.size() != 3) return;
    for (std::size_t k = 0; k < 3; ++k) people_[k] = m->data[k];
    have_people_ = true;
  }
  void onCmd(const geometry_msgs::Twist::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!tracking_ || (truth_.translation() - goal_.translation()).norm() > stage2_distance_)
      return;
    const double w = m->angular.z;
    const int sign = w > 1e-3 ? 1 : (w < -1e-3 ? -1 : 0);
    if (sign != 0) {
      if (last_w_sign_ != 0 && sign != last_w_sign_) ++sign_changes_;
      last_w_sign_ = sign;
    }
  }

  ros::NodeHandle nh_, pnh_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_{tf_buffer_};
  std::string map_frame_ = "map", base_frame_ = "base_link";
  ros::Subscriber gt_sub_, collisions_sub_, cmd_sub_, people_sub_, people_pos_sub_, map_sub_;
  ros::Publisher add_box_pub_, remove_box_pub_;
  bool box_on_line_ = false, goals_on_map_ = false;
  double box_radius_ = 0.15, box_clearance_ = 0.4;
  std::optional<Eigen::Vector2d> last_box_;
  int goals_with_box_ = 0, reached_with_box_ = 0;
  int goals_ = 50, seed_ = 1;
  std::string world_, out_;
  double min_goal_clearance_ = 0.45, robot_radius_ = 0.25, goal_timeout_ = 180.0;
  double route_time_factor_ = 2.0, max_speed_ = 0.5;
  double xy_tolerance_ = 0.10, yaw_tolerance_ = 5.0 * M_PI / 180.0, stage2_distance_ = 0.5;
  double max_goal_distance_ = 0.0, max_sim_duration_ = 0.0;

  std::mutex mutex_;  // guards the members below (subscriber threads vs run())
  core::Pose2 truth_, goal_;
  std::deque<std::pair<ros::Time, core::Pose2>> truth_history_;  ///< the last 5 s (sim)
  bool have_truth_ = false, tracking_ = false;
  double length_ = 0.0, min_clearance_ = 0.0;
  int sign_changes_ = 0, last_w_sign_ = 0;
  std::uint32_t collisions_ = 0, collisions_at_start_ = 0;
  /// The simulator's people contacts: robot's fault, of which with a standing person, person's.
  std::array<std::uint32_t, 3> people_{}, people_at_start_{};
  bool have_people_ = false;
  std::vector<Eigen::Vector2d> people_positions_;  ///< the walking people now (simulator/people)
  const Clearance* clearance_ = nullptr;
  std::shared_ptr<const core::FreeMask> known_free_;  ///< goals_on_map: the latest map grid's
};

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  ros::init(argc, argv, "nav_benchmark");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  try {
    sparse_nav::Benchmark b;
    return b.run();
  } catch (const std::exception& e) {
    ROS_ERROR("nav_benchmark: %s", e.what());
    return 2;
  }
}
