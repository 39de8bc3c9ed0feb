// sparse_nav/Slam: the sparse point map SLAM (core::Mapper) behind ROS interfaces.
//
//   subscribes  points      (sensor_msgs/PointCloud2 in base_frame, from one or more
//                            LaserBridges; fields x, y and optionally vp_x, vp_y = the laser's
//                            origin in base_frame, see ros/conversions.hpp)
//               initialpose (geometry_msgs/PoseWithCovarianceStamped in map_frame, rviz's
//                            "2D Pose Estimate"): restart tracking at that pose
//   publishes   tf map_frame -> odom_frame (REP-105; map_frame -> base_frame without odometry),
//               pose (geometry_msgs/PoseWithCovarianceStamped), trajectory (nav_msgs/Path, at
//               most trajectory_max_poses poses: evenly decimated over the run, the newest in),
//               map_points (sensor_msgs/PointCloud2, latched) and map (nav_msgs/OccupancyGrid,
//               latched); the last three from a wall timer every map_publish_period s, and
//               map_points / map only when the map changed.
//               ~stats (std_msgs/Float64MultiArray, with the map timer, for long-run monitoring
//               such as bench/soak.sh): [scans registered since the last one, their mean and
//               max registration time (ms, wall), trajectory poses kept, map points, ROS
//               time now (s; a monitor then needs no /clock of its own)]
//   services    ~reset (std_srvs/Trigger): forget map and trajectory (mapping mode);
//               ~save_map (sparse_nav/SaveMap): write the map file (path "" = ~map_file_out,
//               else ~map_file) with the record of scans and the robot's pose (format 2);
//               ~load_map (sparse_nav/LoadMap): replace the map with a file (validated first;
//               in mapping mode the map and its record are continued, io/map_session.hpp);
//               ~optimize (std_srvs/Trigger): mapping mode, the batch loop closure of the whole
//               run so far (as sparse_nav_offline map runs it after a log or bag): the
//               trajectory corrected, the map rebuilt at the corrected poses and published;
//               ~relocalize (sparse_nav/Relocalize): the robot may be anywhere: the next scans
//               search the map for it (Mapper::requestRelocalization), with or without a hint.
//   loop_closure: the online back end on a worker thread (slam_back_end.hpp): ~graph
//               (visualization_msgs/MarkerArray) and ~corrections; a correction (and ~optimize's)
//               reaches map -> odom over the next publishes, max_correction_step_xy/yaw each.
//   parameters  see config/slam.yaml (ros/slam_params.hpp and every core::MapperConfig field).
//
// Odometry: with an odometry frame, clouds pass a tf2_ros::MessageFilter that holds each one
// until tf odom_frame <- base_frame exists at its stamp (tf_queue_size clouds wait; a cloud
// pushed out or too old is skipped and counted, with a throttled warning). Without one
// (odom_frame "" or use_odometry false) the prior is constant velocity and map -> base_frame is
// published.
//
// Threads and locks: clouds and initialpose arrive on the nodelet's single-threaded queue; with
// odometry, clouds are then registered on the tf filter's own thread (one at a time); the map
// timer and the services run on the multi-threaded queue, so rendering or saving a big map
// never delays a scan. mutex_ guards the mapper and its bookkeeping (see the members). Heavy
// work holds it only to copy: the timer copies map + free space and renders / converts outside;
// ~save_map takes a snapshot under it and serialises + writes outside; ~load_map reads and
// validates the file outside it and holds it only for Mapper::loadSnapshot (which validates
// again before it replaces anything). The autosave (autosave_period) and the save on shutdown
// (map_file_out) save as ~save_map does (nodelets/slam_map_storage.hpp). ~optimize copies the
// record of scans under it (shared, immutable scans), corrects and rebuilds outside it while scans
// go on into the old map, and takes it again only to bring the scans of the meantime into the new
// map and swap the maps.

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <nodelet/nodelet.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <sparse_nav/LoadMap.h>
#include <sparse_nav/Relocalize.h>
#include <sparse_nav/SaveMap.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_srvs/Trigger.h>
#include <tf2/exceptions.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/message_filter.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>
#include <unistd.h>
#include <pluginlib/class_list_macros.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "slam_back_end.hpp"
#include "sparse_nav/core/slam/backend/batch_pass.hpp"
#include "sparse_nav/core/slam/backend/correction_smoother.hpp"
#include "sparse_nav/core/common/decimate.hpp"
#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/core/slam/occupancy_render.hpp"
#include "slam_map_storage.hpp"
#include "slam_inputs.hpp"
#include "sparse_nav/io/map_file.hpp"
#include "sparse_nav/ros/callback_guard.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/params.hpp"
#include "sparse_nav/ros/slam_params.hpp"
#include "sparse_nav/ros/time_math.hpp"

namespace sparse_nav {

namespace conv = ros_conversions;
using ros_params::SlamParams;

class SlamNodelet : public nodelet::Nodelet {
 public:
  SlamNodelet() = default;
  SlamNodelet(const SlamNodelet&) = delete;
  SlamNodelet& operator=(const SlamNodelet&) = delete;
  /// Tear-down order matters (see the members): ROS 1's tf2_ros::MessageFilter destructor
  /// calls removeByID on its callback queue and re-registers a transformable callback on the
  /// buffer that it never removes. So the filter has a queue of its own (the nodelet's queue
  /// may already be gone when the manager destroys the nodelet from a worker thread: that
  /// aborted the manager with boost::lock_error), its thread stops first, and the listener
  /// (the only writer into the buffer) is gone before the filter.
  ~SlamNodelet() override {
    points_sub_.shutdown();
    map_writer_.stopAutosave();
    if (mapper_ && params_.mode == SlamParams::Mode::kMapping)
      map_writer_.saveOnShutdown(params_.map_file_out, [this] { return captureForSave(); });
    rescue_timer_.stop();
    if (filter_spinner_) filter_spinner_->stop();
    tf_listener_.reset();
    tf_filter_.reset();
  }

 private:
  using CloudFilter = tf2_ros::MessageFilter<sensor_msgs::PointCloud2>;

  void onInit() override;
  /// Every cloud: frame check and time-jump detection, then to the tf filter (or straight on).
  void cloudCallback(const sensor_msgs::PointCloud2::ConstPtr& msg);
  void cloudDropped(const sensor_msgs::PointCloud2::ConstPtr& msg,
                    tf2_ros::FilterFailureReason reason);
  /// Re-adds the clouds the tf filter forgot (TfFilterLedger, slam_inputs.hpp), with a
  /// warning; both kinds counted.
  void rescueStuckClouds(const ros::WallTimerEvent& event);
  /// A cloud whose odometry is available (or no odometry is used): register and publish.
  void processCloud(const sensor_msgs::PointCloud2::ConstPtr& msg);
  using Cloud = SlamCloud;
  /// Registers clouds of one instant (one per laser; the first one's stamp) and publishes.
  void registerGroup(const std::vector<Cloud>& group);
  void initialPoseCallback(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg);
  void mapTimerCallback(const ros::WallTimerEvent& event);
  bool resetService(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool saveMapService(SaveMap::Request& req, SaveMap::Response& res);
  bool loadMapService(LoadMap::Request& req, LoadMap::Response& res);
  bool optimizeService(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool relocalizeService(Relocalize::Request& req, Relocalize::Response& res);
  /// What a save writes, copied under mutex_ (taken here).
  MapSaveCapture captureForSave();
  /// The mapper's trajectory as nav_msgs/Path, when it changed since the last one.
  void publishTrajectory();
  /// The map and its record start again (reset, time jump, load); with mutex_ held.
  void restartRecord(bool covers_map);
  /// Forgets map, trajectory and record (~reset, a time jump in mapping); with mutex_ held.
  void resetMap();
  /// Reads and validates `path` and replaces the live map; "" on success, else the reason (the
  /// live map is untouched then).
  std::string loadMapFile(const std::string& path);
  void publishPose(const ros::Time& stamp, const core::ScanUpdate& update);

  // Parameters: written in onInit only, read-only afterwards.
  SlamParams params_;
  /// Every callback runs through it (declared before the ROS handles, which it outlives).
  ros_guard::CallbackGuard guard_{"Slam"};

  // mutex_ guards everything below: the mapper, the per-scan stamps of its trajectory, the
  // map version counters, the last stamp seen (time-jump detection) and the counters.
  std::mutex mutex_;
  std::unique_ptr<core::Mapper> mapper_;
  std::vector<ros::Time> stamps_;        ///< one per mapper trajectory entry
  std::uint64_t map_version_ = 0;        ///< bumped on every insertion, reset and load
  std::uint64_t published_version_ = 0;  ///< map_version_ last published (0: nothing yet)
  std::uint64_t trajectory_version_ = 0, published_trajectory_version_ = 0;
  ros::Time last_stamp_;   ///< newest cloud stamp seen since the last reset
  bool have_map_ = false;  ///< localization: a map was loaded (clouds wait for one)
  std::size_t clouds_ = 0, bad_clouds_ = 0, no_odometry_ = 0, time_jumps_ = 0, no_map_ = 0;
  /// Mapping with record_scans: every scan since the map started, for ~optimize. It covers the
  /// map only when the map was built from these scans alone (not after ~load_map).
  core::BatchPass record_;
  bool record_covers_map_ = true;
  /// Scans at the record's start from a loaded map file: not in mapper_->trajectory() (nor in
  /// stamps_) until an ~optimize rebuilds the map from the whole record.
  std::size_t record_loaded_ = 0;
  std::vector<core::BatchLoop> last_loops_;  ///< of the last ~optimize (saved with the map)
  std::uint64_t map_generation_ = 0;         ///< bumped when the map is reset or replaced
  /// One ~optimize at a time (taken before mutex_, never while holding it).
  std::mutex optimize_mutex_;
  /// ~save_map, the autosave and the save on shutdown: one at a time, outside mutex_.
  SlamMapWriter map_writer_;

  /// Spreads back-end corrections over the next map -> odom publishes.
  std::optional<core::CorrectionSmoother> smoother_;
  /// Per-scan time of registerGroup (the scan callback's work, ms wall), for the latency
  /// percentiles in the ~optimize answer (4 bytes a scan, at most 1 M; cleared with the map).
  std::vector<float> callback_ms_;
  /// Registration times since the last ~stats (ms, wall).
  std::size_t timed_scans_ = 0;
  double scan_ms_sum_ = 0.0, scan_ms_max_ = 0.0;

  /// Clouds of the current instant waiting for the other lasers (lasers > 1), guarded by
  /// group_mutex_ (taken before mutex_, never while holding it).
  std::mutex group_mutex_;
  LaserGroup group_{1, 0.0};  ///< made in onInit from lasers and merge_window

  // The ROS handles come last so they are destroyed first: no callback can then run against a
  // destroyed mutex_ or mapper_ while the nodelet unloads (the filter before the tf buffer).
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_broadcaster_;
  // Clouds handed to the tf filter and not yet delivered or dropped, for the rescue timer
  // (only tf's own buffer lock is taken under the ledger's lock).
  TfFilterLedger filter_ledger_;
  ros::WallTimer rescue_timer_;
  ros::CallbackQueue filter_queue_;  ///< the filter's callbacks (processCloud), own thread
  std::unique_ptr<CloudFilter> tf_filter_;
  std::unique_ptr<ros::AsyncSpinner> filter_spinner_;
  ros::Subscriber points_sub_, initial_pose_sub_;
  ros::Publisher pose_pub_, trajectory_pub_, map_points_pub_, map_pub_, stats_pub_;
  ros::ServiceServer reset_srv_, save_srv_, load_srv_, optimize_srv_, relocalize_srv_;
  ros::WallTimer map_timer_;
  /// loop_closure: the worker (its thread reaches mutex_ and mapper_ through its hooks), so it
  /// is declared last and stopped first.
  std::unique_ptr<SlamBackEnd> back_end_;
  /// Starts back_end_ (onInit, after the publishers).
  void startBackEnd();
  /// "p50 / p99 / max ms over N scans" of callback_ms_; with mutex_ held.
  std::string callbackLatency() const;
};

void SlamNodelet::onInit() {
  if (const std::string error = ros_params::loadSlamParams(getPrivateNodeHandle(), params_);
      !error.empty()) {
    NODELET_ERROR("Slam not started: %s", error.c_str());
    return;
  }
  try {
    mapper_ = std::make_unique<core::Mapper>(params_.mapper);
  } catch (const std::invalid_argument& e) {  // validated above; kept as a second line
    NODELET_ERROR("Slam not started: parameter %s", e.what());
    return;
  }
  record_ = core::BatchPass(params_.back_end);  // the batch pass's rules, as the back end's
  // Mapping from a known start (e.g. the simulator's start pose): the map frame is then the
  // frame initial_pose is given in, so named places in that frame stay valid.
  if (params_.mode == SlamParams::Mode::kMapping && params_.initial_pose)
    mapper_->setPose(*params_.initial_pose);
  // Localization needs its map; mapping continues map_file when it exists (else it is a new
  // map, saved there by ~save_map).
  if (!params_.map_file.empty() && (params_.mode == SlamParams::Mode::kLocalization ||
                                    ::access(params_.map_file.c_str(), F_OK) == 0)) {
    if (const std::string error = loadMapFile(params_.map_file); !error.empty()) {
      NODELET_ERROR("Slam not started: parameter map_file: %s", error.c_str());
      return;
    }
  } else if (!params_.map_file.empty()) {
    NODELET_INFO("Slam: map_file '%s' does not exist: a new map", params_.map_file.c_str());
  }
  smoother_.emplace(params_.max_correction_step_xy, params_.max_correction_step_yaw);
  NODELET_INFO("Slam: %s; mapper:\n%s", ros_params::describe(params_).c_str(),
               ros_params::describe(params_.mapper).c_str());
  group_ = LaserGroup(params_.lasers, params_.merge_window);

  ros::NodeHandle& nh = getNodeHandle();
  ros::NodeHandle& mt_nh = getMTNodeHandle();
  ros::NodeHandle& mt_pnh = getMTPrivateNodeHandle();
  tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
  tf_broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  if (params_.odometry()) {
    // The filter's callbacks run on a queue and thread of their own (see the destructor).
    tf_filter_ = std::make_unique<CloudFilter>(*tf_buffer_, params_.odom_frame,
                                               params_.tf_queue_size, &filter_queue_);
    tf_filter_->registerCallback([this](const sensor_msgs::PointCloud2::ConstPtr& msg) {
      guard_.run("points (tf filter)", [&] { processCloud(msg); });
    });
    tf_filter_->registerFailureCallback(
        [this](const sensor_msgs::PointCloud2::ConstPtr& msg, tf2_ros::FilterFailureReason reason) {
          guard_.run("points (tf filter failure)", [&] { cloudDropped(msg, reason); });
        });
    filter_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &filter_queue_);
    filter_spinner_->start();
  }
  guard_.advertise(getPrivateNodeHandle());
  pose_pub_ = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("pose", 10);
  trajectory_pub_ = mt_nh.advertise<nav_msgs::Path>("trajectory", 1, true);
  map_points_pub_ = mt_nh.advertise<sensor_msgs::PointCloud2>("map_points", 1, true);
  map_pub_ = mt_nh.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
  stats_pub_ = mt_pnh.advertise<std_msgs::Float64MultiArray>("stats", 1);
  reset_srv_ =
      mt_pnh.advertiseService("reset", guard_.service("~reset", &SlamNodelet::resetService, this));
  save_srv_ = mt_pnh.advertiseService(
      "save_map", guard_.service("~save_map", &SlamNodelet::saveMapService, this));
  load_srv_ = mt_pnh.advertiseService(
      "load_map", guard_.service("~load_map", &SlamNodelet::loadMapService, this));
  optimize_srv_ = mt_pnh.advertiseService(
      "optimize", guard_.service("~optimize", &SlamNodelet::optimizeService, this));
  relocalize_srv_ = mt_pnh.advertiseService(
      "relocalize", guard_.service("~relocalize", &SlamNodelet::relocalizeService, this));
  map_timer_ =
      mt_nh.createWallTimer(ros::WallDuration(params_.map_publish_period),
                            guard_.timer("map timer", &SlamNodelet::mapTimerCallback, this));
  if (params_.mode == SlamParams::Mode::kMapping)
    map_writer_.startAutosave(mt_nh, guard_, params_.autosave_period, params_.map_file_out,
                              [this] { return captureForSave(); });
  if (tf_filter_)
    rescue_timer_ =
        mt_nh.createWallTimer(ros::WallDuration(0.1),
                              guard_.timer("rescue timer", &SlamNodelet::rescueStuckClouds, this));
  initial_pose_sub_ = nh.subscribe(
      "initialpose", 2, guard_.message("initialpose", &SlamNodelet::initialPoseCallback, this));
  if (params_.loop_closure && params_.mode == SlamParams::Mode::kMapping) startBackEnd();
  points_sub_ =
      nh.subscribe("points", 10, guard_.message("points", &SlamNodelet::cloudCallback, this));
}

void SlamNodelet::cloudCallback(const sensor_msgs::PointCloud2::ConstPtr& msg) {
  const ros::Time stamp = msg->header.stamp;
  bool jumped = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (msg->header.frame_id != params_.base_frame) {
      ++bad_clouds_;
      NODELET_WARN_THROTTLE(5.0,
                            "Slam: dropping cloud: frame '%s' is not base_frame '%s' (%zu "
                            "dropped)",
                            msg->header.frame_id.c_str(), params_.base_frame.c_str(), bad_clouds_);
      return;
    }
    // A zero stamp means "latest" to tf2 and "no time" to the time-jump rule: never mapped.
    if (stamp.isZero()) {
      ++bad_clouds_;
      NODELET_WARN_THROTTLE(5.0, "Slam: dropping cloud: its stamp is 0 (unset) (%zu dropped)",
                            bad_clouds_);
      return;
    }
    // Detected here, before the tf filter: after a jump the odometry of the new timeline may
    // be older than the buffer's newest data and would never pass the filter otherwise. (Not
    // last_stamp_ - Duration(tolerance): below 0 for stamps under the tolerance, that threw and
    // took the manager down.)
    if (!last_stamp_.isZero() &&
        ros_time::olderThan(stamp, last_stamp_, params_.time_jump_tolerance)) {
      ++time_jumps_;
      if (params_.mode == SlamParams::Mode::kMapping) {
        // A bag restarted or looped: the map belongs to the old timeline.
        NODELET_WARN("Slam: time jumped back from %.3f to %.3f s: map and trajectory reset",
                     last_stamp_.toSec(), stamp.toSec());
        resetMap();
      } else {
        // Localization keeps its (loaded) map; tracking goes on from the last pose.
        NODELET_WARN("Slam: time jumped back from %.3f to %.3f s: odometry chain restarted",
                     last_stamp_.toSec(), stamp.toSec());
        mapper_->setPose(mapper_->pose());
      }
      tf_buffer_->clear();
      jumped = true;
      last_stamp_ = stamp;  // the new timeline
    }
    if (last_stamp_.isZero() || stamp > last_stamp_) last_stamp_ = stamp;
  }
  if (jumped) {
    // Outside mutex_: clear() waits for a running filter callback, which may want mutex_.
    if (tf_filter_) {
      tf_filter_->clear();
      filter_ledger_.clear();
    }
    std::lock_guard<std::mutex> lock(group_mutex_);
    group_.clear();
  }
  if (!tf_filter_) {
    processCloud(msg);
    return;
  }
  filter_ledger_.add(msg);
  tf_filter_->add(msg);
}

void SlamNodelet::rescueStuckClouds(const ros::WallTimerEvent&) {
  const TfFilterLedger::Stuck stuck =
      filter_ledger_.collect(ros::WallTime::now(), ros::WallDuration(0.2), [&](const ros::Time& t) {
        return tf_buffer_->canTransform(params_.odom_frame, params_.base_frame, t);
      });
  if (stuck.lost > 0)
    NODELET_WARN_THROTTLE(5.0,
                          "Slam: a cloud stuck in the tf filter was overtaken by newer ones, "
                          "skipping (%zu skipped so)",
                          stuck.lost);
  if (stuck.readd.empty()) return;
  NODELET_WARN_THROTTLE(5.0, "Slam: re-adding a cloud stuck in the tf filter (%zu so far)",
                        stuck.rescued);
  for (const auto& msg : stuck.readd) tf_filter_->add(msg);  // transformable now: delivered at once
}

void SlamNodelet::cloudDropped(const sensor_msgs::PointCloud2::ConstPtr& msg,
                               tf2_ros::FilterFailureReason reason) {
  if (!filter_ledger_.leave(msg)) return;  // a stale copy of a rescued cloud
  std::lock_guard<std::mutex> lock(mutex_);
  ++no_odometry_;
  const char* why = reason == tf2_ros::filter_failure_reasons::OutTheBack
                        ? "older than the tf buffer"
                        : "pushed out of the queue while waiting";
  NODELET_WARN_THROTTLE(5.0,
                        "Slam: no tf %s <- %s at cloud stamp %.3f (%s), skipping (%zu skipped)",
                        params_.odom_frame.c_str(), params_.base_frame.c_str(),
                        msg->header.stamp.toSec(), why, no_odometry_);
}

void SlamNodelet::processCloud(const sensor_msgs::PointCloud2::ConstPtr& msg) {
  if (tf_filter_ && !filter_ledger_.leave(msg)) return;  // rescued meanwhile, or cleared
  Cloud cloud;
  cloud.stamp = msg->header.stamp;
  std::string error;
  if (!conv::fromPointCloud2(*msg, cloud.sensor.points, &error)) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++bad_clouds_;
    NODELET_WARN_THROTTLE(5.0, "Slam: dropping cloud: %s (%zu dropped)", error.c_str(),
                          bad_clouds_);
    return;
  }
  // Clouds without a viewpoint (not from LaserBridge) are taken as seen from the base origin.
  cloud.has_viewpoint = conv::viewpointOf(*msg, cloud.sensor.sensor_origin);

  if (params_.odometry()) {
    try {  // available: the filter let the cloud through
      cloud.odometry = conv::fromTransformMsg(
          tf_buffer_->lookupTransform(params_.odom_frame, params_.base_frame, cloud.stamp)
              .transform);
    } catch (const tf2::TransformException& e) {  // e.g. the buffer was cleared since
      std::lock_guard<std::mutex> lock(mutex_);
      ++no_odometry_;
      NODELET_WARN_THROTTLE(5.0, "Slam: no tf %s <- %s at the cloud stamp, skipping (%zu): %s",
                            params_.odom_frame.c_str(), params_.base_frame.c_str(), no_odometry_,
                            e.what());
      return;
    }
  }
  if (params_.lasers == 1) {
    std::vector<Cloud> one(1, std::move(cloud));
    registerGroup(one);
    return;
  }
  // Several lasers: one cloud per laser (viewpoint) within merge_window of the first.
  std::lock_guard<std::mutex> lock(group_mutex_);
  for (const std::vector<Cloud>& group : group_.add(std::move(cloud))) registerGroup(group);
}

void SlamNodelet::registerGroup(const std::vector<Cloud>& clouds) {
  const auto callback_start = std::chrono::steady_clock::now();
  // The earliest cloud gives the stamp (lasers' clouds may arrive in any order).
  std::vector<const Cloud*> group;
  for (const Cloud& c : clouds) group.push_back(&c);
  std::sort(group.begin(), group.end(),
            [](const Cloud* a, const Cloud* b) { return a->stamp < b->stamp; });
  const Cloud& first = *group.front();
  const ros::Time stamp = first.stamp;
  // Later clouds into the base frame at the first one's stamp, by the odometry in between
  // (without odometry the few ms between lasers are neglected).
  std::vector<core::SensorPoints> sensors;
  sensors.reserve(group.size());
  for (const Cloud* cloud : group) {
    const Cloud& c = *cloud;
    if (&c == &first || !first.odometry || !c.odometry) {
      sensors.push_back(c.sensor);
      continue;
    }
    const core::Pose2 first_from_c = core::Pose2::between(*first.odometry, *c.odometry);
    core::SensorPoints moved;
    moved.sensor_origin = first_from_c.transform(c.sensor.sensor_origin);
    moved.points.reserve(c.sensor.points.size());
    for (const Eigen::Vector2d& p : c.sensor.points)
      moved.points.push_back(first_from_c.transform(p));
    sensors.push_back(std::move(moved));
  }

  core::ScanUpdate update;
  core::Pose2 shown;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (params_.mode == SlamParams::Mode::kLocalization && !have_map_) {
      ++no_map_;
      NODELET_WARN_THROTTLE(10.0,
                            "Slam: localization mode without a map: call ~load_map or set "
                            "~map_file (%zu clouds skipped)",
                            no_map_);
      return;
    }
    clouds_ += group.size();
    const auto t0 = std::chrono::steady_clock::now();
    update = mapper_->processPoints(sensors, conv::toSeconds(stamp), first.odometry);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ++timed_scans_;
    scan_ms_sum_ += ms;
    scan_ms_max_ = std::max(scan_ms_max_, ms);
    stamps_.push_back(stamp);
    if (params_.record_scans && params_.mode == SlamParams::Mode::kMapping && record_covers_map_) {
      record_.record(sensors, conv::toSeconds(stamp), update, first.odometry, *mapper_);
      if (back_end_) back_end_->notify();
    }
    // Bounded memory in long runs: in localization the trajectory is only a record, so the
    // newest trajectory_max_poses are kept (trimmed a quarter at a time: amortised O(1) per
    // scan). Mapping keeps it all (32 bytes a scan: the whole run's Path, decimated; with loop
    // closure the back end's pose graph indexes it).
    const auto keep = static_cast<std::size_t>(params_.trajectory_max_poses);
    if (params_.mode == SlamParams::Mode::kLocalization && stamps_.size() > keep + keep / 4) {
      const std::size_t dropped = std::min(mapper_->trimTrajectory(keep), stamps_.size());
      stamps_.erase(stamps_.begin(), stamps_.begin() + static_cast<std::ptrdiff_t>(dropped));
    }
    if (update.inserted > 0 || update.optimized) ++map_version_;
    ++trajectory_version_;
    // What map -> base_link shows: the estimate, or on the way to it after a correction.
    shown = smoother_->publish(update.pose);
  }

  // tf: map -> odom = map<-base * (odom<-base)^-1, future-dated by transform_tolerance so that
  // lookups of map -> base_link at the latest odometry time succeed between scans.
  geometry_msgs::TransformStamped tf;
  tf.header.stamp = ros_time::addClamped(stamp, params_.transform_tolerance);
  tf.header.frame_id = params_.map_frame;
  if (first.odometry) {
    tf.child_frame_id = params_.odom_frame;
    tf.transform = conv::toTransformMsg(shown * first.odometry->inverse());
  } else {
    tf.child_frame_id = params_.base_frame;
    tf.transform = conv::toTransformMsg(shown);
  }
  tf_broadcaster_->sendTransform(tf);
  publishPose(stamp, update);  // the estimate itself (what the back end and a replay judge)
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - callback_start)
          .count();
  std::lock_guard<std::mutex> lock(mutex_);
  // Bounded in long runs (localization never resets): the newest half is kept past 1 M scans.
  if (callback_ms_.size() >= (1u << 20))
    callback_ms_.erase(callback_ms_.begin(), callback_ms_.begin() + (1 << 19));
  callback_ms_.push_back(static_cast<float>(ms));
}

void SlamNodelet::initialPoseCallback(
    const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
  if (!msg->header.frame_id.empty() && msg->header.frame_id != params_.map_frame) {
    NODELET_WARN("Slam: ignoring initialpose in frame '%s' (expected '%s')",
                 msg->header.frame_id.c_str(), params_.map_frame.c_str());
    return;
  }
  const core::Pose2 pose = conv::fromPoseMsg(msg->pose.pose);
  if (!pose.isFinite()) {
    NODELET_WARN("Slam: ignoring a non-finite initialpose");
    return;
  }
  // The odometry at the click's stamp (latest when unstamped), so that the motion between the
  // click and the next scan is kept in that scan's prior.
  std::optional<core::Pose2> odometry;
  if (params_.odometry()) {
    try {
      odometry = conv::fromTransformMsg(
          tf_buffer_->lookupTransform(params_.odom_frame, params_.base_frame, msg->header.stamp)
              .transform);
    } catch (const tf2::TransformException& e) {
      NODELET_WARN("Slam: initialpose taken without odometry (tf %s <- %s: %s)",
                   params_.odom_frame.c_str(), params_.base_frame.c_str(), e.what());
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  mapper_->setPose(pose, odometry);
  NODELET_INFO("Slam: tracking restarted at initialpose (%.3f, %.3f, %.3f)", pose.x, pose.y,
               pose.yaw);
}

void SlamNodelet::publishPose(const ros::Time& stamp, const core::ScanUpdate& update) {
  geometry_msgs::PoseWithCovarianceStamped::Ptr msg(new geometry_msgs::PoseWithCovarianceStamped);
  msg->header.stamp = stamp;
  msg->header.frame_id = params_.map_frame;
  msg->pose.pose = conv::toPoseMsg(update.pose);
  // Covariance (x, y, yaw): from the ICP J^T J (scaled to info_effective_points independent
  // points, as the pose graph does) when registered; a loose 1 m / 0.5 rad otherwise.
  const core::MapperConfig& config = params_.mapper;
  Eigen::Matrix3d cov = Eigen::Vector3d(1.0, 1.0, 0.25).asDiagonal();
  if (update.status == core::ScanUpdate::Status::kRegistered && update.icp.inliers > 0) {
    const double sigma = std::max(update.icp.rms_residual, config.info_sigma_min);
    const double scale =
        std::min(1.0, config.info_effective_points / static_cast<double>(update.icp.inliers));
    const Eigen::Matrix3d info =
        update.icp.hessian * scale / (sigma * sigma) + Eigen::Matrix3d::Identity() * 1e-6;
    const Eigen::Matrix3d c = info.inverse();
    if (c.allFinite()) cov = c;
  } else if (update.status == core::ScanUpdate::Status::kFirst) {
    cov.setZero();
  } else {
    // Rejected: the motion model's uncertainty since the last registered scan; while lost at
    // least the loose 1 m / 0.5 rad.
    cov = update.dead_reckoning_covariance;
    if (update.tracking == core::TrackingState::kLost)
      cov = cov.cwiseMax(Eigen::Matrix3d(Eigen::Vector3d(1.0, 1.0, 0.25).asDiagonal()));
  }
  if (update.tracking == core::TrackingState::kRelocalizing) {
    // A relocalization not yet confirmed by the following scans: at least 0.3 m / 0.1 rad.
    cov = cov.cwiseMax(Eigen::Matrix3d(Eigen::Vector3d(0.09, 0.09, 0.01).asDiagonal()));
  }
  // Tracking state in the log (issue 12): lost / recovered, throttled.
  if (update.became_lost || update.tracking == core::TrackingState::kLost)
    NODELET_WARN_THROTTLE(5.0,
                          "Slam: lost: scans rejected, not mapping, relocalizing (pose "
                          "sigma %.2f m)",
                          std::sqrt(std::max(cov(0, 0), cov(1, 1))));
  if (update.relocalized)
    NODELET_INFO_THROTTLE(1.0, "Slam: relocalized at (%.2f, %.2f, %.2f), confirming", update.pose.x,
                          update.pose.y, update.pose.yaw);
  if (update.recovered)
    NODELET_INFO_THROTTLE(1.0, "Slam: recovered at (%.2f, %.2f, %.2f), mapping again",
                          update.pose.x, update.pose.y, update.pose.yaw);
  const int idx[3] = {0, 1, 5};  // x, y, yaw in the 6 x 6 row-major covariance
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) msg->pose.covariance[idx[r] * 6 + idx[c]] = cov(r, c);
  pose_pub_.publish(msg);
}

void SlamNodelet::publishTrajectory() {
  std::vector<core::Pose2> trajectory;
  std::vector<ros::Time> stamps;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (trajectory_version_ == published_trajectory_version_) return;
    // Only the poses the Path shows are copied (a mapping run's trajectory grows for ever).
    const std::vector<core::Pose2>& all = mapper_->trajectory();
    const std::size_t n = std::min(all.size(), stamps_.size());
    for (const std::size_t i :
         core::decimatedIndices(n, static_cast<std::size_t>(params_.trajectory_max_poses))) {
      trajectory.push_back(all[i]);
      stamps.push_back(stamps_[i]);
    }
    published_trajectory_version_ = trajectory_version_;
  }
  nav_msgs::Path::Ptr path(new nav_msgs::Path);
  path->header.frame_id = params_.map_frame;
  path->header.stamp = stamps.empty() ? ros::Time::now() : stamps.back();
  path->poses.resize(trajectory.size());  // one stamp per pose, copied together above
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    path->poses[i].header.frame_id = params_.map_frame;
    path->poses[i].header.stamp = stamps[i];
    path->poses[i].pose = conv::toPoseMsg(trajectory[i]);
  }
  trajectory_pub_.publish(path);
}

void SlamNodelet::mapTimerCallback(const ros::WallTimerEvent&) {
  publishTrajectory();
  // Copy under the lock, convert and render outside it.
  std::optional<core::SparsePointMap2> map;
  std::optional<core::FreeSpaceGrid> free;
  std_msgs::Float64MultiArray::Ptr stats(new std_msgs::Float64MultiArray);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stats->data = {static_cast<double>(timed_scans_),
                   timed_scans_ > 0 ? scan_ms_sum_ / static_cast<double>(timed_scans_) : 0.0,
                   scan_ms_max_,
                   static_cast<double>(mapper_->trajectory().size()),
                   static_cast<double>(mapper_->map().size()),
                   ros::Time::now().toSec()};
    timed_scans_ = 0;
    scan_ms_sum_ = scan_ms_max_ = 0.0;
    if (map_version_ != published_version_) {
      map.emplace(mapper_->map());
      free.emplace(mapper_->freeSpace());
      published_version_ = map_version_;
    }
  }
  const ros::Time now = ros::Time::now();
  stats_pub_.publish(stats);

  if (!map) return;

  sensor_msgs::PointCloud2::Ptr cloud(new sensor_msgs::PointCloud2);
  cloud->header.frame_id = params_.map_frame;
  cloud->header.stamp = now;
  std::vector<Eigen::Vector2d> positions;
  positions.reserve(map->size());
  for (const auto& p : map->points()) positions.push_back(p.position);
  conv::toPointCloud2(positions, *cloud);
  map_points_pub_.publish(cloud);

  try {
    const core::OccupancyGridData grid = core::renderOccupancy(*map, *free, params_.map_resolution);
    nav_msgs::OccupancyGrid::Ptr msg(new nav_msgs::OccupancyGrid);
    msg->header.frame_id = params_.map_frame;
    msg->header.stamp = now;
    msg->info.map_load_time = now;
    conv::toOccupancyGridMsg(grid, *msg);
    map_pub_.publish(msg);
  } catch (const std::invalid_argument& e) {
    NODELET_WARN_THROTTLE(30.0, "Slam: occupancy grid not rendered: %s", e.what());
  }
}

bool SlamNodelet::resetService(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (params_.mode == SlamParams::Mode::kLocalization) {
    res.success = false;
    res.message = "localization mode: the loaded map is kept (use ~load_map to replace it)";
    return true;
  }
  resetMap();
  last_stamp_ = ros::Time();
  res.success = true;
  res.message = "map and trajectory reset";
  NODELET_INFO("Slam: reset by service");
  return true;
}

bool SlamNodelet::saveMapService(SaveMap::Request& req, SaveMap::Response& res) {
  const std::string& default_path =
      params_.map_file_out.empty() ? params_.map_file : params_.map_file_out;
  const std::string path = req.path.empty() ? default_path : req.path;
  if (path.empty()) {
    res.success = false;
    res.message = "no path given and parameters map_file_out and map_file are empty";
    return true;
  }
  const SlamMapWriter::Result r = map_writer_.write(path, captureForSave());
  res.success = r.ok;
  res.message = r.message;
  if (r.ok)
    NODELET_INFO("Slam: %s", r.message.c_str());
  else
    NODELET_WARN("Slam: save_map failed: %s", r.message.c_str());
  return true;
}

std::string SlamNodelet::loadMapFile(const std::string& path) {
  io::MapFile file;
  try {
    // Reads and validates everything, unlocked: the Slam's own map file (any version), or a
    // map_server map (gmapping, slam_toolbox, a floor plan) converted to map points and free
    // space.
    file = readSlamMap(path, params_.mapper.map.eps_d, params_.mapper.free_space.resolution);
  } catch (const std::exception& e) {
    return e.what();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  std::string loaded;
  try {  // validates first; throws before replacing anything
    loaded = loadIntoSlam(file, path, params_.mode == SlamParams::Mode::kMapping,
                          params_.initial_pose, *mapper_, record_);
  } catch (const std::exception& e) {
    return std::string("map not loaded: ") + e.what();
  }
  stamps_.clear();
  ++map_generation_;
  record_covers_map_ = !record_.empty();  // a continued map's record goes on
  record_loaded_ = record_.size();
  last_loops_ = file.loops;
  have_map_ = true;
  ++map_version_;
  ++trajectory_version_;
  if (!loaded.empty()) NODELET_INFO("Slam: %s", loaded.c_str());
  return {};
}

bool SlamNodelet::loadMapService(LoadMap::Request& req, LoadMap::Response& res) {
  const std::string path = req.path.empty() ? params_.map_file : req.path;
  if (path.empty()) {
    res.success = false;
    res.message = "no path given and parameter map_file is empty";
    return true;
  }
  if (const std::string error = loadMapFile(path); !error.empty()) {
    res.success = false;
    res.message = error;
    NODELET_WARN("Slam: load_map failed, live map kept: %s", error.c_str());
    return true;
  }
  std::size_t points = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    points = mapper_->map().size();
  }
  res.success = true;
  res.message = "loaded " + std::to_string(points) + " points from " + path;
  NODELET_INFO("Slam: %s", res.message.c_str());
  return true;
}

void SlamNodelet::resetMap() {
  mapper_->reset();
  stamps_.clear();
  callback_ms_.clear();
  restartRecord(true);
  ++map_version_;
  ++trajectory_version_;
}

void SlamNodelet::restartRecord(bool covers_map) {
  record_.clear();
  record_covers_map_ = covers_map;
  record_loaded_ = 0;
  last_loops_.clear();
  ++map_generation_;
}

MapSaveCapture SlamNodelet::captureForSave() {
  MapSaveCapture c;
  std::lock_guard<std::mutex> lock(mutex_);
  c.map = mapper_->snapshot();  // copies; converting and writing happen unlocked
  c.pose = mapper_->pose();
  if (params_.mode == SlamParams::Mode::kMapping && record_covers_map_ && !record_.empty() &&
      record_.size() == record_loaded_ + mapper_->trajectory().size()) {
    c.record = record_;  // shares the recorded scans
    c.loops = last_loops_;
  }
  c.map_version = map_version_;
  return c;
}

bool SlamNodelet::optimizeService(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  // With the online back end its worker holds the mutex for one iteration at a time: wait for it.
  std::unique_lock<std::mutex> running(optimize_mutex_, std::defer_lock);
  if (back_end_)
    running.lock();
  else
    running.try_lock();
  res.success = false;
  if (!running) {
    res.message = "an optimisation is already running";
    return true;
  }
  core::BatchPass record;
  core::OdometryNoiseAlphas noise;
  std::uint64_t generation = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (params_.mode != SlamParams::Mode::kMapping)
      res.message = "localization mode: the loaded map is not optimised";
    else if (!params_.record_scans)
      res.message = "record_scans is false: no scans recorded";
    else if (!record_covers_map_)
      res.message =
          "the map was loaded from a file without a record of scans (format 1, a map_server map "
          "or saved without record_scans): its scans cannot be corrected (~reset first)";
    else if (record_.size() < 2 || record_.size() != record_loaded_ + mapper_->trajectory().size())
      res.message = "nothing to optimise yet (" + std::to_string(record_.size()) + " scans)";
    if (!res.message.empty()) return true;
    record = record_;  // shares the recorded scans
    // The odometry edges take the front end's noise estimate without the registrations' own
    // error, as sparse_nav_offline's batch pass does.
    noise = mapper_->odometryNoise().odometryOnly(params_.mapper.info_floor_xy,
                                                  params_.mapper.info_floor_yaw);
    generation = map_generation_;
  }
  core::BatchPassResult result = record.run(params_.mapper, &noise);
  const std::size_t corrected = result.scans;
  // As the online back end's hand-over: the scans of the meantime outside the lock, mostly.
  for (int round = 0; round < 3; ++round) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (generation != map_generation_ || record_.size() <= result.scans + 2) break;
      record = record_;
    }
    record.catchUp(result, record.size());
  }
  core::Pose2 correction;
  std::size_t points = 0;
  std::string latency;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (generation != map_generation_) {
      res.message = "the map was reset or replaced during the optimisation: result dropped";
      return true;
    }
    const core::Pose2 base_before = mapper_->pose();
    correction = record_.adopt(result, *mapper_);  // the scans of the meantime, and tracking
    mapper_ = std::move(result.map);
    if (record_loaded_ > 0) {  // the loaded sessions' scans are in the trajectory now
      stamps_.clear();
      for (std::size_t k = 0; k < record_.size(); ++k) stamps_.emplace_back(record_.stamp(k));
      record_loaded_ = 0;
    }
    last_loops_ = result.result.loops;
    points = mapper_->map().size();
    smoother_->correct(correction, base_before);
    if (back_end_) back_end_->rebase(record_.poses(), generation);
    latency = callbackLatency();
    ++map_version_;
    ++trajectory_version_;
  }
  publishTrajectory();  // at once: a caller (bag_player) reads the corrected one next
  char text[480];
  std::snprintf(text, sizeof(text),
                "%zu scans, %d loops over %d keyframes%s; %.0f ms + %.0f ms map rebuild, %zu map "
                "points; pose moved by (%.3f m, %.3f m, %.4f rad); scan callback %s",
                corrected, result.result.kept, result.result.keyframes,
                result.result.applied ? "" : " (no loop, or all agree: poses kept)", result.ms,
                result.rebuild_ms, points, correction.x, correction.y, correction.yaw,
                latency.c_str());
  res.success = true;
  res.message = text;
  NODELET_INFO("Slam: ~optimize: %s", text);
  if (back_end_)
    NODELET_INFO("Slam: online back end at ~optimize: %s", back_end_->summary().c_str());
  return true;
}

void SlamNodelet::startBackEnd() {
  SlamBackEnd::Hooks hooks;
  hooks.snapshot = [this] {
    SlamBackEnd::Snapshot snap;
    std::lock_guard<std::mutex> lock(mutex_);
    snap.generation = map_generation_;
    snap.usable = params_.record_scans && record_covers_map_ &&
                  record_.size() == mapper_->trajectory().size();
    if (!snap.usable) return snap;
    snap.record = record_;  // shares the recorded scans
    snap.noise = mapper_->odometryNoise().odometryOnly(params_.mapper.info_floor_xy,
                                                       params_.mapper.info_floor_yaw);
    return snap;
  };
  hooks.apply = [this](core::BatchPassResult& rebuilt,
                       std::uint64_t generation) -> std::optional<SlamBackEnd::Applied> {
    // The scans recorded since the worker's snapshot go into the rebuilt map outside the lock
    // (a worker that fell behind would otherwise hold it, and the scan callback, for hundreds
    // of insertions); adopt() under it then has the last few left.
    for (int round = 0; round < 3; ++round) {
      core::BatchPass copy;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (generation != map_generation_) return std::nullopt;
        if (record_.size() <= rebuilt.scans + 2) break;
        copy = record_;  // shares the recorded scans
      }
      copy.catchUp(rebuilt, copy.size());
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (generation != map_generation_) return std::nullopt;  // reset or replaced meanwhile
    SlamBackEnd::Applied applied;
    applied.base_before = mapper_->pose();
    applied.correction = record_.adopt(rebuilt, *mapper_);  // the scans of the meantime
    mapper_ = std::move(rebuilt.map);
    applied.map_points = mapper_->map().size();
    smoother_->correct(applied.correction, applied.base_before);
    ++map_version_;
    ++trajectory_version_;
    return applied;
  };
  back_end_ =
      std::make_unique<SlamBackEnd>(params_.back_end, params_.mapper, params_.map_frame,
                                    getMTPrivateNodeHandle(), optimize_mutex_, std::move(hooks));
}

std::string SlamNodelet::callbackLatency() const {
  if (callback_ms_.empty()) return "latency: no scans";
  std::vector<float> ms = callback_ms_;
  auto at = [&ms](double q) {
    const auto k = static_cast<std::size_t>(q * static_cast<double>(ms.size() - 1));
    std::nth_element(ms.begin(), ms.begin() + static_cast<std::ptrdiff_t>(k), ms.end());
    return static_cast<double>(ms[k]);
  };
  char text[160];
  std::snprintf(text, sizeof(text), "latency p50 %.3f ms, p99 %.3f ms, max %.3f ms over %zu scans",
                at(0.5), at(0.99), at(1.0), ms.size());
  return text;
}

bool SlamNodelet::relocalizeService(Relocalize::Request& req, Relocalize::Response& res) {
  std::optional<core::Pose2> hint;
  if (req.use_hint) hint = core::Pose2(req.x, req.y, req.yaw);
  std::lock_guard<std::mutex> lock(mutex_);
  if (const std::string error = mapper_->requestRelocalization(hint, req.radius, req.yaw_tolerance);
      !error.empty()) {
    res.success = false;
    res.message = error;
    return true;
  }
  char text[200];
  if (hint)
    std::snprintf(
        text, sizeof(text),
        "searching within %.2f m of (%.2f, %.2f) and %.2f rad of %.2f with the next scans",
        req.radius, req.x, req.y, std::min(req.yaw_tolerance, M_PI), req.yaw);
  else
    std::snprintf(text, sizeof(text), "searching the whole map (%zu points) with the next scans",
                  mapper_->map().size());
  res.success = true;
  res.message = text;
  NODELET_INFO("Slam: ~relocalize: %s", text);
  return true;
}

}  // namespace sparse_nav

PLUGINLIB_EXPORT_CLASS(sparse_nav::SlamNodelet, nodelet::Nodelet)
