// The public Observer gives an embedder exactly what the learned
// plugins feed their networks: checked by running the shipped network on
// the Observer's input and comparing with the plugin's own action.
#include <gtest/gtest.h>

#include <algorithm>

#include "mnav/core/parallel.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/policies/observer.hpp"
#include "mnav/policies/policies.hpp"
#include "network.hpp"
#include "weights.hpp"

using namespace mnav;
using namespace mnav::policies;

TEST(Observer, LocalDrlInputIsWhatThePolicyActsOn) {
  ASSERT_FALSE(default_weights("local-drl").empty()) << "no shipped local-drl model";
  Registries reg;
  register_policies(reg);
  const Scenario sc = generate_scenario("room", 8, 2);
  RunOptions opt;
  opt.policy = "local-drl";
  Simulation sim(sc, reg, opt);
  for (int k = 0; k < 15; ++k) sim.step();  // somewhere mid-episode
  const Scene& scene = sim.scene();
  std::vector<AgentId> agents;
  for (AgentId i = 0; i < scene.num_agents(); ++i)
    if (scene.status(i) == AgentStatus::Active) agents.push_back(i);
  ASSERT_FALSE(agents.empty());

  // The plugin's mean action, no guard: the network's output, scaled.
  auto policy = reg.policies.create("local-drl", {{"stochastic", "false"}, {"guard", "0"}, {"goal_approach", "0"}});
  policy->reset(scene, agents, 0);
  ThreadPool pool(1);
  std::vector<Action> actions(agents.size());
  policy->act(StepContext{scene, pool, 0}, agents, actions);

  Observer obs("local-drl");
  ASSERT_EQ(obs.vec_size(), 3u * 512u + 4u);
  EXPECT_EQ(obs.map_size(), 0u);
  obs.reset(scene, agents);
  std::vector<float> raw, input;
  obs.observe(scene, agents, raw, input);
  ASSERT_EQ(input.size(), agents.size() * obs.vec_size());
  // The raw goal entries are the straight line (local-drl has no guide).
  for (std::size_t k = 0; k < agents.size(); ++k)
    EXPECT_NEAR(raw[k * obs.vec_size() + 3 * 512], norm(scene.goal(agents[k]) - scene.position(agents[k])), 1e-5);

  LoadedWeights w = load_weights(default_weights("local-drl"), "local-drl");
  torch::NoGradGuard ng;
  const auto vec = torch::from_blob(input.data(), {static_cast<int64_t>(agents.size()),
                                                   static_cast<int64_t>(obs.vec_size())}, torch::kFloat32);
  const torch::Tensor mean = w.net->mean(vec, MapWindow{}).contiguous();
  const float* m = mean.data_ptr<float>();
  for (std::size_t k = 0; k < agents.size(); ++k) {
    const AgentParams& p = scene.params(agents[k]);
    EXPECT_EQ(actions[k].a, std::clamp(static_cast<double>(m[2 * k]), 0.0, 1.0) * p.max_speed) << k;
    EXPECT_EQ(actions[k].b, std::clamp(static_cast<double>(m[2 * k + 1]), -1.0, 1.0) * p.max_angular) << k;
  }
}

TEST(Observer, DeepMNavigateMapAndGuide) {
  ASSERT_FALSE(default_weights("deepmnavigate").empty()) << "no shipped deepmnavigate model";
  const Scenario sc = generate_scenario("room", 4, 0);
  const Scene scene = make_scene(sc);
  const std::vector<AgentId> agents = {0, 1, 2, 3};
  Observer obs("deepmnavigate");
  ASSERT_GT(obs.map_cells(), 0u);
  obs.reset(scene, agents);
  std::vector<float> raw, input, maps;
  obs.observe(scene, agents, raw, input, &maps);
  ASSERT_EQ(maps.size(), agents.size() * obs.map_size());
  const std::uint32_t c = obs.map_cells();
  for (std::size_t k = 0; k < agents.size(); ++k) {
    // The local map is centred on the robot: its own disc (code 1) there.
    EXPECT_EQ(maps[k * obs.map_size() + (c / 2) * c + c / 2], 1.0f) << k;
    // With the guide the goal distance is a path round the pillars: never
    // shorter than the straight line.
    EXPECT_GE(raw[k * obs.vec_size() + 3 * 512] + 1e-4,
              norm(scene.goal(agents[k]) - scene.position(agents[k])));
  }
  // guide=none: the straight line.
  Observer straight("deepmnavigate", {{"guide", "none"}});
  straight.reset(scene, agents);
  straight.observe(scene, agents, raw, input);
  EXPECT_NEAR(raw[3 * 512], norm(scene.goal(0) - scene.position(0)), 1e-5);
  EXPECT_THROW(Observer("warp"), Error);
  EXPECT_THROW(Observer("local-drl", {{"guide", "sideways"}}), Error);
}
