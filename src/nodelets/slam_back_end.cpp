// The Slam nodelet's online loop closure worker (slam_back_end.hpp).

#include "slam_back_end.hpp"

#include <geometry_msgs/Point.h>
#include <std_msgs/Float64MultiArray.h>
#include <visualization_msgs/MarkerArray.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>

namespace sparse_nav {

namespace {

geometry_msgs::Point point(const core::Pose2& p) {
  geometry_msgs::Point q;
  q.x = p.x;
  q.y = p.y;
  q.z = 0.0;
  return q;
}

visualization_msgs::Marker marker(const std::string& frame, const std::string& ns, int type,
                                  double scale, float r, float g, float b) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame;
  m.header.stamp = ros::Time();  // "latest": the graph lives in the map frame
  m.ns = ns;
  m.id = 0;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = scale;
  m.scale.y = scale;
  m.scale.z = scale;
  m.color.r = r;
  m.color.g = g;
  m.color.b = b;
  m.color.a = 1.0f;
  return m;
}

}  // namespace

SlamBackEnd::SlamBackEnd(const core::BatchLoopClosureConfig& config,
                         const core::MapperConfig& mapper, const std::string& map_frame,
                         ros::NodeHandle& pnh, std::mutex& exclusive, Hooks hooks)
    : config_(config),
      mapper_config_(mapper),
      map_frame_(map_frame),
      exclusive_(exclusive),
      hooks_(std::move(hooks)),
      back_(std::make_unique<core::OnlineBackEnd>(config)) {
  graph_pub_ = pnh.advertise<visualization_msgs::MarkerArray>("graph", 1, true);
  corrections_pub_ = pnh.advertise<std_msgs::Float64MultiArray>("corrections", 10);
  worker_ = std::thread([this] { run(); });
}

SlamBackEnd::~SlamBackEnd() {
  {
    std::lock_guard<std::mutex> lock(wake_mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void SlamBackEnd::notify() {
  {
    std::lock_guard<std::mutex> lock(wake_mutex_);
    pending_ = true;
  }
  wake_.notify_one();
}

void SlamBackEnd::rebase(const std::vector<core::Pose2>& poses, std::uint64_t generation) {
  if (generation != generation_) return;  // the worker starts over on its next snapshot anyway
  back_->rebase(poses);
}

std::string SlamBackEnd::summary() const {
  const core::OnlineBackEndStats& st = back_->stats();
  auto mean = [](double sum, std::size_t n) { return n > 0 ? sum / static_cast<double>(n) : 0.0; };
  char text[480];
  std::snprintf(text, sizeof(text),
                "%zu scans, %zu keyframes, %zu corrections; %zu loop searches %.2f ms mean %.1f "
                "max (%zu again after corrections), %zu solves %.1f ms mean %.0f max, rebuild "
                "%.1f ms mean %.0f max; busy %.1f s in %zu iterations",
                st.scans, st.keyframes, st.corrections, st.loop_searches,
                mean(st.loop_search_ms, st.loop_searches), st.loop_search_ms_max,
                st.loop_researches, st.solves, mean(st.solve_ms, st.solves), st.solve_ms_max,
                mean(rebuild_ms_sum_, st.corrections), rebuild_ms_max_, busy_ms_ / 1000.0,
                iterations_);
  return text;
}

void SlamBackEnd::run() {
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(wake_mutex_);
      wake_.wait(lock, [this] { return pending_ || stop_; });
      if (stop_) return;
      pending_ = false;
    }
    // A failure of one iteration must not end the thread (nor, uncaught, the manager).
    try {
      iterate();
    } catch (const std::exception& e) {
      ROS_ERROR_THROTTLE(10.0, "Slam: online back end: %s (iteration skipped)", e.what());
    }
  }
}

void SlamBackEnd::iterate() {
  std::lock_guard<std::mutex> exclusive(exclusive_);
  const auto t0 = std::chrono::steady_clock::now();
  ++iterations_;
  struct Busy {  // counted however the iteration ends
    double& ms;
    std::chrono::steady_clock::time_point t0;
    ~Busy() {
      ms +=
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }
  } busy{busy_ms_, t0};
  Snapshot snap = hooks_.snapshot();
  if (snap.generation != generation_) {
    // The map was reset or replaced: a new graph for the new record.
    back_ = std::make_unique<core::OnlineBackEnd>(config_);
    generation_ = snap.generation;
    graph_published_loops_ = graph_published_keyframes_ = 0;
  }
  if (!snap.usable) return;
  back_->setOdometryNoise(snap.noise);
  for (std::size_t k = back_->scans(); k < snap.record.size(); ++k)
    back_->addScan(snap.record.scan(k));
  const core::OnlineSolve solve = back_->solve();
  if (solve.awaiting_corroboration)
    ROS_INFO_THROTTLE(5.0,
                      "Slam: online back end: loops disagree with the map (largest %.1f sigma), "
                      "from %d keyframes' searches of the %d a correction needs: waiting",
                      solve.chi, solve.corroborating, config_.online_corroboration);
  if (solve.correct) {
    const std::vector<core::Pose2> poses = back_->correctedPoses(snap.record.poses());
    core::BatchPassResult rebuilt = snap.record.rebuild(mapper_config_, poses);
    const double rebuild_ms = rebuilt.rebuild_ms;
    if (const std::optional<Applied> applied = hooks_.apply(rebuilt, generation_)) {
      back_->markApplied();
      rebuild_ms_sum_ += rebuild_ms;
      rebuild_ms_max_ = std::max(rebuild_ms_max_, rebuild_ms);
      report(solve, *applied, rebuild_ms);
    }
  }
  publishGraph();
}

void SlamBackEnd::report(const core::OnlineSolve& solve, const Applied& applied,
                         double rebuild_ms) {
  const core::Pose2 after = applied.correction * applied.base_before;
  const double jump_xy =
      std::hypot(after.x - applied.base_before.x, after.y - applied.base_before.y);
  const double jump_yaw = core::normalizeAngle(after.yaw - applied.base_before.yaw);
  char text[256];
  std::snprintf(text, sizeof(text),
                "correction %zu: the robot moved by %.3f m, %.4f rad (%d loops over %d "
                "keyframes, largest loop %.1f sigma from the poses); solve %.0f ms, map "
                "rebuild %.0f ms (%zu points)",
                back_->stats().corrections, jump_xy, jump_yaw, solve.loops, solve.keyframes,
                solve.chi, solve.ms, rebuild_ms, applied.map_points);
  ROS_INFO("Slam: online back end: %s; worker so far: %s", text, summary().c_str());
  std_msgs::Float64MultiArray::Ptr msg(new std_msgs::Float64MultiArray);
  msg->data = {ros::Time::now().toSec(),
               jump_xy,
               jump_yaw,
               applied.correction.x,
               applied.correction.y,
               applied.correction.yaw,
               static_cast<double>(solve.loops),
               static_cast<double>(solve.keyframes),
               solve.ms,
               rebuild_ms};
  corrections_pub_.publish(msg);
}

void SlamBackEnd::publishGraph() {
  const core::LoopGraph& g = back_->graph();
  if (g.size() == graph_published_keyframes_ && g.loops().size() == graph_published_loops_) return;
  graph_published_keyframes_ = g.size();
  graph_published_loops_ = g.loops().size();
  const std::vector<core::Pose2>& est = back_->estimate();
  visualization_msgs::MarkerArray::Ptr msg(new visualization_msgs::MarkerArray);
  visualization_msgs::Marker nodes = marker(
      map_frame_, "keyframes", visualization_msgs::Marker::SPHERE_LIST, 0.08, 1.0f, 0.6f, 0.0f);
  visualization_msgs::Marker sequential =
      marker(map_frame_, "sequential edges", visualization_msgs::Marker::LINE_LIST, 0.02, 0.2f,
             0.5f, 1.0f);
  visualization_msgs::Marker loops = marker(
      map_frame_, "loop edges", visualization_msgs::Marker::LINE_LIST, 0.03, 1.0f, 0.1f, 0.6f);
  for (std::size_t k = 0; k < est.size(); ++k) {
    nodes.points.push_back(point(est[k]));
    if (k > 0) {
      sequential.points.push_back(point(est[k - 1]));
      sequential.points.push_back(point(est[k]));
    }
  }
  for (const core::BatchLoop& l : g.loops()) {
    loops.points.push_back(point(est[static_cast<std::size_t>(l.from)]));
    loops.points.push_back(point(est[static_cast<std::size_t>(l.to)]));
  }
  // rviz refuses an empty LINE_LIST with a warning: an empty one is deleted instead.
  for (visualization_msgs::Marker* m : {&nodes, &sequential, &loops}) {
    if (m->points.empty()) m->action = visualization_msgs::Marker::DELETE;
    msg->markers.push_back(*m);
  }
  graph_pub_.publish(msg);
}

}  // namespace sparse_nav
