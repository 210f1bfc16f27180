#include "orca_engine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mnav/core/rng.hpp"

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

// The graph for the group's largest radius, and the distance field of
// every group agent's goal (goals are fixed for the episode).
void OrcaEngine::build_roadmap(const Scene& s, std::span<const AgentId> group) {
  double r = 0.0;
  for (AgentId i : group) r = std::max(r, s.radius(i));
  roadmap_.build(s.obstacles(), r + opt_.roadmap_clearance);
  field_.assign(s.num_agents(), 0);
  for (AgentId i : group) field_[i] = roadmap_.field_for(s.goal(i));
}

void OrcaEngine::reset(const Scene& s, std::span<const AgentId> group) {
  index_obstacles(s);
  in_group_.clear();  // a new episode may bring a new group
  field_.clear();
  last_kth_.clear();
  prepare(s, group);
}

void OrcaEngine::prepare(const Scene& s, std::span<const AgentId> group) {
  const bool new_obstacles = indexed_obstacles_ != s.obstacles().size();
  if (new_obstacles) index_obstacles(s);
  // Rebuilt whenever the group differs from the last one (a caller may
  // hand act() another list without a reset): slot_ decides where each
  // agent's command is written.
  if (in_group_.size() != s.num_agents() || !std::equal(group.begin(), group.end(), group_.begin(), group_.end())) {
    group_.assign(group.begin(), group.end());
    in_group_.assign(s.num_agents(), 0);
    slot_.assign(s.num_agents(), kNotInGroup);
    for (std::size_t k = 0; k < group.size(); ++k) {
      in_group_[group[k]] = 1;
      slot_[group[k]] = static_cast<std::uint32_t>(k);
    }
  }
  if (opt_.roadmap && (new_obstacles || field_.size() != s.num_agents())) build_roadmap(s, group);
  tree_ = &s.neighbor_cache().get(s);
  if (last_kth_.size() != s.num_agents()) {
    last_kth_.assign(s.num_agents(), std::numeric_limits<double>::infinity());
    // Found once per episode (and when agents come or go): it only sizes
    // the first search's guess (solve()), never decides an answer, so
    // params changed later by another policy's embedder cost speed only.
    max_step_ = 0.0;
    for (std::size_t i = 0; i < s.num_agents(); ++i)
      max_step_ = std::max(max_step_, s.params(static_cast<AgentId>(i)).max_speed * s.config().dt);
  }
}

Vec2 OrcaEngine::preferred(const Scene& s, AgentId i, std::uint64_t seed, Scratch& w) const {
  const Vec2 to_goal = s.goal(i) - s.position(i);
  const double dist = norm(to_goal);
  Vec2 pref;
  double amplitude = opt_.perturbation;
  if (dist > 0.0) {
    const double cruise = opt_.pref_speed > 0.0 ? std::min(opt_.pref_speed, s.params(i).max_speed)
                                                : s.params(i).max_speed;
    // The heading: the goal, or the roadmap's waypoint (the goal itself when
    // it is in view or nothing is). The speed: cruise, slowed only so the
    // goal is not overshot (the path is never shorter than `dist`).
    Vec2 dir = to_goal;
    if (opt_.roadmap && !roadmap_.empty())
      dir = roadmap_.waypoint(field_[i], s.position(i), s.radius(i), w.route) - s.position(i);
    const double len = norm(dir);
    if (len > 0.0) pref = dir * (std::min(cruise, dist / s.config().dt) / len);
    // Stalled away from the goal (and not just starting): the jam's noise.
    if (opt_.stall_perturbation > 0.0 && s.steps() > 0 && norm(s.velocity(i)) < 0.1 * cruise && dist > s.radius(i))
      amplitude = std::max(amplitude, opt_.stall_perturbation);
  }
  if (amplitude > 0.0) {
    // One stream per (episode seed, step, agent): independent of threads.
    Rng rng(seed ^ (0x9E3779B97F4A7C15ull * (s.steps() + 1)), i);
    // A uniform direction without a sine and a cosine (a tenth of a large
    // ORCA step): a point uniform in the unit disc, by rejection from its
    // square, scaled to unit length; then a length uniform in [0, amplitude).
    double x = 0.0, y = 0.0, q = 0.0;
    do {
      x = 2.0 * rng.uniform() - 1.0;
      y = 2.0 * rng.uniform() - 1.0;
      q = x * x + y * y;
    } while (q > 1.0 || q < 1e-12);
    const double r = amplitude * rng.uniform();
    pref += Vec2{x, y} * (r / std::sqrt(q));
  }
  return pref;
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
  const double range2 = opt_.neighbor_dist * opt_.neighbor_dist;
  const auto k = static_cast<std::size_t>(opt_.max_neighbors);
  // First within a guess: last step's k-th distance grown by what two
  // agents can have moved since. Finding k below it proves them the k
  // nearest (everything else is at the guess or beyond), so the guess only
  // decides the speed; with fewer, the full range.
  double guess = range2;
  if (i < last_kth_.size() && last_kth_[i] < range2) {
    const double g = std::sqrt(last_kth_[i]) + 2.0 * max_step_;
    guess = std::min(range2, g * g * 1.01);
  }
  w.near.reach2 = range2;
  tree_->nearest(p, guess, k, i, w.hits, w.near);
  if (w.hits.size() < k && guess < range2) tree_->nearest(p, range2, k, i, w.hits, w.near);
  if (i < last_kth_.size()) last_kth_[i] = w.hits.size() == k && k > 0 ? w.hits.back().first : range2;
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

// Distance to a disc centre or to a segment is convex, so after moving by D
// it is at least the current one minus the component of D toward the
// nearest point: the bound below is rigorous, not first-order. Scaling the
// forward speed of an arc with its turn rate fixed scales D linearly.
double OrcaEngine::step_scale(const Scene& s, AgentId i, Vec2 d, const Scratch& w) const {
  if (norm2(d) <= 0.0) return 1.0;
  const Vec2 p = s.position(i);
  const double ri = s.radius(i);
  constexpr double kSlack = 1e-9;
  double scale = 1.0;
  auto limit = [&](Vec2 toward, double dist, double allowed) {
    if (dist <= 0.0) return;
    const double approach = dot(d, toward) / dist;
    if (approach > 0.0) scale = std::min(scale, std::max(0.0, allowed - kSlack) / approach);
  };
  for (const Hit& h : w.hits) {
    const AgentId j = h.second;
    const double dist = std::sqrt(h.first);
    const double gap = dist - ri - s.radius(j);
    limit(s.position(j) - p, dist, s.status(j) == AgentStatus::Active ? 0.5 * gap : gap);
  }
  for (const std::uint32_t e : w.edges) {
    const Vec2 a = verts_[e].point, b = verts_[verts_[e].next].point;
    const Vec2 ab = b - a;
    const double t = std::clamp(dot(p - a, ab) / norm2(ab), 0.0, 1.0);
    const Vec2 to = a + ab * t - p;
    const double dist = norm(to);
    limit(to, dist, dist - ri);
  }
  return scale;
}

}  // namespace mnav::baselines::detail
