#include "orca_engine.hpp"

#include <algorithm>
#include <cmath>

namespace mnav::baselines::detail {

void OrcaEngine::index_obstacles(const Scene& s) {
  verts_ = obstacle_vertices(s.obstacles());
  // Cells about one query range wide: a query then visits ~9 cells.
  double range = 0.0;
  for (std::size_t i = 0; i < s.num_agents(); ++i)
    range = std::max(range, opt_.time_horizon_obst * s.params(static_cast<AgentId>(i)).max_speed +
                                s.radius(static_cast<AgentId>(i)));
  grid_.build(verts_, std::max(range, 0.5));
  indexed_obstacles_ = s.obstacles().size();
}

void OrcaEngine::reset(const Scene& s, std::span<const AgentId> group) {
  index_obstacles(s);
  in_group_.clear();  // a new episode may bring a new group
  prepare(s, group);
}

void OrcaEngine::prepare(const Scene& s, std::span<const AgentId> group) {
  if (indexed_obstacles_ != s.obstacles().size()) index_obstacles(s);
  if (in_group_.size() != s.num_agents()) {
    in_group_.assign(s.num_agents(), 0);
    for (AgentId i : group) in_group_[i] = 1;
  }
  tree_.build(s.px(), s.py());
}

Vec2 OrcaEngine::preferred(const Scene& s, AgentId i) const {
  const Vec2 to_goal = s.goal(i) - s.position(i);
  const double dist = norm(to_goal);
  if (dist <= 0.0) return {};
  const double cruise = opt_.pref_speed > 0.0 ? std::min(opt_.pref_speed, s.params(i).max_speed)
                                              : s.params(i).max_speed;
  const double speed = std::min(cruise, dist / s.config().dt);
  return to_goal * (speed / dist);
}

LpResult OrcaEngine::solve(const Scene& s, AgentId i, Vec2 pref, double inflate, double speed,
                           std::span<const OrcaLine> hard, Scratch& w) const {
  const Vec2 p = s.position(i);
  const Vec2 v = s.velocity(i);
  const double own = s.radius(i) + opt_.safety_margin + inflate;
  w.lines.clear();

  // Hard constraints first: the caller's, then the obstacles'.
  w.lines.insert(w.lines.end(), hard.begin(), hard.end());
  if (!grid_.empty()) {
    const double range = opt_.time_horizon_obst * s.params(i).max_speed + own;
    grid_.query(p, range * range, w.hits, w.edges);
    add_obstacle_half_planes(verts_, w.edges, p, v, own, opt_.time_horizon_obst, w.lines);
  }
  const std::size_t num_hard = w.lines.size();

  // Agents: the nearest max_neighbors within neighbor_dist.
  tree_.nearest(p, opt_.neighbor_dist * opt_.neighbor_dist, static_cast<std::size_t>(opt_.max_neighbors), i,
                w.hits);
  const auto status = s.status();
  for (const Hit& h : w.hits) {
    const AgentId j = h.second;
    // Stopped agents (arrived, collided, stuck) and agents of other
    // policies do not take part in the reciprocity: i takes it all.
    const bool mutual = status[j] == AgentStatus::Active && in_group_[j];
    const double rj = s.radius(j) + (mutual ? opt_.safety_margin + inflate : 0.0);
    const Vec2 vj = status[j] == AgentStatus::Active ? s.velocity(j) : Vec2{};
    w.lines.push_back(agent_half_plane(p, v, s.position(j), vj, own + rj, opt_.time_horizon,
                                       s.config().dt, mutual ? 0.5 : 1.0));
  }
  return solve_velocity(w.lines, num_hard, speed, pref);
}

}  // namespace mnav::baselines::detail
