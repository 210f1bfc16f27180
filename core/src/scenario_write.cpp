// Scenario back to YAML (to_yaml): the format parse_scenario reads, exactly.
#include <charconv>
#include <sstream>
#include <string>

#include "mnav/core/params.hpp"
#include "mnav/core/scenario.hpp"

namespace mnav {

namespace {

// The shortest text that reads back as the same double (dt: 0.1, not
// 0.10000000000000001).
std::string num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string quoted(const std::string& t) {
  std::string q = "\"";
  for (char c : t) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

void emit_policy(std::ostringstream& os, const PolicySpec& p) {
  os << "{type: " << quoted(p.type);
  if (!p.params.empty()) {
    os << ", params: {";
    bool first = true;
    for (const auto& [k, v] : p.params) {
      os << (first ? "" : ", ") << quoted(k) << ": " << quoted(v);
      first = false;
    }
    os << "}";
  }
  os << "}";
}

// Everything of a scenario but its agents and obstacles.
void emit_header(std::ostringstream& os, const Scenario& s) {
  os << "name: " << quoted(s.name) << "\n";
  os << "dt: " << num(s.config.dt) << "\n";
  os << "time_limit: " << num(s.config.time_limit) << "\n";
  os << "goal_tolerance: " << num(s.config.goal_tolerance) << "\n";
  if (s.config.collision_tolerance != 0.0) os << "collision_tolerance: " << num(s.config.collision_tolerance) << "\n";
  os << "seed: " << s.seed << "\n";
  os << "robot: {radius: " << num(s.robot.radius) << ", max_speed: " << num(s.robot.max_speed)
     << ", max_angular: " << num(s.robot.max_angular) << ", kinematics: " << to_string(s.robot.kinematics)
     << "}\n";
  os << "policy: ";
  emit_policy(os, s.policy);
  os << "\n";
}

}  // namespace

std::string to_yaml_generated(const Scenario& s, const std::string& family, int agents, std::uint64_t seed) {
  std::ostringstream os;
  emit_header(os, s);
  os << "generate: {family: " << quoted(family) << ", agents: " << agents << ", seed: " << seed << "}\n";
  return os.str();
}

std::string to_yaml(const Scenario& s) {
  std::ostringstream os;
  emit_header(os, s);
  os << "agents:\n";
  for (const auto& a : s.agents) {
    os << "  - {start: [" << num(a.start.x) << ", " << num(a.start.y) << ", " << num(a.theta)
       << "], goal: [" << num(a.goal.x) << ", " << num(a.goal.y) << "]";
    const auto& p = a.params;
    if (p.radius != s.robot.radius) os << ", radius: " << num(p.radius);
    if (p.max_speed != s.robot.max_speed) os << ", max_speed: " << num(p.max_speed);
    if (p.max_angular != s.robot.max_angular) os << ", max_angular: " << num(p.max_angular);
    if (p.kinematics != s.robot.kinematics) os << ", kinematics: " << to_string(p.kinematics);
    if (a.policy) {
      os << ", policy: ";
      emit_policy(os, *a.policy);
    }
    os << "}\n";
  }
  if (s.obstacles.empty()) {
    os << "obstacles: []\n";
  } else {
    os << "obstacles:\n";
    for (const auto& o : s.obstacles) {
      // Eight vertices a line: check_yaml_text refuses very long lines.
      os << "  - [";
      for (std::size_t j = 0; j < o.size(); ++j)
        os << (j ? (j % 8 ? ", " : ",\n     ") : "") << "[" << num(o[j].x) << ", " << num(o[j].y) << "]";
      os << "]\n";
    }
  }
  return os.str();
}

}  // namespace mnav
