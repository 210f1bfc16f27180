// mnav::policies::Environment: the scene as an RL environment.
// Its observation is the Observer's, its reward the paper's (recomputed
// here from positions), its experts the policies' own runs; bad input
// changes nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mnav/baselines/baselines.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/policies/environment.hpp"
#include "mnav/policies/observer.hpp"
#include "mnav/policies/policies.hpp"

using namespace mnav;
using namespace mnav::policies;

namespace {
std::vector<Action> fixed(std::size_t n) { return std::vector<Action>(n, Action::unicycle(0.7, 0.3)); }
}  // namespace

TEST(Environment, ObservationIsTheObserversWithOrWithoutCallerMemory) {
  const Scenario sc = generate_scenario("room", 6, 1);
  Environment own({}), given({});
  Observer ref("local-drl");
  Scene scene = make_scene(sc);
  std::vector<AgentId> ids(scene.num_agents());
  for (AgentId i = 0; i < ids.size(); ++i) ids[i] = i;
  own.reset(sc);
  const std::size_t n = ids.size(), vs = own.observer().vec_size();
  std::vector<float> buf(n * vs, -1.0f), rewards(n), r2(n), raw, input;
  given.reset(sc, buf, {});
  ref.reset(scene, ids);
  ref.observe(scene, ids, raw, input);
  ASSERT_EQ(std::vector<float>(own.raw().begin(), own.raw().end()), raw);
  ASSERT_EQ(buf, raw);
  for (int k = 0; k < 20; ++k) {
    const auto a = fixed(n);
    own.step(a, rewards);
    given.step(a, r2, buf, {});
    scene.step(a);
    ref.observe(scene, ids, raw, input);
    ASSERT_EQ(std::vector<float>(own.raw().begin(), own.raw().end()), raw) << "step " << k;
    ASSERT_EQ(buf, raw) << "step " << k;
    ASSERT_EQ(rewards, r2);
    ASSERT_EQ(own.scene().state_hash(), scene.state_hash());
  }
}

TEST(Environment, RewardIsThePapersComputedFromPositions) {
  Scenario sc;
  AgentSpec a;
  a.start = {0, 0};
  a.goal = {3, 0};
  sc.agents = {a};
  Environment env({});
  env.reset(sc);
  std::vector<float> r(1);
  double prev = 3.0;
  for (int k = 0; k < 5; ++k) {
    const std::vector<Action> act{Action::unicycle(0.8, k % 2 ? 0.9 : 0.2)};
    env.step(act, r);
    const double d = norm(env.scene().goal(0) - env.scene().position(0));
    const double smooth = k % 2 ? -0.1 * 0.9 : 0.0;
    EXPECT_NEAR(r[0], 2.5 * (prev - d) + smooth, 1e-6) << k;
    prev = d;
  }
}

TEST(Environment, BadInputChangesNothing) {
  const Scenario sc = generate_scenario("circle", 4, 0);
  Environment env({});
  env.reset(sc);
  const std::uint64_t h = env.scene().state_hash();
  auto a = fixed(4);
  std::vector<float> r(4), small(3), raw(4 * env.observer().vec_size() - 1);
  a[2].b = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(env.step(a, r), Error);
  a[2].b = 0.0;
  EXPECT_THROW(env.step(a, small), Error);
  EXPECT_THROW(env.step(a, r, raw, {}), Error);
  EXPECT_THROW(env.step(fixed(3), r), Error);
  EXPECT_EQ(env.scene().state_hash(), h);
  EXPECT_EQ(env.scene().steps(), 0u);
  EnvironmentOptions orca;
  orca.observation = "orca";
  EXPECT_THROW(Environment{orca}, Error);
  EnvironmentOptions bad;
  bad.reward.arrival = std::numeric_limits<double>::infinity();
  EXPECT_THROW(Environment{bad}, Error);
}

TEST(Environment, ExpertStepsReproduceThePolicysRun) {
  Registries reg;
  baselines::register_baselines(reg);
  const Scenario sc = generate_scenario("random", 8, 3);
  Environment env({});
  env.reset(sc);
  RunOptions opt;
  opt.policy = "orca";
  Simulation sim(sc, reg, opt);
  std::vector<Action> a(8);
  std::vector<float> r(8);
  while (!sim.scene().done()) {
    env.expert_actions({"orca", {}}, reg, a);
    env.step(a, r);
    sim.step();
    ASSERT_EQ(env.scene().state_hash(), sim.scene().state_hash()) << "t = " << sim.scene().time();
  }
  EXPECT_TRUE(env.scene().done());
}
