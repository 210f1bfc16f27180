// ORCA's act() phase (neighbour tree + half-planes + linear programs for
// every agent), and whole episodes of the reference circle. Reported per
// agent-step; the cost must stay about flat from 100 to 10 000 agents (the
// neighbour search is a k-d tree, no all-pairs loops). No reference ORCA
// implementation (RVO2) is installed on the benchmark machine, so there is
// no ratio against one; see BENCHMARKS.md, section ORCA.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "mnav/baselines/baselines.hpp"
#include "mnav/baselines/orca.hpp"
#include "mnav/core/parallel.hpp"
#include "mnav/core/rng.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/simulation.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

// n holonomic agents (R = 0.12 m) on a jittered 1 m grid, each with a goal
// 20 m away in a random direction and a random current velocity, so every
// agent has a full neighbourhood and non-trivial constraints.
mnav::Scene random_scene(int n, mnav::Rng& rng) {
  mnav::SceneConfig c;
  c.time_limit = 1e9;
  mnav::Scene s(c);
  mnav::AgentParams p;
  p.kinematics = mnav::Kinematics::Holonomic;
  const int side = static_cast<int>(std::ceil(std::sqrt(n)));
  for (int i = 0; i < n; ++i) {
    const mnav::Vec2 at{1.0 * (i % side) + rng.uniform(-0.3, 0.3), 1.0 * (i / side) + rng.uniform(-0.3, 0.3)};
    const double a = rng.uniform(-kPi, kPi);
    s.add_agent(p, at, a, at + mnav::Vec2{20.0 * std::cos(a), 20.0 * std::sin(a)});
  }
  // One step with random velocities, so that v is not zero.
  std::vector<mnav::Action> act(n);
  for (auto& x : act) x = mnav::Action::velocity({rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05)});
  s.step(act);
  return s;
}

void BM_OrcaAct(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  mnav::Rng rng(1, 0);
  const mnav::Scene s = random_scene(n, rng);
  std::vector<mnav::AgentId> ids(n);
  for (int i = 0; i < n; ++i) ids[i] = static_cast<mnav::AgentId>(i);
  std::vector<mnav::Action> actions(n);
  mnav::baselines::OrcaOptions o;  // defaults: 4 m, 10 neighbours, 2 s
  mnav::baselines::OrcaPolicy policy(o);
  policy.reset(s, ids, 0);
  mnav::ThreadPool pool(1);
  for (auto _ : st) {
    policy.act({s, pool, 0}, ids, actions);
    benchmark::DoNotOptimize(actions.data());
  }
  st.counters["ns_per_agent_step"] = benchmark::Counter(
      static_cast<double>(st.iterations()) * n, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_OrcaAct)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

// The reference scene (scenarios/orca_circle_250.yaml), built in code:
// 250 holonomic agents on a 200 m circle, whole episode per iteration
// (act + integrate + FCL collision check), one thread.
mnav::Scenario circle250() {
  mnav::Scenario sc;
  sc.name = "orca-circle-250";
  sc.config.dt = 0.25;
  sc.config.time_limit = 1000.0;
  sc.config.goal_tolerance = 1.5;
  sc.robot = {1.5, 2.0, 1.0, mnav::Kinematics::Holonomic};
  sc.policy.type = "orca";
  sc.policy.params = {{"neighbor_dist", "15"}, {"max_neighbors", "10"}, {"time_horizon", "10"},
                      {"time_horizon_obst", "10"}, {"pref_speed", "1"}, {"safety_margin", "0.5"}};
  for (int k = 0; k < 250; ++k) {
    const double a = 2.0 * kPi * k / 250;
    mnav::AgentSpec ag;
    ag.start = {200.0 * std::cos(a), 200.0 * std::sin(a)};
    ag.goal = -ag.start;
    ag.theta = mnav::wrap_angle(a + kPi);
    ag.params = sc.robot;
    sc.agents.push_back(ag);
  }
  return sc;
}

void BM_OrcaCircle250Episode(benchmark::State& st) {
  mnav::Registries reg;
  mnav::baselines::register_baselines(reg);
  const mnav::Scenario sc = circle250();
  double agent_steps = 0.0;
  for (auto _ : st) {
    mnav::Simulation sim(sc, reg);
    sim.run();
    agent_steps += 250.0 * static_cast<double>(sim.scene().steps());
    if (sim.scene().contacts().agent_agent.size() > 0) st.SkipWithError("collision");
  }
  st.counters["ns_per_agent_step"] =
      benchmark::Counter(agent_steps, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_OrcaCircle250Episode)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
