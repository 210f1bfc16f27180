// The scene: disc agents in structure-of-arrays, static polygon obstacles,
// the integrator and the collision/termination check.
//
// A Scene knows nothing about policies or sensors; mnav::Simulation drives
// the three-phase step (sense, act, integrate) on top of it.
#pragma once

#include <cmath>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mnav/core/export.hpp"
#include "mnav/core/types.hpp"

namespace mnav {

class ThreadPool;
class SceneNeighbors;

/// Physical description of one agent.
struct AgentParams {
  double radius = 0.12;       ///< m, > 0
  double max_speed = 1.0;     ///< m/s, > 0
  double max_angular = 1.0;   ///< rad/s, > 0 (differential only)
  Kinematics kinematics = Kinematics::Differential;
};

/// A simple polygon, counter-clockwise, no repeated or collinear consecutive
/// vertices (see normalize_polygon in geometry.hpp).
using Polygon = std::vector<Vec2>;

struct SceneConfig {
  double dt = 0.1;              ///< s, integration step
  double time_limit = 100.0;    ///< s; agents still active then become Stuck
  double goal_tolerance = 0.1;  ///< m; arrived when |p - g| < goal_tolerance
  /// m, >= 0: a contact is a collision only when the discs (or a disc and an
  /// obstacle) overlap by more than this depth. 0 (the default) means any
  /// touch collides. Geometric planners such as ORCA drive agents into exact
  /// contact, where round-off leaves overlaps of ~1e-12 m; comparisons with
  /// reference implementations that do not stop agents on contact set it.
  double collision_tolerance = 0.0;
};

/// The nearest point of an obstacle's boundary to a query point.
struct ObstaclePoint {
  Vec2 point;                 ///< on the boundary
  Vec2 normal;                ///< unit, the obstacle's outward normal at `point` (away from the solid)
  double distance = 0.0;      ///< m, signed: > 0 outside the obstacle, < 0 inside, 0 on its boundary
  std::uint32_t obstacle = 0; ///< index into Scene::obstacles()
};

/// What a collided agent hit: the first contact of its collision step
/// (agents before obstacles, each in index order).
struct CollisionPartner {
  enum class Kind : std::uint8_t { None, Agent, Obstacle } kind = Kind::None;
  std::uint32_t index = 0;  ///< the other agent's id, or the obstacle's index
};

/// What one step changed.
struct StepReport {
  std::uint32_t arrived = 0;   ///< agents that arrived in this step
  std::uint32_t collided = 0;  ///< agents that collided in this step
  std::uint32_t stuck = 0;     ///< agents that became stuck in this step
  std::uint32_t active = 0;    ///< agents still active after the step
};

/// Agents and obstacles. Agent state is stored as flat arrays indexed by
/// AgentId (the MuJoCo mjData habit), so policies read contiguous batches.
class MNAV_CORE_API Scene {
 public:
  explicit Scene(SceneConfig config = {});
  ~Scene();
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  /// Adds an agent at `start` with heading `theta` (rad) and goal `goal`.
  /// Allowed at any time; before the first step nothing is
  /// checked here (scenario validation does it), after it the placement is
  /// checked as set_pose checks it.
  AgentId add_agent(const AgentParams& params, Vec2 start, double theta, Vec2 goal);

  // ---- changes between steps (the live simulation) ---------------
  // Each throws mnav::Error naming the agent and the field for bad values,
  // and changes nothing then. Policies are told through Simulation, which
  // wraps these; call them on a Scene directly only when no policy runs.

  /// A new goal (checked as check_goal checks it); an agent that had
  /// arrived is active again (its arrival time is forgotten). Collided,
  /// stuck and removed agents keep their status.
  void set_goal(AgentId i, Vec2 goal);
  /// Moves the agent (a teleport: its path length does not grow). The disc
  /// may not meet an obstacle nor overlap another agent's (beyond
  /// collision_tolerance); removed agents do not count.
  void set_pose(AgentId i, Vec2 position, double theta);
  /// The current forward speed and turn rate (differential; the world
  /// velocity follows the heading) or speed along the heading (holonomic),
  /// within the agent's limits.
  void set_velocity(AgentId i, double v, double w);
  /// New radius and limits, checked like the scenario's; a larger disc must
  /// still fit where the agent is.
  void set_params(AgentId i, const AgentParams& params);
  /// Takes the agent out: its id stays (ids never move) with status Removed;
  /// sensors, maps, baselines, collisions, queries and metrics skip it.
  void remove_agent(AgentId i);
  /// Throws mnav::Error (`field`) unless a disc of `radius` at `p` is clear
  /// of every obstacle and of every present agent but `self` (overlaps up
  /// to collision_tolerance allowed). `self` = num_agents() for a new agent.
  void check_placement(std::size_t self, Vec2 p, double radius, const std::string& field) const;
  /// Throws mnav::Error (`field`) unless `goal` is within the limits and a
  /// disc of `radius` there is clear of every obstacle (as scenario files
  /// require; overlaps up to collision_tolerance allowed).
  void check_goal(Vec2 goal, double radius, const std::string& field) const;
  /// Whether agent i is in the scene (not removed).
  bool present(AgentId i) const { return status_[i] != AgentStatus::Removed; }
  /// Adds a static obstacle. The polygon must already be normalised
  /// (normalize_polygon); obstacles may not be added after the first step.
  void add_obstacle(Polygon polygon);

  const SceneConfig& config() const { return config_; }
  std::size_t num_agents() const { return px_.size(); }
  double time() const { return time_; }
  std::uint64_t steps() const { return steps_; }
  bool done() const { return active_count_ == 0; }
  std::size_t active_count() const { return active_count_; }

  // ---- agent state, each array (num_agents) --------------------------------
  std::span<const double> px() const { return px_; }          ///< m
  std::span<const double> py() const { return py_; }          ///< m
  std::span<const double> theta() const { return theta_; }    ///< rad, (-pi, pi]
  std::span<const double> v() const { return v_; }            ///< m/s, last forward speed
  std::span<const double> w() const { return w_; }            ///< rad/s, last turn rate
  std::span<const double> vx() const { return vx_; }          ///< m/s, last world velocity
  std::span<const double> vy() const { return vy_; }
  std::span<const double> goal_x() const { return gx_; }
  std::span<const double> goal_y() const { return gy_; }
  std::span<const AgentStatus> status() const { return status_; }

  Vec2 position(AgentId i) const { return {px_[i], py_[i]}; }
  Vec2 velocity(AgentId i) const { return {vx_[i], vy_[i]}; }
  Vec2 goal(AgentId i) const { return {gx_[i], gy_[i]}; }
  Vec2 start(AgentId i) const { return {sx_[i], sy_[i]}; }
  const AgentParams& params(AgentId i) const { return params_[i]; }
  double radius(AgentId i) const { return params_[i].radius; }
  AgentStatus status(AgentId i) const { return status_[i]; }
  /// Time at which the agent stopped being active (arrived, collided, stuck); -1 while active.
  double end_time(AgentId i) const { return end_time_[i]; }
  /// Distance travelled so far, m.
  double path_length(AgentId i) const { return path_length_[i]; }
  /// For a collided agent, what it hit; Kind::None for any other.
  CollisionPartner collision_partner(AgentId i) const { return hit_[i]; }

  const std::vector<Polygon>& obstacles() const { return obstacles_; }
  /// 64-bit hash of every obstacle vertex's bit pattern: sensors and maps
  /// precompute per obstacle set and use it to notice a new one.
  std::uint64_t obstacle_hash() const;

  /// Integrates one step with `actions` (num_agents entries; entries of
  /// inactive agents are ignored), then checks collisions, arrivals and the
  /// time limit. Commands are clipped to each agent's limits; NaN commands
  /// are treated as zero (a holonomic command with an infinite component too).
  /// Differential agents move along the exact arc.
  StepReport step(std::span<const Action> actions);
  /// The same, the integration and the collision check on `pool`'s
  /// threads (every agent's new pose depends on its own state and command
  /// only, and the contacts are a set, so the result is the same at any
  /// thread count).
  StepReport step(std::span<const Action> actions, ThreadPool& pool);

  /// Pairs (i, j), i < j, of agent discs that overlap or touch, and pairs
  /// (i, k) of agent i touching obstacle k, at the current state. Sorted.
  /// Removed agents touch nothing. Two discs touch when the distance of
  /// their centres, sqrt(dx^2 + dy^2) in double, is at most the sum of the
  /// radii (FCL's sphere-sphere test), found through the neighbour index;
  /// a disc and an obstacle through FCL's broadphase and narrowphase
  /// against the obstacle's exact triangles.
  struct Contacts {
    std::vector<std::pair<AgentId, AgentId>> agent_agent;
    std::vector<std::pair<AgentId, std::uint32_t>> agent_obstacle;
  };
  Contacts contacts() const;

  /// Changes with every change of the agents' positions or presence (a
  /// step, set_pose, add_agent, remove_agent), and is never the same for
  /// two states of any two scenes in the process: a cache keyed by it is
  /// fresh exactly when the revision is the one it was built at.
  std::uint64_t revision() const { return revision_; }
  /// The neighbour index of the current state (mnav/core/neighbors.hpp),
  /// refitted on demand and shared by everything that reads this scene:
  /// the collision check builds it after a step, and the next step's
  /// policies get it from StepContext::neighbors() without another pass.
  SceneNeighbors& neighbor_cache() const;

  // ---- spatial queries at the current state ----------------------
  // Exact, by direct evaluation over the agents and the obstacles' edges:
  // O(agents) per query (O(agents + edges) for a ray), no index to go stale
  // when the state changes. Distances are between centres for the
  // neighbour queries; every agent counts, whatever its status, except
  // removed ones.

  /// Agents whose centre is within `radius` of `p` (distance <= radius),
  /// nearest first, ties by index; `exclude` (e.g. the asking agent) left out.
  std::vector<AgentId> agents_within(Vec2 p, double radius, std::optional<AgentId> exclude = {}) const;
  /// The `k` agents nearest to `p` (fewer when there are fewer), nearest
  /// first, ties by index.
  std::vector<AgentId> nearest_agents(Vec2 p, std::size_t k, std::optional<AgentId> exclude = {}) const;
  /// The first thing a ray from `origin` along `dir` (any non-zero length)
  /// meets within `max_range`: an agent's disc (`exclude` left out), or an
  /// obstacle's edge. An origin inside a disc or an obstacle hits it at 0.
  struct RayHit {
    enum class Kind : std::uint8_t { None, Agent, Obstacle } kind = Kind::None;
    std::uint32_t index = 0;  ///< the agent or the obstacle
    double distance = 0.0;    ///< m; max_range when nothing was hit
  };
  RayHit ray_cast(Vec2 origin, Vec2 dir, double max_range, std::optional<AgentId> exclude = {}) const;

  /// The obstacle boundary point nearest to `p` (the most negative signed
  /// distance wins, so a point inside an obstacle gets that one; ties by
  /// the lower obstacle index), or nothing when there are no obstacles or
  /// none is within `max_range` (m). O(edges) (mnav/core/geometry.hpp has
  /// the same for one polygon). A disc of radius r at p clears every
  /// obstacle by `distance - r`.
  std::optional<ObstaclePoint> closest_obstacle(Vec2 p, double max_range = INFINITY) const;
  /// Signed clearance of a disc (c, r) from the obstacles: the distance
  /// from its rim to the nearest obstacle, < 0 when they overlap (by how
  /// much); +infinity without obstacles.
  double obstacle_clearance(Vec2 c, double r) const;

  /// Order-independent 64-bit hash of the complete agent state (bit patterns
  /// of positions, headings, velocities and statuses) and the clock.
  std::uint64_t state_hash() const;

 private:
  StepReport step_on(std::span<const Action> actions, ThreadPool* pool);
  void touch();  // a new revision
  void ensure_collision_world() const;
  void check_id(AgentId i) const;  // mnav::Error for an index out of range
  void filter_by_depth(Contacts& c) const;
  // contacts(); with depth_tolerance > 0 the agent pairs not deeper than it
  // are left out already (what filter_by_depth would drop). On `pool`'s
  // threads when given.
  Contacts find_contacts(double depth_tolerance, ThreadPool* pool = nullptr) const;

  SceneConfig config_;
  double time_ = 0.0;
  std::uint64_t steps_ = 0;
  std::size_t active_count_ = 0;
  std::size_t removed_ = 0;
  double max_radius_ = 0.0;  // the largest radius among the agents not removed
  void refresh_max_radius();

  std::vector<double> px_, py_, theta_, v_, w_, vx_, vy_;  // (nagent)
  std::vector<double> sx_, sy_, gx_, gy_;                  // (nagent)
  std::vector<double> end_time_, path_length_;             // (nagent)
  std::vector<AgentParams> params_;                        // (nagent)
  std::vector<AgentStatus> status_;                        // (nagent)
  std::vector<CollisionPartner> hit_;                      // (nagent)
  std::vector<Polygon> obstacles_;

  struct CollisionWorld;  // FCL lives behind this
  mutable std::unique_ptr<CollisionWorld> collision_;
  std::uint64_t revision_ = 0;
  std::unique_ptr<SceneNeighbors> neighbors_;  // never null (but in a moved-from scene)
};

}  // namespace mnav
