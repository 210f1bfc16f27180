// nh-orca with and without the roadmap guide on scenes where walls block
// the straight line: the one-door room (evacuation) and a hall split by a
// wall with one gap (the `passage` training family). Oracle: the Scene's
// FCL collision check and arrival count. Label `statistical`.
#include <gtest/gtest.h>

#include "mnav/baselines/baselines.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/simulation.hpp"

using namespace mnav;

namespace {

struct Tally {
  int agents = 0, arrived = 0, collided = 0;
  Tally& operator+=(const Tally& o) {
    agents += o.agents, arrived += o.arrived, collided += o.collided;
    return *this;
  }
};

const Registries& reg() {
  static Registries r;
  static const bool r_once = [](Registries& x) {
    baselines::register_baselines(x);
    return true;
  }(r);
  (void)r_once;
  return r;
}

Tally run(const std::string& policy, const std::string& family, int n, std::uint64_t seed, bool roadmap,
          std::size_t threads = 1, std::uint64_t* hash = nullptr) {
  RunOptions opt;
  opt.policy = policy;
  opt.threads = threads;
  opt.params = {{"roadmap", roadmap ? "true" : "false"}};
  Simulation sim(generate_scenario(family, n, seed), reg(), opt);
  sim.run();
  Tally t;
  for (std::size_t i = 0; i < sim.scene().num_agents(); ++i) {
    const AgentStatus s = sim.scene().status(static_cast<AgentId>(i));
    ++t.agents;
    t.arrived += s == AgentStatus::Arrived;
    t.collided += s == AgentStatus::Collided;
  }
  if (hash) *hash = sim.scene().state_hash();
  return t;
}

}  // namespace

// Measured over seeds 1..10 (docs/orca.md): 1.00 of the robots leave with
// the roadmap, 0.45 without.
TEST(RoadmapScenes, NhOrcaLeavesTheRoomThroughTheDoor) {
  Tally with, without;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Tally a = run("nh-orca", "evacuation", 6, seed, true);
    EXPECT_EQ(a.collided, 0) << "seed " << seed;
    with += a;
    without += run("nh-orca", "evacuation", 6, seed, false);
  }
  EXPECT_GE(with.arrived, 0.85 * with.agents);
  EXPECT_GE(with.arrived - without.arrived, 0.25 * with.agents) << "without: " << without.arrived;
}

// Six robots, three from each side of a wall with one 0.5-1.2 m gap.
// Measured over seeds 1..10: 1.00 arrive with the roadmap, 0.33 without.
TEST(RoadmapScenes, NhOrcaCrossesTheWallGap) {
  Tally with, without;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Tally a = run("nh-orca", "passage", 6, seed, true);
    EXPECT_EQ(a.collided, 0) << "seed " << seed;
    with += a;
    without += run("nh-orca", "passage", 6, seed, false);
  }
  EXPECT_GE(with.arrived, 0.85 * with.agents);
  EXPECT_GE(with.arrived - without.arrived, 0.25 * with.agents) << "without: " << without.arrived;
}

// Holonomic orca through a field of boxes and a non-convex L, each robot's
// straight line blocked by a wall: with the guide all arrive, none touches anything.
TEST(RoadmapScenes, HolonomicOrcaGoesRoundObstacles) {
  Scenario sc;
  sc.config.time_limit = 60.0;
  sc.robot.kinematics = Kinematics::Holonomic;
  sc.robot.radius = 0.2;
  sc.obstacles = {
      {{-3, -3.5}, {-2, -3.5}, {-2, 3.5}, {-3, 3.5}},                                   // a wall
      {{1.5, -1}, {2.5, -1}, {2.5, 1}, {1.5, 1}},                                         // a box
      {{0, 2}, {2, 2}, {2, 2.5}, {0.5, 2.5}, {0.5, 4}, {0, 4}},                           // an L, CCW
  };
  for (int k = 0; k < 6; ++k) {
    AgentSpec a;
    a.start = {-5.0, -2.5 + k};
    a.goal = {5.0, 2.5 - k};
    a.params = sc.robot;
    sc.agents.push_back(a);
  }
  validate_scenario(sc);
  for (bool roadmap : {false, true}) {
    RunOptions opt;
    opt.policy = "orca";
    opt.params = {{"roadmap", roadmap ? "true" : "false"}, {"safety_margin", "0.01"}};
    Simulation sim(sc, reg(), opt);
    int touching = 0;
    while (!sim.scene().done()) {
      sim.step();
      touching += static_cast<int>(sim.scene().contacts().agent_obstacle.size());
    }
    int arrived = 0;
    for (std::size_t i = 0; i < sim.scene().num_agents(); ++i)
      arrived += sim.scene().status(static_cast<AgentId>(i)) == AgentStatus::Arrived;
    // Measured: 0 of 6 arrive without the guide (all pressed against the wall).
    if (roadmap) {
      EXPECT_EQ(touching, 0);
      EXPECT_EQ(arrived, 6);
    } else {
      EXPECT_LE(arrived, 3);
    }
  }
}

// Without obstacles the guide has nothing to do: the same bits as without it.
TEST(RoadmapScenes, OpenSpaceIsUnchanged) {
  std::uint64_t h1 = 0, h2 = 0;
  run("nh-orca", "circle", 30, 1, true, 1, &h1);
  run("nh-orca", "circle", 30, 1, false, 1, &h2);
  EXPECT_EQ(h1, h2);
}

TEST(RoadmapScenes, DeterministicAtAnyThreadCount) {
  for (const char* policy : {"orca", "nh-orca"}) {
    std::uint64_t h1 = 0, h2 = 0;
    run(policy, "room", 10, 2, true, 1, &h1);
    run(policy, "room", 10, 2, true, 2, &h2);
    EXPECT_EQ(h1, h2) << policy;
  }
}
