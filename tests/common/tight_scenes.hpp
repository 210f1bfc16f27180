// The tight-space test scenes (scenarios/tight/*.yaml, never used for
// training) and a runner that measures a policy on them over seeds, for
// statistical tests of any policy:
//
//   Registries reg;  baselines::register_baselines(reg);  // + policies::register_policies
//   for (const auto& r : mnav::tight::run_tight_scenes(reg, "nh-orca", {}, 5))
//     EXPECT_EQ(r.collided, 0) << r.scene;
//
// Header-only; needs MNAV_SOURCE_DIR (mnav_add_test defines it).
#pragma once

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "mnav/core/error.hpp"
#include "mnav/core/registry.hpp"
#include "mnav/core/rng.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/simulation.hpp"

namespace mnav::tight {

/// scenarios/tight/*.yaml of the source tree, sorted by name.
inline std::vector<std::string> tight_scene_files() {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(fs::path(MNAV_SOURCE_DIR) / "scenarios" / "tight"))
    if (e.is_regular_file() && e.path().extension() == ".yaml") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

/// The scene with every start moved by up to `jitter` m per axis and every
/// heading turned by up to 10 * `jitter` rad, drawn from `seed`; redrawn
/// until the scene is still valid (starts disjoint and clear of obstacles).
/// jitter 0 returns the scene unchanged.
inline Scenario jittered(const Scenario& s, std::uint64_t seed, double jitter) {
  if (jitter <= 0.0) return s;
  Rng rng(seed, 0x7167);
  for (int tries = 0; tries < 1000; ++tries) {
    Scenario j = s;
    for (auto& a : j.agents) {
      a.start.x += rng.uniform(-jitter, jitter);
      a.start.y += rng.uniform(-jitter, jitter);
      a.theta = wrap_angle(a.theta + rng.uniform(-10 * jitter, 10 * jitter));
    }
    try {
      validate_scenario(j);
      return j;
    } catch (const Error&) {
    }
  }
  throw Error(s.source, "agents", "no valid jitter found");
}

/// One policy on one scene over seeds.
struct SceneRates {
  std::string scene;  ///< file name, e.g. "door.yaml"
  int episodes = 0;
  int agents = 0;     ///< summed over episodes
  int arrived = 0, collided = 0, stuck = 0;
  double success() const { return agents ? static_cast<double>(arrived) / agents : 0.0; }
  double collision() const { return agents ? static_cast<double>(collided) / agents : 0.0; }
  double stuck_rate() const { return agents ? static_cast<double>(stuck) / agents : 0.0; }
  /// Episodes in which at least one agent collided.
  int episodes_with_collision = 0;
};

/// Runs `policy` with `params` (as --policy / --param would: every agent
/// gets the policy) on every tight scene for seeds first_seed ..
/// first_seed + seeds - 1. The seed is the episode seed (a stochastic
/// policy's randomness) and, when jitter > 0, also draws the start
/// perturbation (see jittered), so deterministic policies see different
/// episodes too. Throws mnav::Error for an unknown policy or bad parameters.
inline std::vector<SceneRates> run_tight_scenes(const Registries& reg, const std::string& policy,
                                                const std::map<std::string, std::string>& params,
                                                int seeds, std::uint64_t first_seed = 0, double jitter = 0.0,
                                                std::size_t threads = 1) {
  std::vector<SceneRates> out;
  for (const auto& file : tight_scene_files()) {
    const Scenario base = load_scenario(file);
    SceneRates r;
    r.scene = std::filesystem::path(file).filename().string();
    for (int k = 0; k < seeds; ++k) {
      const std::uint64_t seed = first_seed + static_cast<std::uint64_t>(k);
      RunOptions opt;
      opt.policy = policy;
      opt.params = params;
      opt.seed = seed;
      opt.threads = threads;
      Simulation sim(jittered(base, seed, jitter), reg, opt);
      sim.run();
      int hit = 0;
      for (std::size_t i = 0; i < sim.scene().num_agents(); ++i) {
        const AgentStatus st = sim.scene().status(static_cast<AgentId>(i));
        ++r.agents;
        r.arrived += st == AgentStatus::Arrived;
        hit += st == AgentStatus::Collided;
        r.stuck += st == AgentStatus::Stuck;
      }
      r.collided += hit;
      r.episodes_with_collision += hit > 0;
      ++r.episodes;
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace mnav::tight
