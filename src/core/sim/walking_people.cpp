#include "sparse_nav/core/sim/walking_people.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "sparse_nav/core/common/input_error.hpp"

namespace sparse_nav::core::sim {

namespace {
constexpr int kTargetTries = 60;  ///< random places tried for a reachable next one
constexpr int kPlacementTries = 20000;
}  // namespace

double rayDiscDistance(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction,
                       const Disc& disc) {
  const Eigen::Vector2d m = origin - disc.centre;
  const double c = m.squaredNorm() - disc.radius * disc.radius;
  if (c <= 0.0) return 0.0;  // inside
  const double b = m.dot(direction);
  if (b > 0.0) return std::numeric_limits<double>::infinity();  // pointing away
  const double discriminant = b * b - c;
  if (discriminant < 0.0) return std::numeric_limits<double>::infinity();
  return -b - std::sqrt(discriminant);
}

std::string WalkingPeopleConfig::validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (count < 0 || count > 1000) return "count must be in [0, 1000]";
  if (!positive(radius)) return "radius must be > 0";
  if (!positive(min_speed)) return "min_speed must be > 0";
  if (!(std::isfinite(max_speed) && max_speed >= min_speed))
    return "max_speed must be >= min_speed";
  if (!(std::isfinite(max_pause) && max_pause >= 0.0)) return "max_pause must be >= 0";
  if (!(std::isfinite(personal_space) && personal_space >= 0.0))
    return "personal_space must be >= 0";
  if (!positive(give_up_after)) return "give_up_after must be > 0";
  if (!positive(max_leg)) return "max_leg must be > 0";
  return "";
}

WalkingPeople::WalkingPeople(const WalkingPeopleConfig& config,
                             std::shared_ptr<const OccupancyWorld> world,
                             const Eigen::Vector2d& robot, double robot_radius)
    : config_(config), world_(std::move(world)), robot_radius_(robot_radius), rng_(config.seed) {
  if (const std::string e = config_.validate(); !e.empty()) throw std::invalid_argument(e);
  if (!world_) throw std::invalid_argument("WalkingPeople needs a world");
  std::uniform_real_distribution<double> speed(config_.min_speed, config_.max_speed);
  for (int i = 0; i < config_.count; ++i) {
    Person p;
    bool placed = false;
    for (int tries = 0; tries < kPlacementTries && !placed; ++tries) {
      p.position = randomFreePoint();
      placed = !world_->discCollides(p.position.x(), p.position.y(), config_.radius + 0.05) &&
               (p.position - robot).norm() > 1.0 + robot_radius_;
      for (const Person& q : people_)
        placed = placed && (q.position - p.position).norm() > 2.0 * config_.radius + 0.2;
    }
    if (!placed) throw InputError("the world has no free room for the walking people");
    p.speed = speed(rng_);
    p.target = p.position;
    people_.push_back(p);
    pickTarget(people_.back(), 0.0);
  }
}

Eigen::Vector2d WalkingPeople::randomFreePoint() {
  const OccupancyWorld& w = *world_;
  std::uniform_real_distribution<double> x(w.origin_x, w.origin_x + w.width * w.resolution);
  std::uniform_real_distribution<double> y(w.origin_y, w.origin_y + w.height * w.resolution);
  return {x(rng_), y(rng_)};
}

bool WalkingPeople::legIsFree(const Eigen::Vector2d& from, const Eigen::Vector2d& to) const {
  // Sub-steps of half a cell: the swept disc never skips a one-cell wall.
  const double length = (to - from).norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(length / (0.5 * world_->resolution))));
  for (int i = 0; i <= steps; ++i) {
    const Eigen::Vector2d p = from + (to - from) * (static_cast<double>(i) / steps);
    if (world_->discCollides(p.x(), p.y(), config_.radius)) return false;
  }
  return true;
}

void WalkingPeople::pickTarget(Person& p, double t, const Eigen::Vector2d* away_from) {
  std::uniform_real_distribution<double> pause(0.0, config_.max_pause);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::uniform_real_distribution<double> distance(1.0, config_.max_leg);
  for (int i = 0; i < kTargetTries; ++i) {
    const double a = angle(rng_), d = distance(rng_);
    const Eigen::Vector2d u(std::cos(a), std::sin(a));
    // Stepping aside for whoever blocked the way: never straight back towards them.
    if (away_from && u.dot(*away_from - p.position) > 0.0) continue;
    const Eigen::Vector2d to = p.position + d * u;
    if (legIsFree(p.position, to)) {
      p.target = to;
      p.pause_until = t + pause(rng_);
      p.waiting_since = -1.0;
      return;
    }
  }
  p.target = p.position;  // boxed in for now: stand, try again later
  p.pause_until = t + 1.0;
}

void WalkingPeople::step(double t, double dt, const Eigen::Vector2d& robot) {
  for (std::size_t i = 0; i < people_.size(); ++i) {
    Person& p = people_[i];
    p.velocity.setZero();
    if (t < p.pause_until) continue;
    const Eigen::Vector2d to_target = p.target - p.position;
    const double left = to_target.norm();
    if (left < 1e-3) {
      pickTarget(p, t);
      continue;
    }
    const Eigen::Vector2d heading = to_target / left;
    // Someone (the robot or another person) close ahead: wait, then choose another place.
    auto blocks = [&](const Eigen::Vector2d& other, double other_radius) {
      const Eigen::Vector2d d = other - p.position;
      const double gap = d.norm() - other_radius - config_.radius;
      return gap < config_.personal_space && d.dot(heading) > 0.0;
    };
    const Eigen::Vector2d* blocker = blocks(robot, robot_radius_) ? &robot : nullptr;
    for (std::size_t j = 0; j < people_.size() && !blocker; ++j)
      if (j != i && blocks(people_[j].position, config_.radius)) blocker = &people_[j].position;
    if (blocker) {
      if (p.waiting_since < 0.0) p.waiting_since = t;
      if (t - p.waiting_since > config_.give_up_after) pickTarget(p, t, blocker);
      continue;
    }
    p.waiting_since = -1.0;
    const double stride = std::min(left, p.speed * dt);
    const Eigen::Vector2d next = p.position + stride * heading;
    // The world may have changed under the leg (a box, a door): never into a wall.
    if (world_->discCollides(next.x(), next.y(), config_.radius)) {
      pickTarget(p, t);
      continue;
    }
    p.velocity = (next - p.position) / dt;
    p.position = next;
  }
}

std::vector<Disc> WalkingPeople::discs() const {
  std::vector<Disc> out;
  out.reserve(people_.size());
  for (const Person& p : people_) out.push_back({p.position, config_.radius});
  return out;
}

void PeopleContacts::update(const Pose2& robot, double v, const std::vector<Person>& people,
                            double radius) {
  touching_.resize(people.size(), false);
  const Eigen::Vector2d heading(std::cos(robot.yaw), std::sin(robot.yaw));
  for (std::size_t i = 0; i < people.size(); ++i) {
    const Eigen::Vector2d d = people[i].position - robot.translation();
    const bool touching = d.norm() < robot_radius_ + radius;
    if (touching && !touching_[i]) {
      // Driving towards the person: the velocity's component along the line to them.
      const double towards = d.norm() > 1e-9 ? v * heading.dot(d.normalized()) : std::abs(v);
      if (towards > moving_speed_) {
        ++counts_.robot_fault;
        if (people[i].velocity.norm() < 0.05) ++counts_.robot_fault_standing;
      } else {
        ++counts_.person_fault;
      }
    }
    touching_[i] = touching;
  }
}

}  // namespace sparse_nav::core::sim
