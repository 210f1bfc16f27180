// Whole-policy runs. The oracle is the Scene's own collision check (FCL
// discs and polygons), which shares no code with ORCA.
#include <gtest/gtest.h>

#include <memory>

#include "mnav/baselines/baselines.hpp"
#include "mnav/baselines/orca.hpp"
#include "mnav/core/parallel.hpp"
#include "mnav/core/rng.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/simulation.hpp"

using namespace mnav;
using namespace mnav::baselines;

namespace {

const Registries& reg() {
  static Registries r;
  static const bool r_once = [](Registries& x) {
    register_baselines(x);
    return true;
  }(r);
  (void)r_once;
  return r;
}

// n holonomic agents with random starts and goals in a w x w square, no
// two starts or goals closer than 3 radii.
Scenario open_space(int n, double w, std::uint64_t seed) {
  Scenario s;
  s.name = "open";
  s.seed = seed;
  s.config.dt = 0.1;
  s.config.time_limit = 120.0;
  s.config.goal_tolerance = 0.1;
  s.robot.kinematics = Kinematics::Holonomic;
  s.robot.radius = 0.2;
  s.policy.type = "orca";
  Rng rng(seed, 77);
  auto sample = [&](std::vector<Vec2>& taken) {
    for (;;) {
      const Vec2 p{rng.uniform(-w / 2, w / 2), rng.uniform(-w / 2, w / 2)};
      bool ok = true;
      for (Vec2 q : taken) ok = ok && norm(p - q) > 3.0 * s.robot.radius;
      if (ok) {
        taken.push_back(p);
        return p;
      }
    }
  };
  std::vector<Vec2> starts, goals;
  for (int k = 0; k < n; ++k) {
    AgentSpec a;
    a.start = sample(starts);
    a.goal = sample(goals);
    a.params = s.robot;
    s.agents.push_back(a);
  }
  return s;
}

int count(const Scene& s, AgentStatus st) {
  int c = 0;
  for (std::size_t i = 0; i < s.num_agents(); ++i) c += s.status(static_cast<AgentId>(i)) == st;
  return c;
}

}  // namespace

TEST(OrcaScenes, OpenSpaceHolonomicIsCollisionFree) {
  for (std::uint64_t seed = 0; seed < 6; ++seed) {
    const Scenario sc = open_space(40, 12.0, seed);
    RunOptions opt;
    opt.params = {{"safety_margin", "0.01"}};
    Simulation sim(sc, reg(), opt);
    sim.run();
    EXPECT_EQ(count(sim.scene(), AgentStatus::Collided), 0) << "seed " << seed;
    EXPECT_GE(count(sim.scene(), AgentStatus::Arrived), 36) << "seed " << seed;
  }
}

TEST(OrcaScenes, ObstaclesAreAvoided) {
  // 16 holonomic agents cross, left to right and back, a field of boxes and
  // a non-convex L; none may touch an obstacle or each other.
  Scenario sc = open_space(1, 1.0, 0);
  sc.agents.clear();
  for (int k = 0; k < 8; ++k) {
    const double y = -3.5 + k;
    for (int side : {-1, 1}) {
      AgentSpec a;
      a.start = {6.0 * side, y};
      a.goal = {-6.0 * side, y + 0.5 * side};
      a.params = sc.robot;
      sc.agents.push_back(a);
    }
  }
  sc.obstacles = {
      {{-2.5, -2.5}, {-1.5, -2.5}, {-1.5, -1.5}, {-2.5, -1.5}},
      {{-2.5, 1.0}, {-1.5, 1.0}, {-1.5, 2.0}, {-2.5, 2.0}},
      {{1.0, -0.8}, {2.0, -0.8}, {2.0, 0.2}, {1.0, 0.2}},
      {{-0.5, 2.5}, {1.5, 2.5}, {1.5, 3.0}, {0.0, 3.0}, {0.0, 4.0}, {-0.5, 4.0}},  // L, CCW
  };
  validate_scenario(sc);
  RunOptions opt;
  opt.params = {{"safety_margin", "0.01"}, {"time_horizon_obst", "2"}};
  Simulation sim(sc, reg(), opt);
  int touching = 0;
  while (!sim.scene().done()) {
    sim.step();
    touching += static_cast<int>(sim.scene().contacts().agent_obstacle.size());
  }
  EXPECT_EQ(touching, 0);
  EXPECT_EQ(count(sim.scene(), AgentStatus::Collided), 0);
  // ORCA is local: agents aimed straight at a box face may stall behind it.
  EXPECT_GE(count(sim.scene(), AgentStatus::Arrived), 6);
}

TEST(OrcaScenes, DeterministicAtAnyThreadCount) {
  for (const char* policy : {"orca", "nh-orca"}) {
    const Scenario sc = generate_scenario("circle", 40, 1);
    std::uint64_t h[2];
    for (std::size_t t = 1; t <= 2; ++t) {
      RunOptions opt;
      opt.policy = policy;
      opt.threads = t;
      Simulation sim(sc, reg(), opt);
      for (int k = 0; k < 150; ++k) sim.step();
      h[t - 1] = sim.scene().state_hash();
    }
    EXPECT_EQ(h[0], h[1]) << policy;
  }
}

// Large enough that the act phase is split into many ranges, handed to
// whichever thread is free, in the index's order rather than the ids':
// the ids are scattered over the plane, so the two orders differ. The same
// episode, bit for bit, on 1, 2 and 3 threads, for both policies, with
// an agent removed on the way.
TEST(OrcaScenes, ManyRangesInTheIndexOrderAtAnyThreadCount) {
  Scenario sc;
  sc.name = "scattered-3000";
  sc.config.time_limit = 1e3;
  Rng rng(17, 1);
  for (int i = 0; i < 3000; ++i) {
    // A grid of 1 m pitch, each site given to a random id.
    const int site = static_cast<int>((static_cast<std::uint64_t>(i) * 2654435761u) % 3000);
    AgentSpec a;
    a.start = {static_cast<double>(site % 60), static_cast<double>(site / 60)};
    a.goal = {60.0 - a.start.x + rng.uniform(-0.2, 0.2), 50.0 - a.start.y};
    a.theta = rng.uniform(-3.0, 3.0);
    a.params = sc.robot;
    sc.agents.push_back(a);
  }
  for (const char* policy : {"orca", "nh-orca"}) {
    std::uint64_t h[3];
    for (std::size_t t = 1; t <= 3; ++t) {
      RunOptions opt;
      opt.policy = policy;
      opt.threads = t;
      Simulation sim(sc, reg(), opt);
      for (int k = 0; k < 25; ++k) {
        if (k == 10) sim.remove_agent(1234);  // left out of the index from then on
        sim.step();
      }
      EXPECT_GT(sim.scene().path_length(0), 0.1) << policy;  // they move
      EXPECT_EQ(sim.scene().status(1234), AgentStatus::Removed);
      h[t - 1] = sim.scene().state_hash();
    }
    EXPECT_EQ(h[0], h[1]) << policy;
    EXPECT_EQ(h[0], h[2]) << policy;
  }
}

// act() handed another list of agents than the last one, with no reset in
// between (a direct caller may do so): each command goes to its agent, the
// same as from a policy reset on that list.
TEST(OrcaScenes, ActFollowsTheListItIsGiven) {
  const Scenario sc = generate_scenario("random", 30, 2);
  RunOptions opt;
  opt.policy = "straight";
  Simulation sim(sc, reg(), opt);
  for (int k = 0; k < 5; ++k) sim.step();
  const Scene& s = sim.scene();
  std::vector<AgentId> all, some;
  for (AgentId i = 0; i < s.num_agents(); ++i) all.push_back(i);
  for (AgentId i = s.num_agents(); i-- > 0;)
    if (i % 3 != 0) some.push_back(i);  // fewer, in reverse
  ThreadPool pool(2);
  const StepContext ctx{s, pool, 7};
  const Params p = Params::resolve(OrcaPolicy::params(), {});
  OrcaPolicy reused(p), fresh(p);
  reused.reset(s, all, 7);
  std::vector<Action> a_all(all.size()), a_some(some.size()), want(some.size());
  reused.act(ctx, all, a_all);
  reused.act(ctx, some, a_some);
  fresh.reset(s, some, 7);
  fresh.act(ctx, some, want);
  for (std::size_t k = 0; k < some.size(); ++k) {
    EXPECT_EQ(a_some[k].a, want[k].a) << "agent " << some[k];
    EXPECT_EQ(a_some[k].b, want[k].b) << "agent " << some[k];
  }
}

TEST(NhOrcaScenes, CircleIsCollisionFree) {
  // The paper's circle crossing, 30 to 90 differential robots.
  for (int n : paper_agent_counts("circle")) {
    const Scenario sc = generate_scenario("circle", n, 0);
    RunOptions opt;
    opt.policy = "nh-orca";
    opt.threads = 2;
    Simulation sim(sc, reg(), opt);
    sim.run();
    EXPECT_EQ(count(sim.scene(), AgentStatus::Collided), 0) << n << " agents";
    EXPECT_GT(count(sim.scene(), AgentStatus::Arrived), 0) << n << " agents";
  }
}
