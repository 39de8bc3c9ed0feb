#include "simmap_phantoms.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "sparse_nav/core/eval/map_vs_world.hpp"

namespace sparse_nav::offline {

namespace {

/// A person's centre this close (m) counts as "at" the point: a 0.2-0.25 m disc's edge is then
/// within about 0.3 m of it, where its returns would land.
constexpr double kNear = 0.5;

}  // namespace

PhantomSummary writePhantomReport(const std::string& path, const core::Mapper& map,
                                  const core::sim::OccupancyWorld& world,
                                  const std::vector<io::StampedPose>& truth,
                                  const PeopleTrack& people) {
  std::unordered_map<std::uint32_t, double> keyframe_stamp;
  for (const auto& k : map.keyframes()) keyframe_stamp[k.id] = k.stamp;
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << "x,y,added_s,robot_at_add_m,see_through,free_count,hold_balance,person_min_m,person_min_s,"
         "person_near_first_s,person_near_last_s,person_near_scans,robot_near_after_s\n";
  PhantomSummary s;
  for (std::uint32_t i = 0; i < map.map().size(); ++i) {
    const auto& p = map.map().point(i);
    const Eigen::Vector2d q = p.position;
    if (core::compareMapToWorld({q}, world).phantom == 0) continue;
    ++s.points;
    const auto kf = keyframe_stamp.find(p.keyframe);
    const double added = kf == keyframe_stamp.end() ? -1.0 : kf->second;
    double robot_at_add = -1.0;
    double person_min = std::numeric_limits<double>::infinity(), person_min_s = -1.0;
    double near_first = -1.0, near_last = -1.0;
    int near_scans = 0;
    // The last time the robot was within 3 m of the point after the last person left it: the
    // views that could have seen through it.
    double robot_near_after = -1.0;
    for (std::size_t k = 0; k < truth.size(); ++k) {
      const double t = truth[k].stamp;
      if (robot_at_add < 0.0 && t >= added) robot_at_add = (truth[k].pose.translation() - q).norm();
      bool near = false;
      if (k < people.size())
        for (const Eigen::Vector2d& c : people[k]) {
          const double d = (c - q).norm();
          if (d < person_min) {
            person_min = d;
            person_min_s = t;
          }
          near = near || d < kNear;
        }
      if (near) {
        if (near_first < 0.0) near_first = t;
        near_last = t;
        ++near_scans;
      }
      if ((truth[k].pose.translation() - q).norm() < 3.0) robot_near_after = t;
    }
    if (near_scans > 0) ++s.near_person;
    out << q.x() << ',' << q.y() << ',' << added << ',' << robot_at_add << ','
        << map.seeThroughCount(i) << ',' << static_cast<int>(map.freeSpace().freeCount(q)) << ','
        << map.holdBalance(q) << ',' << (std::isfinite(person_min) ? person_min : -1.0) << ','
        << person_min_s << ',' << near_first << ',' << near_last << ',' << near_scans << ','
        << robot_near_after << '\n';
  }
  return s;
}

}  // namespace sparse_nav::offline
