// Episodes of the learned policies run concurrently, the way `mnav bench`
// runs them (one episode per thread, each with its own policy instances),
// give bit for bit the states of the same episodes run one after another.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "mnav/baselines/baselines.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/policies/policies.hpp"

using namespace mnav;
using namespace mnav::policies;

namespace {

struct Episode {
  std::string policy;
  std::uint64_t seed;
};

// The scene's state hash after every step.
std::vector<std::uint64_t> run_episode(const Registries& reg, const Scenario& s, const Episode& e) {
  RunOptions opt;
  opt.policy = e.policy;
  opt.seed = e.seed;
  Simulation sim(s, reg, opt);
  std::vector<std::uint64_t> h{sim.scene().state_hash()};
  for (bool active = true; active;) {
    active = sim.step().active > 0;
    h.push_back(sim.scene().state_hash());
  }
  return h;
}

}  // namespace

// Before the networks kept their BLAS calls apart, this failed in about
// one process in two (round 0, where two deepmnavigate episodes run in
// lockstep): Debian's OpenBLAS (openblas-serial 0.3.21), which libtorch's
// dense layers call, is not safe to call from two threads at once. With the
// reference BLAS (LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/blas) it never
// failed. Now the forwards overlap, and only the BLAS calls take turns
// (blas_lock, network.hpp). More rounds: MNAV_CONCURRENCY_REPEATS=N. The
// concurrent rounds come first, in fresh threads, before this process has
// run any network.
TEST(Concurrency, LearnedEpisodesOnTwoThreadsMatchSerialRuns) {
  for (const char* net : {"deepmnavigate", "local-drl"})
    ASSERT_FALSE(default_weights(net).empty()) << "no shipped " << net << " model";
  Registries reg;
  baselines::register_baselines(reg);
  register_policies(reg);
  // mnav bench --policies orca,deepmnavigate,local-drl --families circle --agents 8 --seeds 2
  std::vector<Episode> jobs;
  for (const char* p : {"orca", "deepmnavigate", "local-drl"})
    for (std::uint64_t seed : {0, 1}) jobs.push_back({p, seed});
  std::vector<Scenario> scenes;
  for (const auto& j : jobs) scenes.push_back(generate_scenario("circle", 8, j.seed));

  const char* env = std::getenv("MNAV_CONCURRENCY_REPEATS");
  const int repeats = env ? std::atoi(env) : 4;
  std::vector<std::vector<std::vector<std::uint64_t>>> rounds;
  for (int r = 0; r < repeats; ++r) {
    std::vector<std::vector<std::uint64_t>> got(jobs.size());
    // Two workers over the jobs, interleaved as in mnav bench; each round
    // starts with a different job so that every pair meets.
    auto worker = [&](std::size_t w) {
      for (std::size_t k = w; k < jobs.size(); k += 2) {
        const std::size_t j = (k + static_cast<std::size_t>(r)) % jobs.size();
        got[j] = run_episode(reg, scenes[j], jobs[j]);
      }
    };
    std::thread t0(worker, 0), t1(worker, 1);
    t0.join();
    t1.join();
    rounds.push_back(got);
  }
  std::vector<std::vector<std::uint64_t>> serial;
  for (std::size_t k = 0; k < jobs.size(); ++k) serial.push_back(run_episode(reg, scenes[k], jobs[k]));

  int differing = 0;
  for (int r = 0; r < repeats; ++r) {
    const auto& got = rounds[static_cast<std::size_t>(r)];
    bool any = false;
    for (std::size_t k = 0; k < jobs.size(); ++k) {
      std::size_t step = 0;
      while (step < serial[k].size() && step < got[k].size() && serial[k][step] == got[k][step]) ++step;
      const bool same = step == serial[k].size() && step == got[k].size();
      EXPECT_TRUE(same) << "round " << r << ": " << jobs[k].policy << " seed " << jobs[k].seed
                        << " departs from the serial run after step " << step << " of " << serial[k].size();
      any = any || !same;
    }
    differing += any;
  }
  std::printf("concurrent rounds differing from the serial run: %d of %d\n", differing, repeats);
}

// One group of more robots than one chunk of the batched forward (64):
// the chunks run on the simulation's threads, and every step's state is
// the same at 1, 2 and 3 threads, actions sampled (the default) or not,
// with the run-time additions or without (the rows and the laser frames
// the additions keep are filled on the threads too).
TEST(Concurrency, LearnedChunksOnSeveralThreadsMatchOneThread) {
  Registries reg;
  baselines::register_baselines(reg);
  register_policies(reg);
  const Scenario sc = generate_scenario("circle", 150, 3);
  for (const std::string variant : {"deepmnavigate", "local-drl", "deepmnavigate:mean", "local-drl:alone"}) {
    const std::string policy = variant.substr(0, variant.find(':'));
    std::vector<std::uint64_t> first;
    for (std::size_t threads : {1, 2, 3}) {
      RunOptions opt;
      opt.policy = policy;
      if (variant == policy + ":mean") opt.params["stochastic"] = "false";
      if (variant == policy + ":alone") opt.params["assist"] = "none";  // no laser frames kept
      opt.seed = 7;
      opt.threads = threads;
      Simulation sim(sc, reg, opt);
      std::vector<std::uint64_t> h;
      for (int k = 0; k < 30; ++k) {
        sim.step();
        h.push_back(sim.scene().state_hash());
      }
      if (threads == 1) first = h;
      for (std::size_t k = 0; k < h.size(); ++k)
        ASSERT_EQ(h[k], first[k]) << variant << " at " << threads << " threads departs at step " << k + 1;
    }
  }
}

// The live simulation with the learned policies: agents added,
// moved, re-goaled and removed mid-run (a larger added disc makes the
// guide rebuild its roadmap). Nothing collides (the guard), and the run is
// deterministic at 1 and 2 threads.
TEST(Live, LearnedPoliciesFollowScriptedChanges) {
  ASSERT_FALSE(default_weights("deepmnavigate").empty()) << "no shipped deepmnavigate model";
  Registries reg;
  baselines::register_baselines(reg);
  register_policies(reg);
  for (const char* policy : {"local-drl", "deepmnavigate"}) {
    std::uint64_t hashes[2];
    for (int t = 0; t < 2; ++t) {
      Scenario sc = generate_scenario("room", 5, 1);
      RunOptions opt;
      opt.policy = policy;
      opt.threads = static_cast<std::size_t>(t + 1);
      Simulation sim(sc, reg, opt);
      AgentParams big = sc.robot;
      big.radius = 0.2;  // a larger disc: the guide's roadmap is rebuilt for it
      for (int k = 0; k < 400 && !sim.scene().done(); ++k) {
        if (k == 20) sim.set_goal(0, sc.agents[1].start);
        if (k == 30) sim.remove_agent(4);
        if (k == 40) sim.add_agent({sc.agents[4].start, 0.0, sc.agents[0].start, big, {}});
        if (k == 50) sim.set_pose(2, sc.agents[2].start, 1.0);
        sim.step();
      }
      hashes[t] = sim.scene().state_hash();
      for (AgentId i = 0; i < sim.scene().num_agents(); ++i)
        EXPECT_NE(sim.scene().status(i), AgentStatus::Collided) << policy << " agent " << i;
    }
    EXPECT_EQ(hashes[0], hashes[1]) << policy;
  }
}
