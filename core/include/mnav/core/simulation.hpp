// The episode runner: a Scene, its policy groups, and the three-phase step.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mnav/core/export.hpp"
#include "mnav/core/registry.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/scene.hpp"

namespace mnav {

/// The most agent-samples (recorded steps x agents) a recording run may
/// need: 1000 agents for 2000 s at dt = 0.1 s. Larger recordings are
/// refused before the run.
inline constexpr double kMaxRecordedSamples = 2e7;

struct RunOptions {
  std::size_t threads = 1;  ///< workers for the act phase; results do not depend on it
  /// Replaces every agent's policy (the scenario's and per-agent ones).
  std::optional<std::string> policy{};
  /// Merged into the scenario-level policy's parameters (or the --policy one).
  std::map<std::string, std::string> params{};
  std::optional<std::uint64_t> seed{};  ///< replaces the scenario's seed
  bool record = false;                ///< keep every step's state (trajectories.csv); see kMaxRecordedSamples
};

/// Every agent's state after every step, step-major: sample (k, i) is
/// agent i after step k (k = 0 is the initial state).
struct Trajectory {
  std::size_t agents = 0;
  std::vector<double> t;                     // (nsample)
  std::vector<float> x, y, theta, v, w;      // (nsample x nagent)
  std::vector<AgentStatus> status;           // (nsample x nagent)
  std::size_t samples() const { return t.size(); }
};

class MNAV_CORE_API Simulation {
 public:
  /// Builds the scene and one policy instance per group of agents sharing a
  /// policy type and parameters. Throws mnav::Error for unknown policies or
  /// bad parameters, naming the scenario file and field.
  Simulation(const Scenario& scenario, const Registries& registries, const RunOptions& options = {});
  ~Simulation();

  /// sense -> act -> integrate; no-op once every agent has terminated.
  /// A policy that throws (anything, from any thread of the act phase) ends
  /// the run with mnav::Error naming the policy and the step.
  StepReport step();
  /// Steps until every agent has arrived, collided or got stuck.
  void run();

  const Scene& scene() const;
  const Trajectory& trajectory() const;
  std::uint64_t seed() const;
  /// "orca" or "orca+straight" when groups differ.
  std::string policy_label() const;

  /// What the run absorbed without failing, one line each: a policy that
  /// gave an agent a non-finite command (NaN or infinite; the agent then
  /// gets 0 for that component) is named once, with the agent and the time.
  const std::vector<std::string>& warnings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mnav
