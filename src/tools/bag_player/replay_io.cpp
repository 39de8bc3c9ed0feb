#include "replay.hpp"

#include "results.hpp"

namespace sparse_nav::bag_player {

/// The shortest decimal that is `f` as a float32, as a double: the grid's float32 resolution
/// 0.05f is written as 0.05 (what map_saver writes), not 0.05000000074505806.
double shortestDecimal(float f) {
  char text[32];
  for (int digits = 1; digits <= 9; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, static_cast<double>(f));
    if (std::strtof(text, nullptr) == f) return std::strtod(text, nullptr);
  }
  return f;
}

bool loadParams(const ros::NodeHandle& pnh, Params& p) {
  for (const std::string& error : {
           ros_params::get(pnh, "bag", p.bag),
           ros_params::get(pnh, "out", p.out),
           ros_params::get(pnh, "scan_topic", p.scan_topic),
           ros_params::get(pnh, "odom_topic", p.odom_topic),
           ros_params::get(pnh, "base_frame", p.base_frame),
           ros_params::get(pnh, "odom_frame", p.odom_frame),
           ros_params::get(pnh, "use_odometry", p.use_odometry),
           ros_params::get(pnh, "save_map_service", p.save_map_service),
           ros_params::get(pnh, "optimize_service", p.optimize_service),
           ros_params::get(pnh, "result_timeout", p.result_timeout),
           ros_params::get(pnh, "start_timeout", p.start_timeout),
           ros_params::get(pnh, "map_settle", p.map_settle),
           ros_params::get(pnh, "give_up_after", p.give_up_after),
           ros_params::get(pnh, "whole_trajectory", p.whole_trajectory),
           ros_params::get(pnh, "first_scan", p.first_scan),
           ros_params::get(pnh, "scan_count", p.scan_count),
           ros_params::get(pnh, "max_rate", p.max_rate),
       }) {
    if (!error.empty()) {  // a wrong type: an error, not silently the default
      ROS_ERROR("bag_player: %s", error.c_str());
      return false;
    }
  }
  if (p.first_scan < 0) {
    ROS_ERROR("bag_player: ~first_scan must be >= 0");
    return false;
  }
  if (p.bag.empty()) {
    ROS_ERROR("bag_player: parameter ~bag (the bag file) is required");
    return false;
  }
  if (p.out.empty()) {
    ROS_ERROR("bag_player: parameter ~out (the output directory) is required");
    return false;
  }
  if (!(p.result_timeout > 0.0) || !(p.start_timeout > 0.0) || !(p.map_settle >= 0.0)) {
    ROS_ERROR("bag_player: ~result_timeout and ~start_timeout must be > 0, ~map_settle >= 0");
    return false;
  }
  if (!(p.max_rate >= 0.0)) {
    ROS_ERROR("bag_player: ~max_rate must be >= 0 (0: as fast as the Slam answers)");
    return false;
  }
  if (p.give_up_after < 1) {
    ROS_ERROR("bag_player: ~give_up_after must be >= 1 (consecutive scans without a result)");
    return false;
  }
  return true;
}

/// The bag's messages we replay, by record time; at equal times the scan comes last, so that
/// the tf and odometry recorded with it are out before it.
std::vector<Item> readItems(rosbag::View& view, const Params& p) {
  std::vector<Item> items;
  for (const rosbag::MessageInstance& m : view) {
    const std::string& topic = m.getTopic();
    std::optional<Kind> kind;
    if (sameTopic(topic, "tf_static"))
      kind = Kind::kStatic;
    else if (sameTopic(topic, "tf"))
      kind = Kind::kTf;
    else if (sameTopic(topic, p.odom_topic) && m.getDataType() == "nav_msgs/Odometry")
      kind = Kind::kOdom;
    else if (sameTopic(topic, p.scan_topic) && m.getDataType() == "sensor_msgs/LaserScan")
      kind = Kind::kScan;
    if (kind)
      items.push_back({std::make_shared<const rosbag::MessageInstance>(m), *kind, m.getTime()});
  }
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    if (a.time != b.time) return a.time < b.time;
    return (a.kind == Kind::kScan) < (b.kind == Kind::kScan);
  });
  return items;
}

/// The items of ~first_scan / ~scan_count (Params): those scans, the tf and odometry recorded
/// after the scan before the first one (up to the last one), and every static transform before
/// the last one.
std::vector<Item> scanRange(const std::vector<Item>& items, const Params& p) {
  const auto first = static_cast<std::size_t>(p.first_scan);
  std::vector<std::size_t> scan_at;  // item index of each scan
  for (std::size_t i = 0; i < items.size(); ++i)
    if (items[i].kind == Kind::kScan) scan_at.push_back(i);
  if (first >= scan_at.size()) return {};
  const std::size_t last =
      p.scan_count < 0 ? scan_at.size() - 1
                       : std::min(scan_at.size() - 1,
                                  first + static_cast<std::size_t>(std::max(p.scan_count, 1)) - 1);
  const std::size_t begin = first == 0 ? 0 : scan_at[first - 1] + 1;
  std::vector<Item> out;
  for (std::size_t i = 0; i <= scan_at[last]; ++i)
    if (items[i].kind == Kind::kStatic || i >= begin) out.push_back(items[i]);
  return out;
}

void writeReport(const std::string& out, const Params& p, const Report& r) {
  std::vector<double> sorted = r.wait_ms;
  std::sort(sorted.begin(), sorted.end());
  auto quantile = [&](double q) {
    return sorted.empty() ? 0.0 : sorted[static_cast<std::size_t>(q * (sorted.size() - 1))];
  };
  io::Json j = io::Json::object();
  j["bag"] = p.bag;
  j["scans"] = r.scans_in_bag;
  j["scans_sent"] = r.sent;
  j["results"] = r.results;
  j["dropped"] = r.dropped;
  j["bag_duration_s"] = r.bag_s;
  j["replay_wall_s"] = r.replay_s;
  j["wall_s"] = r.wall_s;
  j["real_time_factor"] = r.replay_s > 0.0 ? r.bag_s / r.replay_s : 0.0;
  j["result_wait_ms"]["median"] = quantile(0.5);
  j["result_wait_ms"]["p99"] = quantile(0.99);
  j["result_wait_ms"]["max"] = sorted.empty() ? 0.0 : sorted.back();
  if (!p.optimize_service.empty()) {
    j["optimize"]["message"] = r.optimize;
    j["optimize"]["wall_s"] = r.optimize_s;
  }
  j["ok"] = r.ok;
  j["reason"] = r.reason;
  io::writeJson(out + "/replay.json", j);
}

/// Calls the Slam's ~optimize once every scan is in its trajectory (the batch pass then sees
/// the whole run); on success `path` becomes the corrected trajectory it publishes (nullptr when
/// none came). False when the call failed (report.optimize_problem says why; `path` is kept).
bool optimizeRun(ros::NodeHandle& nh, const Params& p, Results& results, Report& report,
                 nav_msgs::Path::ConstPtr& path) {
  const std::size_t before = results.trajectoryCount();
  const auto start = WallClock::now();
  std_srvs::Trigger optimize;
  ros::ServiceClient client = nh.serviceClient<std_srvs::Trigger>(p.optimize_service);
  if (!client.waitForExistence(ros::Duration(5.0)) || !client.call(optimize)) {
    report.optimize_problem = p.optimize_service + " did not answer";
  } else if (!optimize.response.success) {
    report.optimize_problem = p.optimize_service + " failed: " + optimize.response.message;
  } else {
    ROS_INFO("bag_player: %s: %s", p.optimize_service.c_str(), optimize.response.message.c_str());
    path = results.trajectoryAfter(before, p.result_timeout + 5.0, 0.3);
  }
  if (!report.optimize_problem.empty())
    ROS_ERROR("bag_player: %s", report.optimize_problem.c_str());
  report.optimize = optimize.response.message;
  report.optimize_s = std::chrono::duration<double>(WallClock::now() - start).count();
  return report.optimize_problem.empty();
}

}  // namespace sparse_nav::bag_player
