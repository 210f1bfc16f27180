// Training: exact resume, and the statistical check that PPO learns.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "mnav/baselines/baselines.hpp"
#include "mnav/core/metrics.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/policies/policies.hpp"
#include "observation.hpp"
#include "train_dir.hpp"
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

// A run killed before its first checkpoint was complete resumes too (issue
// 16 item 4): with no checkpoint at all it starts over, with a checkpoint
// but no `latest` (killed between the two) it takes the newest complete
// checkpoint; either way it ends where an uninterrupted run ends.
TEST(Training, ResumeWithoutLatestOrAnyCheckpoint) {
  const fs::path d = temp_dir("resumenone");
  const std::string full = write_config(d, "full.yaml", 4, 10);
  const std::string part = write_config(d, "part.yaml", 3, 3);
  train({full, (d / "a").string(), false, 1, true});
  fs::create_directories(d / "b" / "checkpoints" / "ckpt-0000001.tmp");  // a torn first checkpoint
  std::ofstream(d / "b" / "log.csv") << "iteration,stage\n0,a\n";
  train({full, (d / "b").string(), true, 1, true});
  train({part, (d / "c").string(), false, 1, true});
  fs::remove(d / "c" / "checkpoints" / "latest");
  train({full, (d / "c").string(), true, 1, true});
  LoadedWeights wa = load_weights((d / "a" / "model.pt").string());
  for (const char* run : {"b", "c"}) {
    LoadedWeights w = load_weights((d / run / "model.pt").string());
    auto pa = wa.net->named_parameters(), pw = w.net->named_parameters();
    for (const auto& p : pa) EXPECT_TRUE(torch::equal(p.value(), pw[p.key()])) << run << " " << p.key();
    std::ifstream log(d / run / "log.csv");
    int rows = -1;
    for (std::string line; std::getline(log, line);) ++rows;
    EXPECT_EQ(rows, 4) << run;
  }
  fs::remove_all(d);
}

// Resume checks its files: a garbage log line, an
// iteration that is not an integer or lies outside the configuration, are
// one clear error naming the file, never a raw library message or a run
// that goes on.
TEST(Training, ResumeRefusesCorruptFiles) {
  const fs::path d = temp_dir("resumebad");
  const std::string cfg = write_config(d, "c.yaml", 4, 2);
  const std::string first = write_config(d, "first.yaml", 3, 2);
  train({first, (d / "o").string(), false, 1, true});
  std::string latest;
  std::ifstream(d / "o" / "checkpoints" / "latest") >> latest;
  const fs::path ck = d / "o" / "checkpoints" / latest / "model.json";
  ASSERT_TRUE(fs::exists(ck));
  auto error_of = [&]() -> std::pair<std::string, std::string> {
    try {
      train({cfg, (d / "o").string(), true, 1, true});
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
      return {fs::path(e.file()).filename().string(), e.field()};
    }
    return {"<no error>", ""};
  };
  auto slurp = [](const fs::path& p) { std::ifstream f(p); return std::string(std::istreambuf_iterator<char>(f), {}); };
  const std::string log = slurp(d / "o" / "log.csv"), side = slurp(ck);
  std::ofstream(d / "o" / "log.csv") << log << "garbage,1,2\n";
  EXPECT_EQ(error_of(), (std::pair<std::string, std::string>{"log.csv", "line 5"}));
  std::ofstream(d / "o" / "log.csv") << log;
  for (const char* bad : {"\"x\"", "1e12", "-5", "2.5"}) {
    nlohmann::json j = nlohmann::json::parse(side);
    j["provenance"]["iteration"] = nlohmann::json::parse(bad);
    std::ofstream(ck) << j.dump();
    EXPECT_EQ(error_of(), (std::pair<std::string, std::string>{"model.json", "provenance.iteration"})) << bad;
  }
  std::ofstream(ck) << side;
  EXPECT_EQ(error_of().first, "<no error>");  // intact again: resumes and finishes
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
  // Imitation: an expert is needed, bc only in PPO stages, the expert must exist.
  const std::string im = "stages: [{iterations: 1, imitation: {beta: 1}, scenes: [{family: free, agents: 2}]}]\n";
  EXPECT_EQ(field_of(im), "stages[0]");
  EXPECT_EQ(field_of("expert: {policy: nh-orca}\nstages: [{iterations: 1, imitation: {beta: 1}, bc: 0.1, "
                     "scenes: [{family: free, agents: 2}]}]\n"),
            "stages[0].bc");
  EXPECT_EQ(field_of("expert: {policy: nh-orca}\nstages: [{iterations: 1, imitation: {beta: 1.5}, "
                     "scenes: [{family: free, agents: 2}]}]\n"),
            "stages[0].imitation.beta");
  EXPECT_EQ(field_of("expert: {params: {roadmap: true}}\n" + im), "expert.policy");
  EXPECT_EQ(field_of("stages: [{iterations: 1, emphasis: 4, scenes: [{family: free, agents: 2}]}]\n"),
            "stages[0].emphasis");  // nothing to weigh without an imitation loss
  EXPECT_EQ(field_of("expert: {policy: nh-orca}\nstages: [{iterations: 1, bc: 0.1, emphasis: -1, "
                     "scenes: [{family: free, agents: 2}]}]\n"),
            "stages[0].emphasis");
  // The guard's own labels: a PPO stage's bc, no imitation, a fraction below 0.5.
  EXPECT_EQ(field_of("stages: [{iterations: 1, self_guard: 0.25, scenes: [{family: free, agents: 2}]}]\n"),
            "stages[0].self_guard");
  EXPECT_EQ(field_of("expert: {policy: nh-orca}\nstages: [{iterations: 1, imitation: {beta: 1}, self_guard: 0.25, "
                     "scenes: [{family: free, agents: 2}]}]\n"),
            "stages[0].self_guard");
  EXPECT_EQ(field_of("stages: [{iterations: 1, bc: 0.1, self_guard: 0.5, scenes: [{family: free, agents: 2}]}]\n"),
            "stages[0].self_guard");
  EXPECT_EQ(field_of("reward: {proximity_distance: 0}\n" + st), "reward.proximity_distance");
  EXPECT_EQ(field_of("guide: {clearance: -1}\n" + st), "guide.clearance");
  EXPECT_EQ(field_of("guide: {kind: potential}\n" + st), "guide.kind");
  EXPECT_EQ(field_of("guide: roadmap\n" + st), "guide");
  EXPECT_EQ(field_of("stages: [{iterations: 1, approach: diagonal, scenes: [{family: free, agents: 2}]}]\n"),
            "stages[0].approach");
  // The reward path's margin: only for a path the trainer draws itself.
  EXPECT_EQ(field_of("stages: [{iterations: 1, approach_clearance: 0.1, scenes: [{family: free, agents: 2}]}]\n"),
            "stages[0].approach_clearance");
  EXPECT_EQ(field_of("guide: {}\nstages: [{iterations: 1, approach: path, approach_clearance: 0.1, "
                     "scenes: [{family: free, agents: 2}]}]\n"),
            "stages[0].approach_clearance");
  EXPECT_EQ(field_of("stages: [{iterations: 1, approach: path, approach_clearance: -1, "
                     "scenes: [{family: free, agents: 2}]}]\n"),
            "stages[0].approach_clearance");
  EXPECT_EQ(field_of("reward: {approach: diagonal}\nguide: {}\n" + st), "reward.approach");
  EXPECT_EQ(field_of("stages: [{iterations: 1, critic_only: yes, scenes: [{family: free, agents: 2}]}]\n"),
            "stages[0].critic_only");
  EXPECT_EQ(field_of("expert: {policy: nh-orca}\nstages: [{iterations: 1, critic_only: true, bc: 0.5, "
                     "scenes: [{family: free, agents: 2}]}]\n"),
            "stages[0].critic_only");
  EXPECT_EQ(field_of("seed: 1\n---\n" + st), "");  // two documents: the file, not a field
  // Stage iterations that add past the counter (INT_MAX wrapped).
  std::string many = "stages:\n";
  for (int k = 0; k < 11; ++k) many += "  - {iterations: 10000000, scenes: [{family: free, agents: 2}]}\n";
  EXPECT_EQ(field_of(many), "stages[10].iterations");
  fs::remove_all(d);
}

// The expert is looked up in the registry before training starts.
TEST(Training, UnknownExpertIsRefusedBeforeTraining) {
  const fs::path d = temp_dir("expert");
  Registries reg;
  baselines::register_baselines(reg);
  auto field_of = [&](const std::string& expert, const std::string& stage = "imitation: {beta: 1}, ") {
    const std::string p = (d / "c.yaml").string();
    std::ofstream(p) << "expert: " << expert << "\nstages: [{iterations: 1, " << stage
                     << "scenes: [{family: free, agents: 2}]}]\n";
    try {
      TrainOptions o{p, (d / "out").string(), false, 1, true};
      o.registries = &reg;
      train(o);
    } catch (const Error& e) {
      return e.file() + "|" + e.field();
    }
    return std::string("<no error>");
  };
  const std::string p = (d / "c.yaml").string();
  EXPECT_EQ(field_of("{policy: warp}"), p + "|expert");
  EXPECT_EQ(field_of("{policy: nh-orca, params: {roadmap: sometimes}}"), p + "|expert.params.roadmap");
  EXPECT_EQ(field_of("{policy: warp}", ""), p + "|expert");  // named, though no stage uses it
  EXPECT_FALSE(fs::exists(d / "out" / "model.pt"));
  fs::remove_all(d);
}

// The proximity term, by hand: a frame whose nearest return is 0.1 of a 4 m
// range (0.4 m from the centre) leaves 0.28 m to a 0.12 m robot.
TEST(Training, ProximityTermByHand) {
  const std::vector<float> frame = {0.9f, 0.1f, 0.5f, 1.0f};
  const double clear = 0.1f * 4.0 - 0.12;
  EXPECT_NEAR(proximity_term(frame, 4.0, 0.12, -0.5, 0.56), -0.5 * (1.0 - clear / 0.56), 1e-12);
  EXPECT_EQ(proximity_term(frame, 4.0, 0.12, -0.5, 0.2), 0.0);  // clearance beyond the distance
  EXPECT_EQ(proximity_term(frame, 4.0, 0.12, 0.0, 0.56), 0.0);  // off
  const std::vector<float> touching = {0.03f, 1.0f};            // 0.12 m: the surface touches
  EXPECT_NEAR(proximity_term(touching, 4.0, 0.12, -0.5, 0.2), -0.5, 1e-6);
}

namespace {
constexpr int IMITATION_ITERATIONS = 12;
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

// Imitation (DAgger) of nh-orca teaches local-drl to drive one robot to its
// goal: success from about 0 to >= 0.9 on 20 unseen scenes, with far fewer
// samples than PPO needs (learn_one_robot.yaml). A resumed imitation run
// equals an uninterrupted one.
TEST(TrainingStatistical, ImitationLearnsTheExpert) {
  const fs::path d = temp_dir("imitate");
  Registries reg;
  baselines::register_baselines(reg);
  auto cfg = [&](const std::string& name, int iterations) {
    const std::string p = (d / name).string();
    std::ofstream(p) << "network: local-drl\nseed: 5\nthreads: 1\ncheckpoint_every: 2\nenvs: 4\nhorizon: 128\n"
                        "laser: {beams: 64, frames: 3, range: 4.0}\n"
                        "ppo: {lr: 1.0e-3, epochs: 8, minibatch: 128, init_log_std: -1.0}\n"
                        "expert: {policy: nh-orca}\n"
                        "stages:\n  - {name: im, iterations: "
                     << iterations << ", imitation: {beta: 1.0, beta_end: 0.5, anneal: 8}, scenes: [{family: free, agents: 1}]}\n";
    return p;
  };
  auto run = [&](const std::string& config, const std::string& out, bool resume) {
    TrainOptions o{config, (d / out).string(), resume, 1, true};
    o.registries = &reg;
    train(o);
  };
  run(cfg("one.yaml", 1), "before", false);
  const double before = success_on_free_one((d / "before" / "model.pt").string(), 20);
  run(cfg("full.yaml", IMITATION_ITERATIONS), "after", false);
  const double after = success_on_free_one((d / "after" / "model.pt").string(), 20);
  std::printf("imitation: success before %.2f, after %.2f\n", before, after);
  EXPECT_LE(before, 0.2);
  EXPECT_GE(after, 0.9);
  // Resume: stop at iteration 4, continue to the end.
  run(cfg("part.yaml", 4), "resumed", false);
  run(cfg("full.yaml", IMITATION_ITERATIONS), "resumed", true);
  LoadedWeights wa = load_weights((d / "after" / "model.pt").string());
  LoadedWeights wb = load_weights((d / "resumed" / "model.pt").string());
  auto pa = wa.net->named_parameters(), pb = wb.net->named_parameters();
  for (const auto& p : pa) EXPECT_TRUE(torch::equal(p.value(), pb[p.key()])) << p.key();
  EXPECT_EQ(wa.meta.norm.mean, wb.meta.norm.mean);
  fs::remove_all(d);
}

// The emphasis reaches the imitation loss: the same run with it on ends
// with other weights, and it is as deterministic as without.
TEST(Training, EmphasisWeighsTheImitationLoss) {
  const fs::path d = temp_dir("emphasis");
  Registries reg;
  baselines::register_baselines(reg);
  auto run = [&](const std::string& name, double emphasis) {
    const std::string p = (d / (name + ".yaml")).string();
    std::ofstream(p) << "network: local-drl\nseed: 5\nthreads: 1\ncheckpoint_every: 2\nenvs: 2\nhorizon: 32\n"
                        "laser: {beams: 64, frames: 3, range: 4.0}\n"
                        "ppo: {lr: 1.0e-3, epochs: 2, minibatch: 32}\n"
                        "expert: {policy: nh-orca}\n"
                        "stages:\n  - {name: im, iterations: 2, imitation: {beta: 0.5}, emphasis: "
                     << emphasis << ", scenes: [{family: free, agents: 2}]}\n";
    TrainOptions o{p, (d / name).string(), false, 1, true};
    o.registries = &reg;
    train(o);
    return load_weights((d / name / "model.pt").string());
  };
  LoadedWeights plain = run("plain", 0.0), weighed = run("weighed", 4.0), again = run("again", 4.0);
  bool differs = false;
  auto pp = plain.net->named_parameters(), pw = weighed.net->named_parameters(), pa = again.net->named_parameters();
  for (const auto& p : pw) {
    differs = differs || !torch::equal(p.value(), pp[p.key()]);
    EXPECT_TRUE(torch::equal(p.value(), pa[p.key()])) << p.key();
  }
  EXPECT_TRUE(differs);
  fs::remove_all(d);
}

// The guard's own labels need no expert and reach the actor's mean: one
// update from the same weights gives other mean weights with the bc term
// than without (where the guard never brakes, the labels are the means and
// the term has no gradient). Two runs are bit-identical. That the log-std is
// held is Networks.ImitationLossByHand.
TEST(Training, SelfGuardLabelsFitTheMeanOnly) {
  const fs::path d = temp_dir("selfguard");
  const std::string base = "network: local-drl\nseed: 7\nthreads: 1\nenvs: 1\nhorizon: 48\n"
                           "laser: {beams: 64, frames: 3, range: 4.0}\n"
                           "ppo: {epochs: 1, minibatch: 100000, lr: 1.0e-3}\n";
  // Six robots swapping places on a small circle meet in the middle, where
  // the guard brakes.
  const std::string scenes = "scenes: [{family: swap, agents: 6}]";
  std::ofstream(d / "plain.yaml") << base << "stages: [{iterations: 1, " << scenes << "}]\n";
  std::ofstream(d / "guarded.yaml") << base << "stages: [{iterations: 1, bc: 5, self_guard: 0.25, " << scenes
                                    << "}]\n";
  for (const char* n : {"plain", "guarded"})
    train({(d / (std::string(n) + ".yaml")).string(), (d / n).string(), false, 1, true});
  train({(d / "guarded.yaml").string(), (d / "again").string(), false, 1, true});
  LoadedWeights a = load_weights((d / "plain" / "model.pt").string()),
                b = load_weights((d / "guarded" / "model.pt").string()),
                c = load_weights((d / "again" / "model.pt").string());
  auto pa = a.net->named_parameters(), pb = b.net->named_parameters(), pc = c.net->named_parameters();
  int mean_moved = 0;
  for (const auto& p : pa) {
    EXPECT_TRUE(torch::equal(pb[p.key()], pc[p.key()])) << p.key();
    if (p.key() != "log_std" && p.key().rfind("critic_", 0) != 0) mean_moved += !torch::equal(p.value(), pb[p.key()]);
  }
  EXPECT_GT(mean_moved, 0);
  // The run's log says the bc term was there: a finite loss on every row.
  std::ifstream log(d / "guarded" / "log.csv");
  std::string header, row;
  std::getline(log, header);
  std::getline(log, row);
  EXPECT_EQ(row.find("nan"), std::string::npos) << row;
  fs::remove_all(d);
}

// A critic-only stage leaves every actor parameter (log-std included) as it
// was, bit for bit, and changes the critic; a PPO stage after it moves the
// actor again.
TEST(Training, CriticOnlyStageHoldsTheActor) {
  const fs::path d = temp_dir("critic");
  const std::string base = "network: local-drl\nseed: 5\nthreads: 1\nenvs: 1\nhorizon: 24\n"
                           "laser: {beams: 64, frames: 3}\nppo: {epochs: 2, minibatch: 16, lr: 1.0e-3}\n";
  std::ofstream(d / "a.yaml") << base << "stages: [{iterations: 1, scenes: [{family: free, agents: 3}]}]\n";
  train({(d / "a.yaml").string(), (d / "a").string(), false, 1, true});
  const std::string init = (d / "a" / "model.pt").string();
  const std::string critic = "  - {iterations: 2, critic_only: true, scenes: [{family: passage, agents: 2}]}\n";
  std::ofstream(d / "c.yaml") << base << "init: " << init << "\nguide: {}\nreward: {approach: path}\nstages:\n"
                              << critic;
  std::ofstream(d / "b.yaml") << base << "init: " << init << "\nguide: {}\nreward: {approach: path}\nstages:\n"
                              << critic << "  - {iterations: 1, scenes: [{family: passage, agents: 2}]}\n";
  train({(d / "c.yaml").string(), (d / "c").string(), false, 1, true});
  train({(d / "b.yaml").string(), (d / "b").string(), false, 1, true});
  LoadedWeights a = load_weights(init), c = load_weights((d / "c" / "model.pt").string()),
                b = load_weights((d / "b" / "model.pt").string());
  auto pa = a.net->named_parameters(), pc = c.net->named_parameters(), pb = b.net->named_parameters();
  int actor = 0, critic_moved = 0, actor_moved_after = 0;
  for (const auto& p : pa) {
    if (p.key().rfind("critic_", 0) == 0) {
      critic_moved += !torch::equal(p.value(), pc[p.key()]);
    } else {
      ++actor;
      EXPECT_TRUE(torch::equal(p.value(), pc[p.key()])) << p.key();
      actor_moved_after += !torch::equal(p.value(), pb[p.key()]);
    }
  }
  EXPECT_GT(actor, 4);  // scan branch, FC layers, output, log-std
  EXPECT_GT(critic_moved, 0);
  EXPECT_GT(actor_moved_after, 0);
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

// A run that does not resume is refused in a directory that holds another
// run, before anything is written there; the other run's files are as
// they were.
TEST(Training, FreshRunRefusesAnotherRunsDirectory) {
  const fs::path d = temp_dir("fresh");
  const std::string cfg = write_config(d, "c.yaml", 3, 1);
  train({cfg, (d / "o").string(), false, 1, true});
  auto list = [&] {
    std::vector<std::string> v;
    for (const auto& e : fs::recursive_directory_iterator(d / "o")) v.push_back(e.path().string());
    std::sort(v.begin(), v.end());
    return v;
  };
  const auto before = list();
  try {
    train({cfg, (d / "o").string(), false, 1, true});
    FAIL() << "a second fresh run was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.field(), "--out");
    EXPECT_NE(e.message().find("holds another training run"), std::string::npos) << e.what();
  }
  EXPECT_EQ(list(), before);
  fs::remove_all(d);
}

// Pruning never removes a checkpoint newer than the one just written (an
// older run's, left in the directory by hand), nor the one just written;
// of the older ones the newest stays.
TEST(Training, CommitCheckpointPrunesOnlyOlderOnes) {
  const fs::path d = temp_dir("prune");
  for (const char* n : {"ckpt-0000100", "ckpt-0000200", "ckpt-0000001", "ckpt-0000002", "ckpt-0000004"})
    fs::create_directories(d / n);
  mnav::policies::detail::commit_checkpoint(d, "ckpt-0000004");
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(d))
    if (e.is_directory()) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"ckpt-0000002", "ckpt-0000004", "ckpt-0000100", "ckpt-0000200"}));
  std::string latest;
  std::ifstream(d / "latest") >> latest;
  EXPECT_EQ(latest, "ckpt-0000004");
  fs::remove_all(d);
}

// Resume refuses any change to what the finished iterations depended on,
// naming the field; lengthening the last stage, or changing stages still
// to come, is allowed and continues exactly.
TEST(Training, ResumeRefusesAChangedConfiguration) {
  const fs::path d = temp_dir("changed");
  const std::string first = write_config(d, "first.yaml", 3, 3);  // stops in stage b after 1 of its iterations
  train({first, (d / "o").string(), false, 1, true});
  const fs::path keep = d / "keep";
  fs::copy(d / "o", keep, fs::copy_options::recursive);
  auto slurp = [](const std::string& p) { std::ifstream f(p); return std::string(std::istreambuf_iterator<char>(f), {}); };
  const std::string full = slurp(write_config(d, "full.yaml", 5, 10));
  auto field_of = [&](const std::string& from, const std::string& to) -> std::string {
    std::string text = full;
    if (!from.empty()) {
      const auto at = text.find(from);
      EXPECT_NE(at, std::string::npos) << from;
      text.replace(at, from.size(), to);
    }
    std::ofstream(d / "edit.yaml") << text;
    fs::remove_all(d / "o");
    fs::copy(keep, d / "o", fs::copy_options::recursive);
    try {
      train({(d / "edit.yaml").string(), (d / "o").string(), true, 1, true});
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
      return e.field();
    }
    return "";
  };
  EXPECT_EQ(field_of("seed: 11", "seed: 12"), "seed");
  EXPECT_EQ(field_of("horizon: 24", "horizon: 25"), "horizon");
  EXPECT_EQ(field_of("minibatch: 32", "minibatch: 33"), "ppo.minibatch");
  EXPECT_EQ(field_of("{name: a, iterations: 2,", "{name: a, iterations: 1,"), "stages[0].iterations");
  EXPECT_EQ(field_of("scenes: [{family: passage, agents: 2}]", "scenes: [{family: passage, agents: 3}]"),
            "stages[1].scenes[0].agents");
  EXPECT_EQ(field_of("stages:", "reward: {proximity: -0.1}\nstages:"), "reward.proximity");
  EXPECT_EQ(field_of("{name: b, iterations: ", "{name: b, approach: path, iterations: "), "stages[1].approach");
  // Allowed: the recipe lengthened (5 iterations instead of 3), and the checkpoint interval.
  EXPECT_EQ(field_of("", ""), "");
  fs::remove_all(d);
}
