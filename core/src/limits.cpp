#include "mnav/core/limits.hpp"

#include <cmath>
#include <sstream>

#include "mnav/core/error.hpp"
#include "mnav/core/scene.hpp"

namespace mnav::limits {

namespace {
std::string fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}
void check_range(double v, double min, double max, const std::string& field) {
  if (!std::isfinite(v) || !(v >= min) || v > max)
    throw Error("", field, "must be > 0, in [" + fmt(min) + ", " + fmt(max) + "], got " + fmt(v));
}
}  // namespace

void check_coordinate(double v, const std::string& field) {
  if (!std::isfinite(v)) throw Error("", field, "must be finite, got " + fmt(v));
  if (std::abs(v) > kMaxCoordinate)
    throw Error("", field, "coordinate " + fmt(v) + " is absurdly far (|x| <= " + fmt(kMaxCoordinate) + ")");
}

void check_point(Vec2 p, const std::string& field) {
  check_coordinate(p.x, field + "[0]");
  check_coordinate(p.y, field + "[1]");
}

void check_angle(double theta, const std::string& field) {
  if (!std::isfinite(theta)) throw Error("", field, "must be finite, got " + fmt(theta));
  if (std::abs(theta) > kMaxAngle)
    throw Error("", field, "heading " + fmt(theta) + " is absurd (|theta| <= " + fmt(kMaxAngle) + " rad)");
}

void check_agent_params(const AgentParams& p, const std::string& field) {
  check_range(p.radius, kMinRadius, kMaxRadius, field + ".radius");
  check_range(p.max_speed, kMinSpeed, kMaxSpeed, field + ".max_speed");
  check_range(p.max_angular, kMinAngular, kMaxAngular, field + ".max_angular");
}

void check_room_for_agent(std::size_t n, const std::string& field) {
  if (n >= kMaxAgents)
    throw Error("", field, "the scene holds " + std::to_string(n) + " agents already (at most " +
                               std::to_string(kMaxAgents) + ", removed ones included)");
}

}  // namespace mnav::limits
