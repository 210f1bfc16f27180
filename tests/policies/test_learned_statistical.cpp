// Statistical tests of the shipped learned policies as users run them
// (default parameters: sampled actions, the laser guard on), over seeds:
// the tight-space test scenes (scenarios/tight/, never trained on) and a
// benchmark cell. Thresholds sit below what the shipped models measured
// (docs/learning.md, "Training changes and their measured effect") with a
// margin; a model that collides or stalls where these did fails them.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>

#include "../common/tight_scenes.hpp"
#include "mnav/core/metrics.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/policies/policies.hpp"

using namespace mnav;

namespace {

struct Expect {
  const char* scene;
  double min_success;
};

void check_tight(const std::string& policy, const std::vector<Expect>& expect) {
  ASSERT_FALSE(policies::default_weights(policy).empty()) << "no shipped " << policy << " model";
  Registries reg;
  policies::register_policies(reg);
  const auto res = tight::run_tight_scenes(reg, policy, {}, 3, 0, 0.1);
  std::map<std::string, tight::SceneRates> by;
  for (const auto& r : res) {
    std::printf("%s %-22s success %.3f collision %.3f stuck %.3f\n", policy.c_str(), r.scene.c_str(), r.success(),
                r.collision(), r.stuck_rate());
    by[r.scene] = r;
    EXPECT_EQ(r.collided, 0) << policy << " collided in " << r.scene;
  }
  for (const auto& e : expect) {
    ASSERT_TRUE(by.count(e.scene)) << e.scene;
    EXPECT_GE(by[e.scene].success(), e.min_success) << policy << " in " << e.scene;
  }
}

}  // namespace

TEST(LearnedStatistical, DeepMNavigateInTightScenes) {
  // Measured (0.1.0-dev.4: guide, recovery): 1.0, 0.78, 1.0, 0.89, 0.60, 1.0.
  check_tight("deepmnavigate", {{"abreast.yaml", 0.8},
                                {"corridor-two-way.yaml", 0.5},
                                {"door.yaml", 0.7},
                                {"junction.yaml", 0.6},
                                {"parked.yaml", 0.4},
                                {"queue.yaml", 0.8}});
}

TEST(LearnedStatistical, LocalDrlInTightScenes) {
  // Measured (0.1.0-dev.4: recovery): 0.58, 1.0, 0.67, 0.78, 1.0, 0.80.
  check_tight("local-drl", {{"abreast.yaml", 0.4},
                            {"corridor-two-way.yaml", 0.8},
                            {"door.yaml", 0.4},
                            {"junction.yaml", 0.5},
                            {"parked.yaml", 0.7},
                            {"queue.yaml", 0.6}});
}

namespace {

// Mean success and collision rate of the shipped deepmnavigate over seeds
// 0..2 of a benchmark cell (the paper's Tables II and III).
std::pair<double, double> dmn_cell(const std::string& family, int agents) {
  Registries reg;
  policies::register_policies(reg);
  double success = 0, collision = 0;
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    RunOptions o;
    o.policy = "deepmnavigate";
    o.seed = seed;
    Simulation sim(generate_scenario(family, agents, seed), reg, o);
    sim.run();
    const Metrics m = compute_metrics(sim.scene());
    success += m.success_rate / 3;
    collision += m.collision_rate / 3;
  }
  std::printf("deepmnavigate %s-%d: success %.3f collision %.3f\n", family.c_str(), agents, success, collision);
  return {success, collision};
}

}  // namespace

// Circle-30, 3 seeds: DeepMNavigate at the paper's success with no collision.
TEST(LearnedStatistical, DeepMNavigateCircle30) {
  ASSERT_FALSE(policies::default_weights("deepmnavigate").empty()) << "no shipped model";
  const auto [success, collision] = dmn_cell("circle", 30);
  EXPECT_GE(success, 0.95);
  EXPECT_EQ(collision, 0.0);
}

// Room-10 and evacuation, 3 seeds: with its guide DeepMNavigate finds its way
// round the pillars and out of the door (measured 1.0 and 1.0; without the
// guide, 0.1.0-dev.3: 0.92 and 0.63).
TEST(LearnedStatistical, DeepMNavigateRoomAndEvacuation) {
  ASSERT_FALSE(policies::default_weights("deepmnavigate").empty()) << "no shipped model";
  const auto room = dmn_cell("room", 10), evac = dmn_cell("evacuation", 6);
  EXPECT_GE(room.first, 0.9);
  EXPECT_GE(evac.first, 0.9);
  EXPECT_EQ(room.second, 0.0);
  EXPECT_EQ(evac.second, 0.0);
}
