// The reference circle (RVO2's "Circle" set-up, scaled down): 60 holonomic
// agents on a circle of radius 50 m, R = 1.5 m, v_max = 2 m/s, dt = 0.25 s,
// neighbor_dist 15, max_neighbors 10, tau = tau_obst = 10 s, pref_speed 1,
// no safety margin.
//
// 1. OrcaReference.PolicyMatchesBruteForceOrca: every commanded velocity of
//    `orca` equals an independent recomputation from the scene state (brute
//    force k nearest by squared distance, agent_half_plane with the agents'
//    current world velocities scene.vx()/vy(), solve_velocity). This pins
//    neighbour selection (k-d tree = brute force), the velocities used and
//    the order of operations.
// 2. OrcaReference.CircleSixtyArrivesWithReferenceSemantics: the published
//    algorithm's 3-D fallback lets discs overlap in the crowded centre (the
//    paper gives no guarantee there, and the reference implementation does
//    not stop agents on contact). Under the reference's semantics
//    (collision_tolerance of one radius: overlaps are not collisions) every
//    agent must arrive, and the deepest overlap stays below one radius.
//    With RVO2's own perturbation (1e-4 m/s) the overlap is measured, not
//    hidden: the test records it and bounds it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "mnav/baselines/baselines.hpp"
#include "mnav/baselines/orca.hpp"
#include "mnav/baselines/orca_geometry.hpp"
#include "mnav/core/parallel.hpp"
#include "mnav/core/scenario.hpp"

using namespace mnav;
using namespace mnav::baselines;

namespace {

constexpr double kPi = 3.14159265358979323846;

Scenario reference_circle(int n, double radius) {
  Scenario s;
  s.name = "orca-circle-ref";
  s.config.dt = 0.25;
  s.config.time_limit = 1000.0;
  s.config.goal_tolerance = 1.5;
  s.robot.radius = 1.5;
  s.robot.max_speed = 2.0;
  s.robot.kinematics = Kinematics::Holonomic;
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * kPi * k / n;
    AgentSpec ag;
    ag.start = {radius * std::cos(a), radius * std::sin(a)};
    ag.goal = {-ag.start.x, -ag.start.y};
    ag.theta = std::atan2(-ag.start.y, -ag.start.x);
    ag.params = s.robot;
    s.agents.push_back(ag);
  }
  validate_scenario(s);
  return s;
}

OrcaOptions reference_options(double perturbation) {
  OrcaOptions o;
  o.neighbor_dist = 15.0;
  o.max_neighbors = 10;
  o.time_horizon = 10.0;
  o.time_horizon_obst = 10.0;
  o.pref_speed = 1.0;
  o.safety_margin = 0.0;
  o.perturbation = perturbation;
  o.step_guard = false;
  return o;
}

// ORCA's velocity for agent i, recomputed from the paper's definitions with
// brute-force neighbours.
Vec2 brute_force_orca(const Scene& s, AgentId i, const OrcaOptions& o) {
  const Vec2 p = s.position(i);
  std::vector<std::pair<double, AgentId>> near;
  for (AgentId j = 0; j < s.num_agents(); ++j) {
    if (j == i) continue;
    const double d2 = norm2(s.position(j) - p);
    if (d2 < o.neighbor_dist * o.neighbor_dist) near.push_back({d2, j});
  }
  std::sort(near.begin(), near.end());
  if (near.size() > static_cast<std::size_t>(o.max_neighbors)) near.resize(o.max_neighbors);
  std::vector<OrcaLine> lines;
  const Vec2 vi{s.vx()[i], s.vy()[i]};
  for (const auto& [d2, j] : near) {
    const bool active = s.status(j) == AgentStatus::Active;
    const Vec2 vj = active ? Vec2{s.vx()[j], s.vy()[j]} : Vec2{};
    lines.push_back(agent_half_plane(p, vi, s.position(j), vj, s.radius(i) + s.radius(j), o.time_horizon,
                                     s.config().dt, active ? 0.5 : 1.0));
  }
  const Vec2 g = s.goal(i) - p;
  const double dist = norm(g);
  const Vec2 pref = dist > 0.0 ? g * (std::min(o.pref_speed, dist / s.config().dt) / dist) : Vec2{};
  return solve_velocity(lines, 0, s.params(i).max_speed, pref).velocity;
}

}  // namespace

TEST(OrcaReference, PolicyMatchesBruteForceOrca) {
  const Scenario sc = reference_circle(60, 50.0);
  Scene s = make_scene(sc);
  const OrcaOptions o = reference_options(0.0);
  OrcaPolicy pol(o);
  std::vector<AgentId> ids(s.num_agents());
  for (AgentId i = 0; i < ids.size(); ++i) ids[i] = i;
  pol.reset(s, ids, 0);
  ThreadPool pool(1);
  std::vector<Action> act(ids.size());
  for (int step = 0; step < 160 && !s.done(); ++step) {
    pol.act(StepContext{s, pool, 0}, ids, act);
    for (AgentId i : ids) {
      if (s.status(i) != AgentStatus::Active) continue;
      const Vec2 ref = brute_force_orca(s, i, o);
      ASSERT_EQ(ref.x, act[i].a) << "step " << step << " agent " << i;
      ASSERT_EQ(ref.y, act[i].b) << "step " << step << " agent " << i;
    }
    s.step(act);
    // Holonomic agents read back their world velocity exactly (dt = 2^-2).
    for (AgentId i : ids)
      if (s.status(i) == AgentStatus::Active && std::hypot(act[i].a, act[i].b) <= s.params(i).max_speed) {
        ASSERT_EQ(s.vx()[i], act[i].a);
        ASSERT_EQ(s.vy()[i], act[i].b);
      }
  }
}

TEST(OrcaReference, CircleSixtyArrivesWithReferenceSemantics) {
  Scenario sc = reference_circle(60, 50.0);
  sc.config.collision_tolerance = sc.robot.radius;  // overlaps do not stop agents
  Scene s = make_scene(sc);
  OrcaPolicy pol(reference_options(1e-4));
  std::vector<AgentId> ids(s.num_agents());
  for (AgentId i = 0; i < ids.size(); ++i) ids[i] = i;
  pol.reset(s, ids, 0);
  ThreadPool pool(1);
  std::vector<Action> act(ids.size());
  const double two_r = 2.0 * sc.robot.radius;
  double min_dist = 1e300;
  while (!s.done()) {
    pol.act(StepContext{s, pool, 0}, ids, act);
    s.step(act);
    for (std::size_t i = 0; i < ids.size(); ++i)
      for (std::size_t j = i + 1; j < ids.size(); ++j)
        min_dist = std::min(min_dist, std::hypot(s.px()[i] - s.px()[j], s.py()[i] - s.py()[j]));
  }
  // Measured with the published algorithm: the fallback overlaps discs, but
  // by less than one radius (independent all-pairs distance every step).
  std::printf("closest approach %.4f m (touching at %.1f m)\n", min_dist, two_r);
  EXPECT_GT(min_dist, two_r - sc.robot.radius);
  std::size_t arrived = 0;
  for (AgentId i : ids) arrived += s.status(i) == AgentStatus::Arrived;
  EXPECT_EQ(arrived, ids.size());
}
