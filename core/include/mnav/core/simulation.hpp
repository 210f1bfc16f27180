// The episode runner: a Scene, its policy groups, and the three-phase step.
#pragma once

#include <cstdint>
#include <functional>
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
/// The same for a recording streamed to a file (RunOptions::trajectory_file),
/// whose bound is the disk: about 110 GB of trajectories.csv.
inline constexpr double kMaxStreamedSamples = 2e9;
/// A streamed recording keeps at most this many agent-samples in memory,
/// every Trajectory::stride-th recorded sample, for the pictures.
inline constexpr double kKeptStreamedSamples = 4e6;

struct RunOptions {
  std::size_t threads = 1;  ///< workers for the act phase; results do not depend on it
  /// Replaces every agent's policy (the scenario's and per-agent ones).
  std::optional<std::string> policy{};
  /// Merged into the scenario-level policy's parameters (or the --policy one).
  std::map<std::string, std::string> params{};
  std::optional<std::uint64_t> seed{};  ///< replaces the scenario's seed
  bool record = false;                ///< keep every step's state (trajectories.csv); see kMaxRecordedSamples
  /// With record: every recorded sample is appended to this file as
  /// trajectories.csv rows while the run goes (trajectory_csv's format,
  /// byte for byte), and trajectory() keeps a thinned copy of at most
  /// kKeptStreamedSamples agent-samples, so memory stays flat however long
  /// the run. Finish with close_trajectory(). Empty: all in memory.
  std::string trajectory_file{};
  /// A streamed recording's budget of agent-samples kept in memory.
  double trajectory_kept = kKeptStreamedSamples;
  /// Seconds a policy's act() may take in one step (0: no limit). A policy
  /// that has not returned by then cannot be stopped safely from outside,
  /// so the process ends: one line on stderr naming the policy and the
  /// step, the registered temporaries removed (cleanup::run_now), exit
  /// status 2. For runs whose plugins are not trusted to return.
  double step_timeout = 0.0;
};

/// Every agent's state after every step, step-major: sample (k, i) is
/// agent i after step k (k = 0 is the initial state).
struct Trajectory {
  std::size_t agents = 0;
  std::vector<double> t;                     // (nsample)
  std::vector<float> x, y, theta, v, w;      // (nsample x nagent)
  std::vector<AgentStatus> status;           // (nsample x nagent)
  /// Kept sample k is recorded sample k * stride (1 unless a streamed
  /// recording was thinned).
  std::size_t stride = 1;
  std::size_t samples() const { return t.size(); }
};

/// Where one policy group's results come from (Simulation::provenance).
struct PolicyProvenance {
  std::string type;                                       ///< the registry name
  std::map<std::string, std::string> given;              ///< the parameters as written
  std::vector<std::pair<std::string, std::string>> resolved;  ///< every parameter, defaults filled in
  std::string plugin;         ///< the module it came from ("built-in": linked into this program)
  std::string plugin_id;      ///< the module's identity (module_identity), "" for built-in
  std::vector<std::pair<std::string, std::string>> extra;  ///< Policy::provenance (weights and their hash)
  std::size_t agents = 0;     ///< agents in the group at the start
  /// "type:key=value:..." with the parameters as written: what --policy takes.
  std::string spec() const;
};

/// An agent stopped being active in a step (Simulation::on_event).
struct AgentEvent {
  AgentStatus status;  ///< Arrived, Collided or Stuck
  AgentId agent;
  double time;  ///< s, the scene's clock after the step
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
  /// A streamed recording (RunOptions::trajectory_file): flushes and closes
  /// the file; throws mnav::Error naming it if any write failed (a full
  /// disk). Later samples are no longer written. No-op otherwise.
  void close_trajectory();
  std::uint64_t seed() const;
  /// Wall-clock seconds spent in step() so far: the episode loop alone,
  /// after construction (policy and weights loading). A measurement, so the
  /// one output that differs between identical runs.
  double wall_seconds() const;
  /// "orca" or "orca+straight" when groups differ.
  std::string policy_label() const;
  /// Every policy group's provenance, in group order.
  std::vector<PolicyProvenance> provenance() const;

  // ---- the live simulation: changes between steps -------------
  // Each is checked first (mnav::Error naming the agent and field, nothing
  // changed; a removed agent can no longer be changed), applied to the scene, then told to the policy of the agent
  // (Policy::on_change) before the next step. A scripted sequence of
  // changes gives bit-identical runs at any thread count, like the run
  // itself. The Registries given to the constructor must outlive these
  // calls (add_agent and set_policy build policies from them).

  /// A new goal; an arrived agent is active again (waypoint chains).
  void set_goal(AgentId i, Vec2 goal);
  /// Teleports the agent; the disc may not meet an obstacle or another disc.
  void set_pose(AgentId i, Vec2 position, double theta);
  /// The agent's current (v, w), within its limits.
  void set_velocity(AgentId i, double v, double w);
  /// New radius and limits (the disc must fit where it is).
  void set_params(AgentId i, const AgentParams& params);
  /// Adds an agent (its own policy, or the run's); returns its id. Not
  /// while recording (a recorded trajectory has a fixed set of agents).
  AgentId add_agent(const AgentSpec& agent);
  /// Takes the agent out (Scene::remove_agent): its id stays, with status Removed.
  void remove_agent(AgentId i);
  /// Moves the agent to another policy (a new group when no group runs it
  /// with these parameters; the group is reset with its agents).
  void set_policy(AgentId i, const PolicySpec& policy);
  /// Calls `handler` after each step for every agent that stopped being
  /// active in it (arrived, collided, stuck), in agent order. Handlers may
  /// call the changes above (e.g. set_goal on arrival).
  void on_event(std::function<void(const AgentEvent&)> handler);

  /// What the run absorbed without failing, one line each: a policy that
  /// gave an agent a non-finite command (NaN or infinite; the agent then
  /// gets 0 for that component) is named once, with the agent and the time;
  /// a goal given by set_goal or add_agent that `mnav check` would warn
  /// about (no path reaches it, or another agent's goal disc overlaps it;
  /// the change is made all the same).
  const std::vector<std::string>& warnings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mnav
