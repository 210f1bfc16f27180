// Statistical: nh-orca over seeds on the paper's circle (30..90) and random
// families. Oracle: the Scene's FCL collision check. Label `statistical`.
#include <gtest/gtest.h>

#include "mnav/baselines/baselines.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/simulation.hpp"

using namespace mnav;

namespace {

struct Tally {
  int agents = 0, arrived = 0, collided = 0;
};

Tally run(const std::string& family, int n, std::uint64_t seed) {
  static Registries reg;
  static const bool reg_once = [](Registries& r) {
    baselines::register_baselines(r);
    return true;
  }(reg);
  (void)reg_once;
  RunOptions opt;
  opt.policy = "nh-orca";
  opt.threads = 2;
  Simulation sim(generate_scenario(family, n, seed), reg, opt);
  sim.run();
  Tally t;
  for (std::size_t i = 0; i < sim.scene().num_agents(); ++i) {
    const AgentStatus s = sim.scene().status(static_cast<AgentId>(i));
    ++t.agents;
    t.arrived += s == AgentStatus::Arrived;
    t.collided += s == AgentStatus::Collided;
  }
  return t;
}

}  // namespace

TEST(NhOrcaStatistical, CircleSeedsAreCollisionFreeAndMostlySucceed) {
  Tally all;
  for (int n : paper_agent_counts("circle"))
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      const Tally t = run("circle", n, seed);
      EXPECT_EQ(t.collided, 0) << n << " agents, seed " << seed;
      all.agents += t.agents;
      all.arrived += t.arrived;
    }
  // results/orca: 0.93-1.00 per count over seeds 0..4.
  EXPECT_GE(all.arrived, 0.9 * all.agents);
}

TEST(NhOrcaStatistical, RandomFamilyIsCollisionFree) {
  for (int n : paper_agent_counts("random"))
    for (std::uint64_t seed = 1; seed <= 3; ++seed) EXPECT_EQ(run("random", n, seed).collided, 0) << n << " " << seed;
}

// Small symmetric circles, where robots meet at the centre at once: at its
// defaults nh-orca must not stay jammed there (its stall_perturbation).
// Without it (stall_perturbation=0, the 0.1 defaults) every robot of every
// one of these circles was stuck.
TEST(NhOrcaStatistical, SmallCirclesDoNotDeadlockAtTheDefaults) {
  for (int n = 3; n <= 12; ++n) {
    Tally all;
    for (std::uint64_t seed = 0; seed < 5; ++seed) {
      const Tally t = run("circle", n, seed);
      EXPECT_EQ(t.collided, 0) << n << " agents, seed " << seed;
      all.agents += t.agents;
      all.arrived += t.arrived;
    }
    EXPECT_GE(all.arrived, 0.95 * all.agents) << n << " agents";
  }
}
