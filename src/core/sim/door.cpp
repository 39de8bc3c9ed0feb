#include "sparse_nav/core/sim/door.hpp"

#include <cmath>

namespace sparse_nav::core::sim {

bool Door::openAt(double t) const {
  const double period = open_s + closed_s;
  double in_period = std::fmod(t + phase_s, period);
  if (in_period < 0.0) in_period += period;
  return in_period < open_s;
}

std::string Door::validate() const {
  if (!a.allFinite() || !b.allFinite()) return "its ends must be finite";
  if ((a - b).norm() < 1e-3) return "its ends must differ";
  if (!(std::isfinite(open_s) && open_s > 0.0)) return "open_s must be > 0";
  if (!(std::isfinite(closed_s) && closed_s > 0.0)) return "closed_s must be > 0";
  if (!std::isfinite(phase_s)) return "phase_s must be finite";
  return "";
}

std::vector<Door> doorsFromList(const std::vector<double>& values, std::string& error) {
  error.clear();
  std::vector<Door> doors;
  if (values.size() % 7 != 0) {
    error = "needs 7 numbers per door (x1, y1, x2, y2, open_s, closed_s, phase_s), got " +
            std::to_string(values.size());
    return {};
  }
  for (std::size_t i = 0; i < values.size(); i += 7) {
    Door d;
    d.a = {values[i], values[i + 1]};
    d.b = {values[i + 2], values[i + 3]};
    d.open_s = values[i + 4];
    d.closed_s = values[i + 5];
    d.phase_s = values[i + 6];
    if (const std::string e = d.validate(); !e.empty()) {
      error = "door " + std::to_string(i / 7 + 1) + ": " + e;
      return {};
    }
    doors.push_back(d);
  }
  return doors;
}

}  // namespace sparse_nav::core::sim
