// The narrow-passage fallback of the map planner (narrow_passages.hpp).

#include "sparse_nav/core/planner/narrow_passages.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace sparse_nav::core {
namespace {

PlanResult planOn(const std::shared_ptr<const VoronoiPlanner>& planner,
                  const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                  const std::vector<Eigen::Vector2d>& obstacles,
                  const LiveObstaclePlannerConfig& live, LivePlanInfo& info) {
  if (obstacles.empty()) return planner->plan(start, goal);
  return LiveObstaclePlanner(planner, live).plan(start, goal, obstacles, &info);
}

}  // namespace

NarrowPassagePlanner::NarrowPassagePlanner(std::shared_ptr<const VoronoiPlanner> map_planner,
                                           double narrow_safety_margin)
    : map_(std::move(map_planner)), narrow_margin_(narrow_safety_margin) {
  if (!map_) throw std::invalid_argument("NarrowPassagePlanner: no map planner");
  const double full = map_->config().safety_margin;
  if (!(narrow_margin_ >= 0.0) || !(narrow_margin_ <= full))
    throw std::invalid_argument("NarrowPassagePlanner: narrow_safety_margin must be in [0, " +
                                std::to_string(full) + "] m (the safety_margin), got " +
                                std::to_string(narrow_margin_));
}

bool NarrowPassagePlanner::mayBeNarrow(PlanStatus status) {
  return status == PlanStatus::kNoPath || status == PlanStatus::kGoalNotConnectable ||
         status == PlanStatus::kStartNotConnectable;
}

bool NarrowPassagePlanner::enabled() const { return narrow_margin_ < map_->config().safety_margin; }

std::shared_ptr<const VoronoiPlanner> NarrowPassagePlanner::narrowPlanner() const {
  if (!enabled()) return nullptr;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!narrow_) {
    VoronoiPlannerConfig config = map_->config();
    config.safety_margin = narrow_margin_;
    narrow_ = std::make_shared<const VoronoiPlanner>(map_->sites(), config, map_->freeMask());
  }
  return narrow_;
}

PassagePlan NarrowPassagePlanner::plan(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                                       const std::vector<Eigen::Vector2d>& obstacles,
                                       const LiveObstaclePlannerConfig& live) const {
  PassagePlan p;
  p.planner = map_;
  p.result = planOn(map_, start, goal, obstacles, live, p.live);
  if (p.result.ok() || !enabled() || !mayBeNarrow(p.result.status)) return p;
  LivePlanInfo narrow_info;
  std::shared_ptr<const VoronoiPlanner> narrow_planner = narrowPlanner();
  PlanResult narrow = planOn(narrow_planner, start, goal, obstacles, live, narrow_info);
  if (!narrow.ok()) return p;  // the full margin's reason is the one to report
  p.full_margin_failure = std::string(toString(p.result.status)) + ": " + p.result.reason;
  narrow.total_ms += p.result.total_ms;
  p.result = std::move(narrow);
  p.live = narrow_info;
  p.narrow = true;
  p.planner = std::move(narrow_planner);
  return p;
}

}  // namespace sparse_nav::core
