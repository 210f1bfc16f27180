// The policy interface: what a navigation policy plugin implements.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "mnav/core/export.hpp"
#include "mnav/core/scene.hpp"
#include "mnav/core/types.hpp"

namespace mnav {

class ThreadPool;
class NeighborIndex;
class SceneNeighbors;

/// Read-only view handed to a policy in the act phase.
struct MNAV_CORE_API StepContext {
  const Scene& scene;
  /// Worker pool for data-parallel work inside act() (mnav/core/parallel.hpp,
  /// which <mnav/plugin/plugin.hpp> includes); use parallel_for with
  /// per-agent output slots so results do not depend on the thread count.
  ThreadPool& pool;
  /// Seed of this episode for this policy group (policy-owned randomness
  /// derives from it, e.g. through mnav::Rng).
  std::uint64_t seed;
  /// Where neighbors() comes from: null (the default) is the scene's own,
  /// Scene::neighbor_cache(), which a Simulation uses too. Any other
  /// SceneNeighbors goes stale by itself when the scene changes.
  SceneNeighbors* neighbor_cache = nullptr;

  /// The k-d tree over the scene's agents at this step (mnav/core/neighbors.hpp):
  /// built or refitted once per step on first use, shared by every policy,
  /// safe to call and to query from parallel_for. Its queries answer as
  /// Scene::agents_within and Scene::nearest_agents do, in O(log n + k).
  const NeighborIndex& neighbors() const;
};

/// What changed in the scene between two steps (the live simulation, issue
/// 13), told to the policy of the agent concerned before its next act().
struct SceneChange {
  enum class Kind : std::uint8_t {
    Joined,  ///< the agent joined this policy's group (added, or moved here from another policy)
    Left,    ///< it left the group (removed, or moved to another policy)
    Moved,   ///< set_pose: put somewhere else (history kept from the old place is stale)
    Goal,    ///< set_goal (an arrived agent is active again)
    Params,  ///< set_params or set_velocity
  };
  Kind kind;
  AgentId agent;
};

/// A navigation policy drives a group of agents. All agents that share a
/// policy type and parameters form one group and are handed to one instance
/// in one batched call per step (a CNN runs one forward per step, never one
/// per agent).
///
/// Contract: act() reads only the scene state of this step and writes only
/// `actions` (one per entry of `agents`, same order). It must not depend on
/// the order in which groups are called.
class MNAV_CORE_API Policy {
 public:
  virtual ~Policy();

  /// Called once before the first step of an episode with the group's agents.
  virtual void reset(const Scene& scene, std::span<const AgentId> agents, std::uint64_t seed);

  /// Writes one action per agent. Inactive agents may be included; their
  /// actions are ignored.
  virtual void act(const StepContext& ctx, std::span<const AgentId> agents,
                   std::span<Action> actions) = 0;

  /// The scene changed between steps; `agents` is the group as
  /// it is now (after a Joined, with the agent; after a Left, without it).
  /// A policy that keeps per-agent state (frame history, caches keyed on
  /// goals or group membership) brings it up to date here. The default
  /// does nothing: right for policies that read everything from the scene
  /// each step.
  virtual void on_change(const Scene& scene, std::span<const AgentId> agents, const SceneChange& change);

  /// What a result must record to be reproduced beyond the policy's name
  /// and parameters, as (key, value) pairs: e.g. the weights file a learned
  /// policy loaded ("weights") and its SHA-256 ("weights_sha256"). Written
  /// into every metrics.json and results table. The default: nothing.
  virtual std::vector<std::pair<std::string, std::string>> provenance() const;
};

/// A sensor turns the scene into a fixed-size float observation per agent.
///
/// Sensors may keep per-agent history (e.g. the last frames of a laser), so
/// call reset() once per episode and observe() once per step for the agents
/// that need an observation. observe() reads the scene only and writes only
/// the rows of `out` that belong to `agents`, so the result for an agent does
/// not depend on which other agents are in the batch.
class MNAV_CORE_API Sensor {
 public:
  virtual ~Sensor();
  /// Floats per agent.
  virtual std::size_t size() const = 0;
  /// Forgets all history (the next observe() starts a new episode) and lets
  /// the sensor precompute data about the static obstacles of `scene`.
  virtual void reset(const Scene& scene, std::span<const AgentId> agents);
  /// Writes agents.size() x size() floats, row-major.
  virtual void observe(const Scene& scene, std::span<const AgentId> agents,
                       std::span<float> out) = 0;
  /// Drops agent i's history (it was moved or joined mid-episode, issue
  /// 13): its next observation starts afresh, as after reset(). The
  /// default does nothing, right for sensors without history.
  virtual void forget(AgentId i);
};

/// What a Sensor may implement as well, when its observe() can spread its
/// per-agent work over a pool's threads (the built-in laser does). Callers
/// find it with dynamic_cast; a sensor without it is called as a Sensor, so
/// sensor plugins need not know about it.
class MNAV_CORE_API ConcurrentSensor {
 public:
  virtual ~ConcurrentSensor();
  /// Sensor::observe's output, bit for bit, computed on `pool`'s threads
  /// (not from inside the pool's own work).
  virtual void observe(const Scene& scene, std::span<const AgentId> agents, std::span<float> out,
                       ThreadPool& pool) = 0;
};

/// A map encoder rasterises the scene for one agent into an h x w grid of
/// small integer codes, kept sparse (non-zero cells only).
struct SparseMap {
  std::uint32_t cells = 0;  ///< h = w
  std::uint32_t channels = 1;
  /// (channel * cells + row) * cells + col, strictly ascending, with its
  /// value (never 0).
  std::vector<std::pair<std::uint32_t, float>> entries;
};

/// Rasterises the scene into one SparseMap per agent (DESIGN.md, "Sensors and
/// maps"). Batched: one call per step for every agent that needs a map, so
/// per-step work shared by all agents (binning the agents) is done once.
class MNAV_CORE_API MapEncoder {
 public:
  virtual ~MapEncoder();
  virtual std::uint32_t cells() const = 0;
  virtual std::uint32_t channels() const { return 1; }
  /// Lets the encoder precompute what depends only on the static obstacles
  /// of `scene`. Encoders must also work without it (detecting a new scene
  /// themselves); calling it once per episode avoids that check's cost.
  virtual void reset(const Scene& scene);
  /// Writes out[k] = the map of agents[k]; out.size() == agents.size().
  virtual void encode(const Scene& scene, std::span<const AgentId> agents,
                      std::span<SparseMap> out) = 0;
};

/// What a MapEncoder may implement as well, when its encode() can draw the
/// agents' maps on a pool's threads (the built-in map encoders do). Found
/// with dynamic_cast, as ConcurrentSensor.
class MNAV_CORE_API ConcurrentMapEncoder {
 public:
  virtual ~ConcurrentMapEncoder();
  /// MapEncoder::encode's maps, exactly, drawn on `pool`'s threads (not
  /// from inside the pool's own work).
  virtual void encode(const Scene& scene, std::span<const AgentId> agents, std::span<SparseMap> out,
                      ThreadPool& pool) = 0;
};

}  // namespace mnav
