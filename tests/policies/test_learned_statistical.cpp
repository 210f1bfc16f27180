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
  check_tight("deepmnavigate", {{"abreast.yaml", 0.6}, {"queue.yaml", 0.6}, {"junction.yaml", 0.4}, {"door.yaml", 0.2}});
}

TEST(LearnedStatistical, LocalDrlInTightScenes) {
  check_tight("local-drl", {{"corridor-two-way.yaml", 0.6}, {"parked.yaml", 0.3}, {"door.yaml", 0.4}});
}

// Circle-30 (the paper's Table II), 3 seeds: DeepMNavigate at the paper's
// success with no collision.
TEST(LearnedStatistical, DeepMNavigateCircle30) {
  ASSERT_FALSE(policies::default_weights("deepmnavigate").empty()) << "no shipped model";
  Registries reg;
  policies::register_policies(reg);
  double success = 0, collision = 0;
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    RunOptions o;
    o.policy = "deepmnavigate";
    o.seed = seed;
    Simulation sim(generate_scenario("circle", 30, seed), reg, o);
    sim.run();
    const Metrics m = compute_metrics(sim.scene());
    success += m.success_rate / 3;
    collision += m.collision_rate / 3;
  }
  std::printf("deepmnavigate circle-30: success %.3f collision %.3f\n", success, collision);
  EXPECT_GE(success, 0.95);
  EXPECT_EQ(collision, 0.0);
}
