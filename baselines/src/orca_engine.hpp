// The ORCA step shared by `orca` and `nh-orca` (internal): neighbour search,
// half-planes, linear program, per agent.
#pragma once

#include <span>
#include <vector>

#include "mnav/baselines/orca.hpp"
#include "mnav/baselines/orca_geometry.hpp"
#include "mnav/core/scene.hpp"
#include "neighbors.hpp"
#include "mnav/core/roadmap.hpp"

namespace mnav::baselines::detail {

class OrcaEngine {
 public:
  explicit OrcaEngine(const OrcaOptions& o) : opt_(o) {}

  /// Obstacle index (static), group membership.
  void reset(const Scene& s, std::span<const AgentId> group);
  /// Per step: the scene's agent index (and the obstacle index if reset was skipped).
  void prepare(const Scene& s, std::span<const AgentId> group);

  struct Scratch {
    std::vector<Hit> hits;
    std::vector<std::uint32_t> edges;
    std::vector<OrcaLine> lines;
    Roadmap::Scratch route;
    NeighborIndex::NearestCache near;  // the last leaf's nearby subtrees
  };

  /// The preferred velocity: toward the goal (with `roadmap`, toward the
  /// roadmap's next waypoint) at pref_speed (or max_speed), never
  /// overshooting the goal within one step.
  /// Plus a random vector of length <= perturbation from the stream
  /// (seed, step, agent), which breaks perfectly symmetric deadlocks.
  Vec2 preferred(const Scene& s, AgentId i, std::uint64_t seed, Scratch& w) const;

  /// ORCA's new holonomic velocity for agent i. `inflate` (m) is added to
  /// the agent's radius in every constraint (and to its reciprocal
  /// neighbours'); `hard` are extra hard half-planes (absolute velocities).
  /// `speed` bounds |u|. Afterwards w.hits holds the agent neighbours
  /// (squared distance, id) and w.edges the obstacle edges considered.
  LpResult solve(const Scene& s, AgentId i, Vec2 preferred, double inflate, double speed,
                 std::span<const OrcaLine> hard, Scratch& w) const;

  /// One-step gap guard (our addition, not in the papers): the largest
  /// s in [0, 1] such that moving by s * d this step closes at most half of
  /// the real gap to each active neighbour in w.hits (all of it to a stopped
  /// agent or an obstacle edge in w.edges). Call after solve().
  double step_scale(const Scene& s, AgentId i, Vec2 d, const Scratch& w) const;

  const OrcaOptions& options() const { return opt_; }
  /// The scene's agent index at the step's state (after prepare()).
  const NeighborIndex& tree() const { return *tree_; }
  /// Where agent i is in the group given to prepare(), or kNotInGroup.
  static constexpr std::uint32_t kNotInGroup = 0xFFFFFFFFu;
  std::uint32_t slot(AgentId i) const { return slot_[i]; }
  /// Obstacle vertices (edge k: vertex k -> next), as indexed in Scratch::edges.
  const std::vector<ObstacleVertex>& vertices() const { return verts_; }

 private:
  void index_obstacles(const Scene& s);
  void build_roadmap(const Scene& s, std::span<const AgentId> group);

  OrcaOptions opt_;
  // The scene's neighbour index (Scene::neighbor_cache()) at the step's
  // state, set by prepare(): the collision check after the last step
  // refitted it already.
  const NeighborIndex* tree_ = nullptr;
  std::vector<ObstacleVertex> verts_;
  EdgeGrid grid_;
  std::size_t indexed_obstacles_ = static_cast<std::size_t>(-1);
  std::vector<unsigned char> in_group_;  // (nagent) 1 if driven by this policy instance
  std::vector<std::uint32_t> slot_;      // (nagent) index in the group, or kNotInGroup
  std::vector<AgentId> group_;           // the group in_group_ and slot_ were made for
  Roadmap roadmap_;                      // with opt_.roadmap
  std::vector<std::uint32_t> field_;     // (nagent) roadmap distance field of each group agent's goal
  // (nagent) each agent's k-th neighbour distance^2 at its last query, a
  // starting guess for the next (written by the agent's own worker only).
  mutable std::vector<double> last_kth_;
  double max_step_ = 0.0;  // m, the farthest any agent can move in one step
};

}  // namespace mnav::baselines::detail
