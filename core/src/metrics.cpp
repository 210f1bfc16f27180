#include "mnav/core/metrics.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "metrics_json.hpp"

namespace mnav {

Metrics compute_metrics(const Scene& scene) {
  Metrics m;
  const std::size_t all = scene.num_agents();
  std::size_t counted = all;  // the agents in the rates: all but removed ones
  m.steps = scene.steps();
  m.sim_time = scene.time();
  std::size_t arrived = 0, collided = 0, stuck = 0;
  double travel = 0.0, lower = 0.0, speed = 0.0, makespan = 0.0;
  for (AgentId i = 0; i < all; ++i) {
    switch (scene.status(i)) {
      case AgentStatus::Arrived: {
        ++arrived;
        const double t = scene.end_time(i);
        travel += t;
        lower += norm(scene.goal(i) - scene.start(i)) / scene.params(i).max_speed;
        speed += t > 0.0 ? scene.path_length(i) / t : 0.0;
        makespan = std::max(makespan, t);
        break;
      }
      case AgentStatus::Collided: ++collided; break;
      case AgentStatus::Removed: --counted; break;  // taken out by an embedder: not in the rates
      // Agents still active when the episode was cut short count as stuck.
      default: ++stuck; break;
    }
  }
  const std::size_t n = counted;
  m.agents = static_cast<std::uint32_t>(n);
  const double nn = n ? static_cast<double>(n) : 1.0;
  m.success_rate = static_cast<double>(arrived) / nn;
  m.collision_rate = static_cast<double>(collided) / nn;
  m.stuck_rate = static_cast<double>(stuck) / nn;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double na = static_cast<double>(arrived);
  m.extra_time = arrived ? (travel - lower) / na : nan;
  m.average_speed = arrived ? speed / na : nan;
  m.makespan = arrived ? makespan : nan;
  return m;
}

nlohmann::ordered_json metrics_object(const Metrics& m, const std::string& scenario, const std::string& policy,
                                      std::uint64_t seed) {
  auto num = [](double v) -> nlohmann::json {
    if (!std::isfinite(v)) return nullptr;
    return v;
  };
  nlohmann::ordered_json j;
  j["scenario"] = scenario;
  j["policy"] = policy;
  j["seed"] = seed;
  j["agents"] = m.agents;
  j["steps"] = m.steps;
  j["sim_time"] = num(m.sim_time);
  j["success_rate"] = num(m.success_rate);
  j["collision_rate"] = num(m.collision_rate);
  j["stuck_rate"] = num(m.stuck_rate);
  j["extra_time"] = num(m.extra_time);
  j["average_speed"] = num(m.average_speed);
  j["makespan"] = num(m.makespan);
  return j;
}

void add_wall_time(nlohmann::ordered_json& j, const Metrics& m, double wall_seconds) {
  if (!std::isfinite(wall_seconds)) return;
  j["wall_seconds"] = wall_seconds;
  j["ms_per_step"] = m.steps ? 1e3 * wall_seconds / static_cast<double>(m.steps) : 0.0;
}

std::string to_json(const Metrics& m, const std::string& scenario, const std::string& policy,
                    std::uint64_t seed, double wall_seconds) {
  nlohmann::ordered_json j = metrics_object(m, scenario, policy, seed);
  add_wall_time(j, m, wall_seconds);
  return j.dump(2) + "\n";
}

}  // namespace mnav
