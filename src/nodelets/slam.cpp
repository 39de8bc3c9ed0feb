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

#include "slam_nodelet.hpp"

#include <pluginlib/class_list_macros.hpp>

namespace sparse_nav {

namespace conv = ros_conversions;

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
  // /diagnostics, named after the nodelet ("slam: SLAM state"), from a wall timer: it keeps
  // publishing while sim time stands still. The verdict is on ROS time (the scans' rate in sim
  // time, e.g. 10 Hz at any replay speed).
  diagnostics_ =
      std::make_unique<diagnostic_updater::Updater>(mt_nh, getMTPrivateNodeHandle(), getName());
  diagnostics_->setHardwareID("none");
  diagnostics_->add("SLAM state", this, &SlamNodelet::diagnose);
  diagnostic_timer_ = mt_nh.createWallTimer(
      ros::WallDuration(params_.diagnostic_period),
      guard_.timer("diagnostic timer", &SlamNodelet::diagnosticTimerCallback, this));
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
      const std::size_t dropped = dropCloud(core::DroppedCloud::kBadCloud);
      NODELET_WARN_THROTTLE(5.0,
                            "Slam: dropping cloud: frame '%s' is not base_frame '%s' (%zu "
                            "dropped)",
                            msg->header.frame_id.c_str(), params_.base_frame.c_str(), dropped);
      return;
    }
    // A zero stamp means "latest" to tf2 and "no time" to the time-jump rule: never mapped.
    if (stamp.isZero()) {
      NODELET_WARN_THROTTLE(5.0, "Slam: dropping cloud: its stamp is 0 (unset) (%zu dropped)",
                            dropCloud(core::DroppedCloud::kBadCloud));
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
        health_.restart();  // the scan window belongs to the old timeline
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
      {
        std::lock_guard<std::mutex> lock(filter_add_mutex_);
        tf_filter_->clear();
      }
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
  std::lock_guard<std::mutex> lock(filter_add_mutex_);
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
  std::lock_guard<std::mutex> lock(filter_add_mutex_);
  for (const auto& msg : stuck.readd) tf_filter_->add(msg);  // transformable now: delivered at once
}

void SlamNodelet::cloudDropped(const sensor_msgs::PointCloud2::ConstPtr& msg,
                               tf2_ros::FilterFailureReason reason) {
  if (!filter_ledger_.leave(msg)) return;  // a stale copy of a rescued cloud
  std::lock_guard<std::mutex> lock(mutex_);
  const std::size_t skipped = dropCloud(core::DroppedCloud::kNoOdometry);
  const char* why = reason == tf2_ros::filter_failure_reasons::OutTheBack
                        ? "older than the tf buffer"
                        : "pushed out of the queue while waiting";
  NODELET_WARN_THROTTLE(5.0,
                        "Slam: no tf %s <- %s at cloud stamp %.3f (%s), skipping (%zu skipped)",
                        params_.odom_frame.c_str(), params_.base_frame.c_str(),
                        msg->header.stamp.toSec(), why, skipped);
}

void SlamNodelet::processCloud(const sensor_msgs::PointCloud2::ConstPtr& msg) {
  if (tf_filter_ && !filter_ledger_.leave(msg)) return;  // rescued meanwhile, or cleared
  Cloud cloud;
  cloud.stamp = msg->header.stamp;
  std::string error;
  if (!conv::fromPointCloud2(*msg, cloud.sensor.points, &error)) {
    std::lock_guard<std::mutex> lock(mutex_);
    NODELET_WARN_THROTTLE(5.0, "Slam: dropping cloud: %s (%zu dropped)", error.c_str(),
                          dropCloud(core::DroppedCloud::kBadCloud));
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
      const std::size_t skipped = dropCloud(core::DroppedCloud::kNoOdometry);
      NODELET_WARN_THROTTLE(5.0, "Slam: no tf %s <- %s at the cloud stamp, skipping (%zu): %s",
                            params_.odom_frame.c_str(), params_.base_frame.c_str(), skipped,
                            e.what());
      return;
    }
  }
  if (params_.lasers == 1) {
    std::vector<Cloud> one;
    one.push_back(std::move(cloud));  // not the fill constructor: it copies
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
  group.reserve(clouds.size());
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
      NODELET_WARN_THROTTLE(10.0,
                            "Slam: localization mode without a map: call ~load_map or set "
                            "~map_file (%zu clouds skipped)",
                            dropCloud(core::DroppedCloud::kNoMap));
      return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    update = mapper_->processPoints(sensors, conv::toSeconds(stamp), first.odometry);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    health_.recordScan(ros::Time::now().toSec(), update.status, update.tracking, ms);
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
    // scan). Mapping keeps it all (32 bytes a scan: the whole run's Path, decimated).
    const auto keep = static_cast<std::size_t>(params_.trajectory_max_poses);
    if (params_.mode == SlamParams::Mode::kLocalization && stamps_.size() > keep + keep / 4) {
      const std::size_t dropped = std::min(mapper_->trimTrajectory(keep), stamps_.size());
      stamps_.erase(stamps_.begin(), stamps_.begin() + static_cast<std::ptrdiff_t>(dropped));
    }
    if (update.inserted > 0) ++map_version_;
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
  callback_ms_.add(ms);  // fixed memory however long the run (localization never resets)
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

}  // namespace sparse_nav

PLUGINLIB_EXPORT_CLASS(sparse_nav::SlamNodelet, nodelet::Nodelet)
