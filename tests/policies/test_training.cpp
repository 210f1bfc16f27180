// Training: exact resume, and the statistical check that PPO learns.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "mnav/baselines/baselines.hpp"
#include "mnav/core/metrics.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/policies/policies.hpp"
#include "weights.hpp"

using namespace mnav;
using namespace mnav::policies;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("mnav-train-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string write_config(const fs::path& dir, const std::string& name, int iterations, int every) {
  const std::string p = (dir / name).string();
  std::ofstream(p) << "network: local-drl\nseed: 11\nthreads: 1\ncheckpoint_every: " << every
                   << "\nenvs: 2\nhorizon: 24\nlaser: {beams: 64, frames: 3}\n"
                      "ppo: {epochs: 2, minibatch: 32}\n"
                      "stages:\n  - {name: a, iterations: 2, scenes: [{family: free, agents: 3}]}\n"
                      "  - {name: b, iterations: "
                   << iterations - 2 << ", scenes: [{family: passage, agents: 2}]}\n";
  return p;
}

}  // namespace

// Stopping after a checkpoint and resuming computes exactly what an
// uninterrupted run computes (fixed seed, one thread).
TEST(Training, ResumeEqualsUninterrupted) {
  const fs::path d = temp_dir("resume");
  const std::string full = write_config(d, "full.yaml", 5, 10);
  const std::string first = write_config(d, "first.yaml", 3, 3);
  train({full, (d / "a").string(), false, 1, true});
  train({first, (d / "b").string(), false, 1, true});
  train({full, (d / "b").string(), true, 1, true});
  LoadedWeights wa = load_weights((d / "a" / "model.pt").string());
  LoadedWeights wb = load_weights((d / "b" / "model.pt").string());
  auto pa = wa.net->named_parameters(), pb = wb.net->named_parameters();
  for (const auto& p : pa) EXPECT_TRUE(torch::equal(p.value(), pb[p.key()])) << p.key();
  EXPECT_EQ(wa.meta.norm.mean, wb.meta.norm.mean);
  EXPECT_EQ(wa.meta.norm.count, wb.meta.norm.count);
  // The log covers every iteration once.
  std::ifstream log(d / "b" / "log.csv");
  int rows = -1;
  for (std::string line; std::getline(log, line);) ++rows;
  EXPECT_EQ(rows, 5);
  fs::remove_all(d);
}

TEST(Training, BadConfigurationsNameTheField) {
  const fs::path d = temp_dir("badcfg");
  auto field_of = [&](const std::string& yaml) {
    const std::string p = (d / "c.yaml").string();
    std::ofstream(p) << yaml;
    try {
      train({p, (d / "out").string(), false, 1, true});
    } catch (const Error& e) {
      return (e.file() == p ? "" : e.file() + "|") + e.field();
    }
    return std::string("<no error>");
  };
  const std::string st = "stages: [{iterations: 1, scenes: [{family: free, agents: 2}]}]\n";
  EXPECT_EQ(field_of("network: resnet\n" + st), "network");
  EXPECT_EQ(field_of("netwrok: local-drl\n" + st), "netwrok");
  EXPECT_EQ(field_of("ppo: {lr: nan}\n" + st), "ppo.lr");
  EXPECT_EQ(field_of("ppo: {gamma: 2}\n" + st), "ppo.gamma");
  EXPECT_EQ(field_of("map: {cells: 48}\n" + st), "map");
  EXPECT_EQ(field_of("stages: []\n"), "stages");
  EXPECT_EQ(field_of("stages: [{iterations: 1, scenes: [{family: maze}]}]\n"), "stages[0].scenes[0]");
  EXPECT_EQ(field_of("init: /nonexistent.pt\n" + st), "/nonexistent.pt|");
  fs::remove_all(d);
}

namespace {
// Deterministic success rate of weights on `n` fresh one-robot scenes.
double success_on_free_one(const std::string& pt, int n) {
  Registries reg;
  register_policies(reg);
  double s = 0;
  for (int k = 0; k < n; ++k) {
    Scenario sc = generate_scenario("free", 1, 1000 + k);
    RunOptions o;
    o.policy = "local-drl";
    o.params = {{"weights", pt}, {"stochastic", "false"}};  // the mean: no luck involved
    Simulation sim(sc, reg, o);
    sim.run();
    s += compute_metrics(sim.scene()).success_rate;
  }
  return s / n;
}
}  // namespace

// Statistical test (fixed seed): PPO takes local-drl from about 0 to at
// least 0.9 success on one robot in free space, evaluated on 20 scenes it
// never trained on.
TEST(TrainingStatistical, LearnsToReachTheGoal) {
  const fs::path d = temp_dir("learn");
  const std::string cfg = std::string(MNAV_TEST_DIR) + "/learn_one_robot.yaml";
  // Iteration 1 only (the untrained policy, plus one update).
  const std::string one = (d / "one.yaml").string();
  {
    std::ifstream in(cfg);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    const auto pos = text.find("iterations: ");
    text.replace(pos, text.find('\n', pos) - pos, "iterations: 1");
    std::ofstream(one) << text;
  }
  train({one, (d / "before").string(), false, 1, true});
  const double before = success_on_free_one((d / "before" / "model.pt").string(), 20);
  train({cfg, (d / "after").string(), false, 1, true});
  const double after = success_on_free_one((d / "after" / "model.pt").string(), 20);
  std::printf("success before %.2f, after %.2f\n", before, after);
  EXPECT_LE(before, 0.2);
  EXPECT_GE(after, 0.9);
  fs::remove_all(d);
}

// deepmnavigate with the map's extra motion channels (heading, speed): the
// network gets 4 input channels, the weights say so, and the plugin runs.
TEST(Training, DeepMNavigateWithMotionChannels) {
  const fs::path d = temp_dir("motion");
  const std::string p = (d / "m.yaml").string();
  std::ofstream(p) << "network: deepmnavigate\nseed: 2\nenvs: 1\nhorizon: 8\nlaser: {beams: 64}\n"
                      "map: {encoder: local-map, cells: 32, extent: 8, extra: motion}\n"
                      "ppo: {epochs: 1, minibatch: 8}\n"
                      "stages: [{iterations: 1, scenes: [{family: free, agents: 3}]}]\n";
  train({p, (d / "out").string(), false, 1, true});
  const std::string pt = (d / "out" / "model.pt").string();
  LoadedWeights w = load_weights(pt, "deepmnavigate");
  EXPECT_EQ(w.meta.obs.map_channels(), 4);
  EXPECT_EQ(w.net->actor_map->conv1->weight.size(1), 4);
  Registries reg;
  register_policies(reg);
  Scenario sc = generate_scenario("room", 5, 0);
  sc.config.time_limit = 2.0;
  RunOptions o;
  o.policy = "deepmnavigate";
  o.params = {{"weights", pt}};
  Simulation sim(sc, reg, o);
  sim.run();
  EXPECT_EQ(sim.scene().steps(), 20u);
  fs::remove_all(d);
}
