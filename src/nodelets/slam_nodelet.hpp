#pragma once
// The sparse_nav/Slam nodelet's class; its definitions are split by concern: slam.cpp (start,
// the clouds' path and registration), slam_publish.cpp (pose, trajectory, map), slam_services.cpp
// (reset, save, load, optimize, relocalize, the online back end). The interface and threads are
// described in slam.cpp.

#include <diagnostic_updater/diagnostic_updater.h>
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
#include "slam_inputs.hpp"
#include "slam_map_storage.hpp"
#include "sparse_nav/core/common/decimate.hpp"
#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/core/common/latency_histogram.hpp"
#include "sparse_nav/core/slam/backend/batch_pass.hpp"
#include "sparse_nav/core/slam/backend/correction_smoother.hpp"
#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/core/slam/occupancy_render.hpp"
#include "sparse_nav/core/slam/slam_health.hpp"
#include "sparse_nav/io/map_file.hpp"
#include "sparse_nav/ros/callback_guard.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/params.hpp"
#include "sparse_nav/ros/slam_params.hpp"
#include "sparse_nav/ros/time_math.hpp"

namespace sparse_nav {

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
  ///
  /// The online back end is stopped (its worker joined) before the save on shutdown: its worker
  /// replaces mapper_ when it applies a correction, and it kept running until back_end_, the
  /// last member, was destroyed after this body; the unlocked `if (mapper_)` here raced with
  /// that assignment (ThreadSanitizer, slam_online_loops). mapper_ is read under mutex_ too, as
  /// everywhere else (a service on the multi-threaded queue may still replace it).
  ~SlamNodelet() override {
    points_sub_.shutdown();
    back_end_.reset();
    map_writer_.stopAutosave();
    bool have_mapper = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      have_mapper = mapper_ != nullptr;
    }
    if (have_mapper && params_.mode == SlamParams::Mode::kMapping)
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
  std::size_t time_jumps_ = 0;
  /// The recent scans' outcomes and the dropped clouds (counted there), for /diagnostics.
  core::SlamHealth health_;
  /// Counts a cloud that never reaches the Mapper; the count so far of that kind (mutex_ held).
  std::size_t dropCloud(core::DroppedCloud why) {
    return health_.recordDropped(ros::Time::now().toSec(), why);
  }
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
  core::LatencyHistogram callback_ms_;  ///< the scan callback's time, every scan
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
  /// Serialises the calls into tf_filter_ (add, clear) from cloudCallback (the nodelet's queue)
  /// and rescueStuckClouds (the multi-threaded queue): tf2_ros::MessageFilter::add is not safe
  /// to call from two threads at once (it bumps incoming_message_count_ and reads its flags
  /// outside its own lock; ThreadSanitizer caught the two add()s racing, slam_online_loops).
  /// Taken before the filter's and the tf buffer's locks; no callback of ours runs under it (the
  /// filter delivers on filter_queue_).
  std::mutex filter_add_mutex_;
  std::unique_ptr<CloudFilter> tf_filter_;
  std::unique_ptr<ros::AsyncSpinner> filter_spinner_;
  ros::Subscriber points_sub_, initial_pose_sub_;
  ros::Publisher pose_pub_, trajectory_pub_, map_points_pub_, map_pub_, stats_pub_;
  ros::ServiceServer reset_srv_, save_srv_, load_srv_, optimize_srv_, relocalize_srv_;
  ros::WallTimer map_timer_;
  /// /diagnostics: the health verdict every diagnostic_period s of wall time (so that it is
  /// published while a replay is paused); the health rules run on ROS time, the scans' clock.
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  ros::WallTimer diagnostic_timer_;
  void diagnosticTimerCallback(const ros::WallTimerEvent& event);
  /// The health verdict (core::SlamHealth) into one DiagnosticStatus.
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);
  /// loop_closure: the worker (its thread reaches mutex_ and mapper_ through its hooks), so it
  /// is declared last and stopped first.
  std::unique_ptr<SlamBackEnd> back_end_;
  /// Starts back_end_ (onInit, after the publishers).
  void startBackEnd();
  /// "p50 / p99 / max ms over N scans" of callback_ms_; with mutex_ held.
  std::string callbackLatency() const;
};

}  // namespace sparse_nav
