// sparse_nav/Planner: the poster's Voronoi / convex-hull planner with A* (core::VoronoiPlanner)
// behind ROS interfaces.
//
//   subscribes  map_points            (sensor_msgs/PointCloud2, latched, from Slam): the sites
//               map                   (nav_msgs/OccupancyGrid, latched, from Slam or map_server):
//                                     observed free space, and the sites when there are no
//                                     map_points (or sites: occupancy)
//               move_base_simple/goal (geometry_msgs/PoseStamped, rviz "2D Nav Goal")
//               points                (sensor_msgs/PointCloud2 from LaserBridge, with vp_*): the
//                                     live obstacles (core/planner/live_obstacles.hpp), planned
//                                     round
//   publishes   plan                  (nav_msgs/Path, map frame) for goals and ~go_to_place
//               ~graph                (visualization_msgs/MarkerArray, latched): kept and pruned
//                                     edges, hull, the last plan's connectors
//               ~obstacles            (sensor_msgs/PointCloud2, map frame): the live obstacles
//               ~moving_obstacles     (sensor_msgs/PointCloud2, map frame): those that move
//                                     (the Controller slows down near them)
//   services    make_plan             (nav_msgs/GetPlan, the standard one; an empty start frame
//                                     means "from the robot's pose"; `tolerance` is not used:
//                                     the goal is planned exactly or the reason is logged)
//               ~go_to_place          (sparse_nav/GoToPlace): plan to a place of ~places and
//                                     publish it on `plan`
//               ~clear_obstacles      (std_srvs/Empty): forget the live obstacles
//               ~save_place           (sparse_nav/SavePlace): the robot's pose becomes a named
//                                     place, and all places are written to ~places_file
//   parameters  see config/planner.yaml (ros_params::loadPlannerParams).
//
// The graph is rebuilt on a wall timer when a new map arrived (at most every rebuild_period),
// outside the lock; queries use the planner current at their start (a shared_ptr to a const,
// thread-safe VoronoiPlanner), so a rebuild never blocks a query nor a query a rebuild. A map
// without sites (an empty map) is refused with a warning and the last good graph kept; a map of
// more than kLargeMapSites sites is announced (its build takes seconds; plans use the previous
// graph meanwhile) and its build time logged (issue 17's fault injection).
// Everything runs on the multi-threaded callback queue, the services on a queue and thread of
// their own: the Controller calls them from its callbacks in the same manager, and a service
// callback handed to the manager's worker blocked in that call would never run (README,
// Reliability). mutex_ guards the members marked so.
// tf: the robot pose and goals in other frames are looked up at the latest common time
// (ros::Time(0)): goals are fixed places, and a plan starts where the robot is now.

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/GetPlan.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <nodelet/nodelet.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <sparse_nav/GoToPlace.h>
#include <sparse_nav/SavePlace.h>
#include <std_srvs/Empty.h>
#include <tf2/exceptions.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>
#include <pluginlib/class_list_macros.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/core/planner/live_obstacle_planner.hpp"
#include "sparse_nav/core/planner/live_obstacles.hpp"
#include "sparse_nav/core/planner/narrow_passages.hpp"
#include "sparse_nav/core/planner/planner_graph.hpp"
#include "sparse_nav/core/planner/voronoi_planner.hpp"
#include "sparse_nav/io/places.hpp"
#include "sparse_nav/io/planner_map.hpp"
#include "sparse_nav/ros/callback_guard.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/params.hpp"
#include "sparse_nav/ros/planner_conversions.hpp"
#include "sparse_nav/ros/planner_params.hpp"
#include "sparse_nav/ros/tf_wait.hpp"

namespace sparse_nav {

namespace conv = ros_conversions;
using ros_params::PlannerSites;

/// Maps with more sites are announced before their build (~1 ms per 1,000 sites: 0.1 s here,
/// seconds for the 1 M point maps a misconfigured source could send).
constexpr std::size_t kLargeMapSites = 100000;

class PlannerNodelet : public nodelet::Nodelet {
 public:
  PlannerNodelet() = default;

 private:
  void onInit() override;
  void mapPointsCallback(const sensor_msgs::PointCloud2::ConstPtr& msg);
  void gridCallback(const nav_msgs::OccupancyGrid::ConstPtr& msg);
  void goalCallback(const geometry_msgs::PoseStamped::ConstPtr& msg);
  bool makePlanService(nav_msgs::GetPlan::Request& req, nav_msgs::GetPlan::Response& res);
  bool goToPlaceService(GoToPlace::Request& req, GoToPlace::Response& res);
  bool savePlaceService(SavePlace::Request& req, SavePlace::Response& res);
  void rebuildTimerCallback(const ros::WallTimerEvent& event);
  void pointsCallback(const sensor_msgs::PointCloud2::ConstPtr& msg);
  /// Feeds one cloud to the live-obstacle layer (never waits); false when its tf is not there
  /// (yet). A cloud that cannot be read is counted, warned about and dropped (true).
  bool addToLiveObstacles(const sensor_msgs::PointCloud2& msg);
  bool clearObstaclesService(std_srvs::Empty::Request& req, std_srvs::Empty::Response& res);
  /// The live obstacles now (expired ones dropped).
  std::vector<Eigen::Vector2d> liveObstacles();

  /// `pose` in the map frame; nullopt with `error` set when the tf is missing.
  std::optional<core::Pose2> toMapFrame(const geometry_msgs::PoseStamped& pose,
                                        std::string& error) const;
  std::optional<core::Pose2> robotPose(std::string& error) const;
  /// Plans from `start` to `goal` (map frame); on failure `path` stays empty and `reason` says
  /// why. Updates the markers with the plan's connectors.
  bool plan(const core::Pose2& start, const core::Pose2& goal, nav_msgs::Path& path,
            std::string& reason);
  void publishMarkers(const core::VoronoiPlanner& planner, const core::PlanResult* plan);

  // Parameters: written in onInit only.
  ros_params::PlannerNodeParams params_;
  // places_mutex_ guards the places (~save_place adds to them).
  std::mutex places_mutex_;
  std::map<std::string, core::Pose2> places_;

  // mutex_ guards the inputs, their version and the current planner pointer. A planner, once
  // built, is immutable and shared with queries that may outlive its replacement.
  mutable std::mutex mutex_;
  std::vector<Eigen::Vector2d> map_points_;
  bool have_map_points_ = false;
  std::optional<io::MapServerMap> grid_;
  std::uint64_t input_version_ = 0, built_version_ = 0;
  std::shared_ptr<const core::VoronoiPlanner> planner_;
  std::shared_ptr<const core::NarrowPassagePlanner> passages_;  ///< planner_ + its narrow graph
  std::size_t bad_inputs_ = 0, failed_plans_ = 0;

  // live_mutex_ guards the live-obstacle layer (fed by `points`, read by every plan).
  std::mutex live_mutex_;
  std::optional<core::LiveObstacles> live_;
  sensor_msgs::PointCloud2::ConstPtr pending_cloud_;  ///< its tf was not there yet
  std::size_t live_skipped_ = 0;                      ///< clouds not used (bad layout, no tf)

  /// Every callback runs through it (declared before the ROS handles, which it outlives).
  ros_guard::CallbackGuard guard_{"Planner"};
  /// The services' queue (see the top comment), outliving the servers that use it.
  ros::CallbackQueue service_queue_;

  // ROS handles last: destroyed first, so no callback runs against destroyed members.
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Subscriber map_points_sub_, grid_sub_, goal_sub_, points_sub_;
  ros::Publisher plan_pub_, graph_pub_, obstacles_pub_, moving_pub_;
  ros::ServiceServer make_plan_srv_, go_to_place_srv_, clear_obstacles_srv_, save_place_srv_;
  ros::WallTimer rebuild_timer_;
  /// The services' thread, declared last: it stops before anything a service uses is destroyed.
  std::unique_ptr<ros::AsyncSpinner> service_spinner_;
};

void PlannerNodelet::onInit() {
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  std::string error = ros_params::loadPlannerParams(pnh, params_);
  if (error.empty()) error = ros_params::loadPlaces(pnh, places_);
  if (!error.empty()) {
    NODELET_ERROR("Planner not started: %s", error.c_str());
    return;
  }
  NODELET_INFO("Planner: %s", ros_params::describePlanner(params_, places_).c_str());

  ros::NodeHandle& nh = getMTNodeHandle();
  ros::NodeHandle& mt_pnh = getMTPrivateNodeHandle();
  tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
  guard_.advertise(mt_pnh);
  plan_pub_ = nh.advertise<nav_msgs::Path>("plan", 1);
  graph_pub_ = mt_pnh.advertise<visualization_msgs::MarkerArray>("graph", 1, true);
  ros::NodeHandle service_nh(nh), service_pnh(mt_pnh);
  service_nh.setCallbackQueue(&service_queue_);
  service_pnh.setCallbackQueue(&service_queue_);
  make_plan_srv_ = service_nh.advertiseService(
      "make_plan", guard_.service("make_plan", &PlannerNodelet::makePlanService, this));
  go_to_place_srv_ = service_pnh.advertiseService(
      "go_to_place", guard_.service("~go_to_place", &PlannerNodelet::goToPlaceService, this));
  save_place_srv_ = service_pnh.advertiseService(
      "save_place", guard_.service("~save_place", &PlannerNodelet::savePlaceService, this));
  rebuild_timer_ = nh.createWallTimer(
      ros::WallDuration(params_.rebuild_period),
      guard_.timer("rebuild timer", &PlannerNodelet::rebuildTimerCallback, this));
  if (params_.sites != PlannerSites::kOccupancy)
    map_points_sub_ = nh.subscribe(
        "map_points", 1, guard_.message("map_points", &PlannerNodelet::mapPointsCallback, this));
  grid_sub_ = nh.subscribe("map", 1, guard_.message("map", &PlannerNodelet::gridCallback, this));
  goal_sub_ =
      nh.subscribe("move_base_simple/goal", 1,
                   guard_.message("move_base_simple/goal", &PlannerNodelet::goalCallback, this));
  if (params_.live_obstacles) {
    live_.emplace(params_.live);
    obstacles_pub_ = mt_pnh.advertise<sensor_msgs::PointCloud2>("obstacles", 1);
    moving_pub_ = mt_pnh.advertise<sensor_msgs::PointCloud2>("moving_obstacles", 1);
    clear_obstacles_srv_ = service_pnh.advertiseService(
        "clear_obstacles",
        guard_.service("~clear_obstacles", &PlannerNodelet::clearObstaclesService, this));
    points_sub_ =
        nh.subscribe("points", 5, guard_.message("points", &PlannerNodelet::pointsCallback, this));
    NODELET_INFO(
        "Planner: live obstacles on: returns > %.2f m from the map within %.1f m, kept %.1f s; "
        "window margin %.2f m",
        params_.live.unexplained_margin, params_.live.max_range, params_.live.persistence,
        params_.live_planner.window_margin);
  }
  service_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &service_queue_);
  service_spinner_->start();
}

void PlannerNodelet::pointsCallback(const sensor_msgs::PointCloud2::ConstPtr& msg) {
  // Never wait for tf here: with the Simulator in the same manager, a wait in sim time can hold
  // the very worker thread that would advance the clock (nodelet pins single-threaded queues to
  // threads). A cloud whose tf is not there yet waits for the next cloud instead (one slot).
  sensor_msgs::PointCloud2::ConstPtr pending;
  {
    std::lock_guard<std::mutex> lock(live_mutex_);
    pending = std::move(pending_cloud_);
    pending_cloud_.reset();
  }
  if (pending && !addToLiveObstacles(*pending)) {
    std::lock_guard<std::mutex> lock(live_mutex_);
    ++live_skipped_;
    NODELET_WARN_THROTTLE(10.0,
                          "Planner: live obstacles: no tf %s <- %s at a cloud's stamp %.3f even a "
                          "cloud later: skipped (%zu skipped)",
                          params_.map_frame.c_str(), pending->header.frame_id.c_str(),
                          pending->header.stamp.toSec(), live_skipped_);
  }
  if (!addToLiveObstacles(*msg)) {
    std::lock_guard<std::mutex> lock(live_mutex_);
    pending_cloud_ = msg;
  }
}

bool PlannerNodelet::addToLiveObstacles(const sensor_msgs::PointCloud2& msg) {
  std::shared_ptr<const core::VoronoiPlanner> planner;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    planner = planner_;
  }
  if (!planner) return true;  // nothing to compare the returns with yet: dropped
  if (!tf_buffer_->canTransform(params_.map_frame, msg.header.frame_id, msg.header.stamp))
    return false;
  std::vector<Eigen::Vector2d> points;
  std::string error;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  core::Pose2 to_map;
  if (conv::fromPointCloud2(msg, points, &error)) {
    if (!conv::viewpointOf(msg, origin)) origin = Eigen::Vector2d::Zero();  // the frame's origin
    try {
      to_map = conv::fromTransformMsg(
          tf_buffer_->lookupTransform(params_.map_frame, msg.header.frame_id, msg.header.stamp)
              .transform);
    } catch (const tf2::TransformException& e) {
      error = std::string("no tf at the cloud's stamp: ") + e.what();
    }
  }
  if (!error.empty()) {
    std::lock_guard<std::mutex> lock(live_mutex_);
    ++live_skipped_;
    NODELET_WARN_THROTTLE(10.0, "Planner: live obstacles: cloud skipped: %s (%zu skipped)",
                          error.c_str(), live_skipped_);
    return true;  // handled (a bad cloud is not retried)
  }
  for (auto& p : points) p = to_map.transform(p);
  origin = to_map.transform(origin);
  sensor_msgs::PointCloud2::Ptr cloud(new sensor_msgs::PointCloud2);
  sensor_msgs::PointCloud2::Ptr moving(new sensor_msgs::PointCloud2);
  {
    std::lock_guard<std::mutex> lock(live_mutex_);
    live_->update(origin, points, conv::toSeconds(msg.header.stamp),
                  [&](const Eigen::Vector2d& p) { return planner->clearanceAt(p); });
    conv::toPointCloud2(live_->points(), *cloud);
    conv::toPointCloud2(live_->movingPoints(), *moving);
  }
  cloud->header.frame_id = moving->header.frame_id = params_.map_frame;
  cloud->header.stamp = moving->header.stamp = msg.header.stamp;
  obstacles_pub_.publish(cloud);
  moving_pub_.publish(moving);
  return true;
}

bool PlannerNodelet::clearObstaclesService(std_srvs::Empty::Request&, std_srvs::Empty::Response&) {
  std::size_t dropped = 0;
  {
    std::lock_guard<std::mutex> lock(live_mutex_);
    if (live_) {
      dropped = live_->size();
      live_->clear();
    }
  }
  NODELET_INFO("Planner: ~clear_obstacles: %zu live obstacle points dropped", dropped);
  return true;
}

std::vector<Eigen::Vector2d> PlannerNodelet::liveObstacles() {
  std::lock_guard<std::mutex> lock(live_mutex_);
  if (!live_) return {};
  live_->expire(conv::toSeconds(ros::Time::now()));
  return live_->points();
}

void PlannerNodelet::mapPointsCallback(const sensor_msgs::PointCloud2::ConstPtr& msg) {
  std::vector<Eigen::Vector2d> points;
  std::string error;
  if (msg->header.frame_id != params_.map_frame) {
    error = "frame '" + msg->header.frame_id + "' is not map_frame '" + params_.map_frame + "'";
  } else if (!conv::fromPointCloud2(*msg, points, &error)) {
    // error is set
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (!error.empty()) {
    ++bad_inputs_;
    NODELET_WARN_THROTTLE(5.0, "Planner: ignoring map_points: %s (%zu ignored)", error.c_str(),
                          bad_inputs_);
    return;
  }
  map_points_ = std::move(points);
  have_map_points_ = true;
  ++input_version_;
}

void PlannerNodelet::gridCallback(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
  io::MapServerMap grid;
  std::string error;
  if (msg->header.frame_id != params_.map_frame)
    error = "frame '" + msg->header.frame_id + "' is not map_frame '" + params_.map_frame + "'";
  else
    conv::fromOccupancyGridMsg(*msg, grid, &error);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!error.empty()) {
    ++bad_inputs_;
    NODELET_WARN_THROTTLE(5.0, "Planner: ignoring map: %s (%zu ignored)", error.c_str(),
                          bad_inputs_);
    return;
  }
  grid_ = std::move(grid);
  ++input_version_;
}

void PlannerNodelet::rebuildTimerCallback(const ros::WallTimerEvent&) {
  std::vector<Eigen::Vector2d> sites;
  std::optional<io::MapServerMap> grid;
  bool use_points = false;
  std::uint64_t version = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (input_version_ == built_version_) return;
    use_points = params_.sites == PlannerSites::kMapPoints ||
                 (params_.sites == PlannerSites::kAuto && have_map_points_);
    if (params_.require_observed_free && !grid_) return;  // wait for the free space
    if (use_points && !have_map_points_) return;          // sites: map_points, none yet
    if (!use_points && !grid_) return;
    version = input_version_;
    if (use_points) sites = map_points_;
    grid = grid_;
  }

  // Build outside the lock.
  std::optional<core::FreeMask> mask;
  if (grid) {
    io::PlannerMap from_grid = io::plannerMapFromMapServer(*grid);
    if (!use_points) sites = std::move(from_grid.sites);
    if (params_.require_observed_free) mask = std::move(from_grid.free);
  }
  if (sites.empty()) {
    std::lock_guard<std::mutex> lock(mutex_);
    built_version_ = version;
    ++bad_inputs_;
    NODELET_WARN(
        "Planner: graph not built: the new map has no sites (an empty map); plans use "
        "the previous graph%s",
        planner_ ? "" : " (none yet: no plans)");
    return;
  }
  const bool large = sites.size() > kLargeMapSites;
  if (large)
    NODELET_WARN(
        "Planner: a map of %zu sites (more than %zu): building its graph takes a while; "
        "plans use the previous graph until it is done",
        sites.size(), kLargeMapSites);
  const auto build_start = std::chrono::steady_clock::now();
  std::shared_ptr<const core::VoronoiPlanner> planner;
  std::shared_ptr<const core::NarrowPassagePlanner> passages;
  try {
    planner = std::make_shared<const core::VoronoiPlanner>(sites, params_.planner, mask);
    passages =
        std::make_shared<const core::NarrowPassagePlanner>(planner, params_.narrow_safety_margin);
    passages->narrowPlanner();  // here, not on a query's first need (RESULTS.md, session 18)
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    built_version_ = version;
    ++bad_inputs_;
    NODELET_ERROR_THROTTLE(5.0, "Planner: graph not built: %s", e.what());
    return;
  }
  if (large)
    NODELET_WARN(
        "Planner: graph rebuilt from %zu sites in %.1f s: %zu vertices, %zu edges",
        planner->sites().size(),
        std::chrono::duration<double>(std::chrono::steady_clock::now() - build_start).count(),
        planner->graph().vertexCount(), planner->graph().edgeCount());
  const core::PlannerBuildTimings& t = planner->buildTimings();
  NODELET_DEBUG(
      "Planner: graph rebuilt from %zu sites (%s): %zu vertices, %zu edges; voronoi %.2f, hull "
      "%.2f, prune %.2f, graph %.2f, total %.2f ms",
      planner->sites().size(), use_points ? "map_points" : "occupancy",
      planner->graph().vertexCount(), planner->graph().edgeCount(), t.voronoi_ms, t.hull_ms,
      t.prune_ms, t.graph_ms, t.total_ms);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    planner_ = planner;
    passages_ = passages;
    built_version_ = version;
  }
  publishMarkers(*planner, nullptr);
}

std::optional<core::Pose2> PlannerNodelet::toMapFrame(const geometry_msgs::PoseStamped& pose,
                                                      std::string& error) const {
  const core::Pose2 local = conv::fromPoseMsg(pose.pose);
  if (!local.isFinite()) {
    error = "the pose has a non-finite coordinate or orientation";
    return std::nullopt;
  }
  if (pose.header.frame_id.empty() || pose.header.frame_id == params_.map_frame) return local;
  try {
    const geometry_msgs::TransformStamped t = ros_tf::lookupTransformWall(
        *tf_buffer_, params_.map_frame, pose.header.frame_id, ros::Time(0), params_.tf_timeout);
    return conv::fromTransformMsg(t.transform) * local;
  } catch (const tf2::TransformException& e) {
    error = "no tf " + params_.map_frame + " <- " + pose.header.frame_id + ": " + e.what();
    return std::nullopt;
  }
}

std::optional<core::Pose2> PlannerNodelet::robotPose(std::string& error) const {
  try {
    const geometry_msgs::TransformStamped t = ros_tf::lookupTransformWall(
        *tf_buffer_, params_.map_frame, params_.base_frame, ros::Time(0), params_.tf_timeout);
    return conv::fromTransformMsg(t.transform);
  } catch (const tf2::TransformException& e) {
    error =
        "no robot pose (tf " + params_.map_frame + " <- " + params_.base_frame + "): " + e.what();
    return std::nullopt;
  }
}

bool PlannerNodelet::plan(const core::Pose2& start, const core::Pose2& goal, nav_msgs::Path& path,
                          std::string& reason) {
  conv::toPathMsg({}, std::nullopt, params_.map_frame, ros::Time::now(), path);
  std::shared_ptr<const core::NarrowPassagePlanner> passages;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    passages = passages_;
  }
  if (!passages) {
    reason = "no map yet (waiting for map_points / map)";
    return false;
  }
  const std::vector<Eigen::Vector2d> obstacles = liveObstacles();
  const core::PassagePlan p =
      passages->plan(start.translation(), goal.translation(), obstacles, params_.live_planner);
  const core::PlanResult& r = p.result;
  if (p.narrow)
    NODELET_WARN_THROTTLE(5.0,
                          "Planner: no route keeps safety_margin %.3f m (%s): planned "
                          "on the narrow_safety_margin %.3f m graph",
                          params_.planner.safety_margin, p.full_margin_failure.c_str(),
                          params_.narrow_safety_margin);
  if (!r.ok()) {
    reason = std::string(core::toString(r.status)) + ": " + r.reason;
    return false;
  }
  conv::toPathMsg(r.path, goal.yaw, params_.map_frame, ros::Time::now(), path);
  if (p.live.route == core::LivePlanInfo::Route::kThrough)
    NODELET_WARN_THROTTLE(5.0,
                          "Planner: no way round the live obstacles (%s): the map route through "
                          "them; the Controller stops in front of them and waits",
                          p.live.blocked_reason.c_str());
  NODELET_INFO(
      "Planner: planned (%.2f, %.2f) -> (%.2f, %.2f): %zu poses, %.2f m (%.2f m before "
      "shortcutting), min clearance %.3f m, %.3f ms; %zu live obstacle points, route %s",
      start.x, start.y, goal.x, goal.y, r.path.size(), r.length, r.length_unshortcut,
      r.min_clearance, r.total_ms, obstacles.size(),
      obstacles.empty() ? "map" : core::toString(p.live.route));
  publishMarkers(*p.planner, &r);
  return true;
}

void PlannerNodelet::publishMarkers(const core::VoronoiPlanner& planner,
                                    const core::PlanResult* plan) {
  visualization_msgs::MarkerArray::Ptr markers(new visualization_msgs::MarkerArray);
  conv::toGraphMarkers(planner, plan, params_.max_pruned_markers, params_.map_frame,
                       ros::Time::now(), *markers);
  graph_pub_.publish(markers);
}

void PlannerNodelet::goalCallback(const geometry_msgs::PoseStamped::ConstPtr& msg) {
  std::string error;
  const std::optional<core::Pose2> goal = toMapFrame(*msg, error);
  const std::optional<core::Pose2> start = goal ? robotPose(error) : std::nullopt;
  nav_msgs::Path::Ptr path(new nav_msgs::Path);
  if (!goal || !start || !plan(*start, *goal, *path, error)) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++failed_plans_;
    NODELET_WARN("Planner: goal (%s) not planned: %s", msg->header.frame_id.c_str(), error.c_str());
    return;
  }
  plan_pub_.publish(path);
}

bool PlannerNodelet::makePlanService(nav_msgs::GetPlan::Request& req,
                                     nav_msgs::GetPlan::Response& res) {
  std::string error;
  std::optional<core::Pose2> start =
      req.start.header.frame_id.empty() ? robotPose(error) : toMapFrame(req.start, error);
  const std::optional<core::Pose2> goal = start ? toMapFrame(req.goal, error) : std::nullopt;
  if (!start || !goal || !plan(*start, *goal, res.plan, error)) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++failed_plans_;
    NODELET_WARN("Planner: make_plan failed (%zu failures): %s", failed_plans_, error.c_str());
    res.plan.poses.clear();
  }
  return true;  // GetPlan reports failure as an empty path
}

bool PlannerNodelet::goToPlaceService(GoToPlace::Request& req, GoToPlace::Response& res) {
  res.success = false;
  std::optional<core::Pose2> place;
  std::string known;
  {
    std::lock_guard<std::mutex> lock(places_mutex_);
    const auto it = places_.find(req.place);
    if (it != places_.end()) place = it->second;
    for (const auto& [name, pose] : places_) known += (known.empty() ? "" : ", ") + name;
  }
  if (!place) {
    res.message =
        "unknown place '" + req.place + "' (known: " + (known.empty() ? "none" : known) + ")";
  } else {
    std::string error;
    const std::optional<core::Pose2> start = robotPose(error);
    if (start && plan(*start, *place, res.plan, error)) {
      res.success = true;
      res.message =
          "planned to " + req.place + ": " + std::to_string(res.plan.poses.size()) + " poses";
      nav_msgs::Path::Ptr path(new nav_msgs::Path(res.plan));
      plan_pub_.publish(path);
    } else {
      res.message = "no plan to " + req.place + ": " + error;
    }
  }
  if (!res.success) NODELET_WARN("Planner: go_to_place: %s", res.message.c_str());
  return true;
}

bool PlannerNodelet::savePlaceService(SavePlace::Request& req, SavePlace::Response& res) {
  res.success = false;
  std::string error;
  if (params_.places_file.empty()) {
    res.message = "no places_file parameter: nowhere to save '" + req.name + "'";
  } else if (!io::isValidPlaceName(req.name)) {
    res.message = "bad place name '" + req.name + "': [A-Za-z][A-Za-z0-9_]*";
  } else if (const std::optional<core::Pose2> pose = robotPose(error); !pose) {
    res.message = "not saved: " + error;
  } else {
    std::lock_guard<std::mutex> lock(places_mutex_);
    io::Places places = places_;
    places[req.name] = *pose;
    try {
      io::writePlaces(params_.places_file, places);  // atomic: the old file stays on failure
      places_ = std::move(places);
      res.success = true;
      char text[160];
      std::snprintf(text, sizeof(text), " = (%.3f, %.3f, %.3f) in %s, written to ", pose->x,
                    pose->y, pose->yaw, params_.map_frame.c_str());
      res.message = req.name + text + params_.places_file;
    } catch (const core::InputError& e) {
      res.message = std::string("not saved: ") + e.what();
    }
  }
  if (res.success)
    NODELET_INFO("Planner: ~save_place: %s", res.message.c_str());
  else
    NODELET_WARN("Planner: ~save_place: %s", res.message.c_str());
  return true;
}

}  // namespace sparse_nav

PLUGINLIB_EXPORT_CLASS(sparse_nav::PlannerNodelet, nodelet::Nodelet)
