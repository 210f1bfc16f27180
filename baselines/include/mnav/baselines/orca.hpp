// ORCA and NH-ORCA policies.
//
// @par External documentation
// - J. van den Berg, S. J. Guy, M. Lin, D. Manocha, "Reciprocal n-body
//   collision avoidance", Robotics Research (ISRR 2009), Springer Tracts in
//   Advanced Robotics 70, 2011, pp. 3-19.
// - J. Alonso-Mora, A. Breitenmoser, M. Rufli, P. Beardsley, R. Siegwart,
//   "Optimal reciprocal collision avoidance for multiple non-holonomic
//   robots", Distributed Autonomous Robotic Systems (DARS 2010), Springer
//   Tracts in Advanced Robotics 83, 2013, pp. 203-216.
//
// Algorithm, parameters and measurements: docs/orca.md.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "mnav/baselines/export.hpp"
#include "mnav/core/params.hpp"
#include "mnav/core/policy.hpp"

namespace mnav::baselines {

/// Parameters shared by `orca` and `nh-orca` (declared ranges in params()).
struct OrcaOptions {
  double neighbor_dist = 4.0;      ///< m, > 0: agents whose centres are closer are considered
  std::int64_t max_neighbors = 10; ///< >= 0: at most this many nearest agents are considered
  double time_horizon = 2.0;       ///< s, > 0: agents are avoided for this long (the VO cut-off)
  double time_horizon_obst = 1.0;  ///< s, > 0: obstacles are avoided for this long
  double pref_speed = 0.0;         ///< m/s, >= 0: cruise speed; 0 means each agent's max_speed
  double safety_margin = 0.0;      ///< m, >= 0: added to every radius in the constraints
  /// m/s, >= 0: a random vector of at most this length, drawn per (episode
  /// seed, step, agent), is added to the preferred velocity. Perfectly
  /// symmetric scenes (a circle) are otherwise a stable deadlock.
  double perturbation = 0.01;
  /// m/s, >= 0. Our addition: an agent moving at less than a tenth of its
  /// cruise speed while farther than its radius from its goal draws its
  /// random vector up to this length instead of `perturbation`. A jam of
  /// robots that meet symmetrically (a small circle's centre) is broken,
  /// while robots that move keep the small perturbation. 0 = off.
  double stall_perturbation = 0.0;
  /// Our addition (not in the papers): scale the step so that it closes at
  /// most half of the real gap to each active neighbour (all of it to
  /// stopped agents and obstacles). ORCA's guarantee needs a feasible
  /// program; in jams the 3-D fallback relaxes agent constraints. Off by
  /// default for `orca` (the published algorithm), on for `nh-orca`.
  bool step_guard = false;
  /// Our addition: a global guide. The preferred velocity points at the
  /// next waypoint of the shortest path to the goal through a visibility
  /// graph of the static obstacles (built once per scene in reset()),
  /// instead of straight at the goal. Off by default (the published algorithm).
  bool roadmap = false;
  /// m, >= 0: the roadmap's paths keep the group's largest radius plus this
  /// from every obstacle (used only with `roadmap`).
  double roadmap_clearance = 0.1;

  static OrcaOptions from(const Params& p);
};

/// Optimal Reciprocal Collision Avoidance (van den Berg et al. 2011).
///
/// Each step, for each agent: the preferred velocity points to the goal at
/// pref_speed (shortened so the agent does not overshoot its goal in one
/// step); the permitted velocities are the intersection of one half-plane
/// per neighbouring agent (reciprocal half share, or the full share for
/// stopped agents and agents of other policies), one per nearby obstacle
/// edge, and the max-speed disc; the new velocity is the permitted one
/// closest to the preferred, or, when none exists, the one that violates the
/// agent constraints least (obstacle constraints kept).
///
/// Holonomic agents are commanded that velocity. Differential agents track
/// it with a heading controller: e = bearing(u) - theta, w = clamp(e / dt,
/// +-w_max), v = |u| cos(e) if |e| < pi/2 else 0 (turn in place first).
class MNAV_BASELINES_API OrcaPolicy final : public Policy {
 public:
  explicit OrcaPolicy(const Params& p);
  explicit OrcaPolicy(const OrcaOptions& o);
  ~OrcaPolicy() override;
  static std::vector<ParamSpec> params();

  void reset(const Scene& scene, std::span<const AgentId> agents, std::uint64_t seed) override;
  void act(const StepContext& ctx, std::span<const AgentId> agents, std::span<Action> actions) override;
  /// Group membership and the roadmap's goal fields are re-derived.
  void on_change(const Scene& scene, std::span<const AgentId> agents, const SceneChange& change) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Tracking parameters of NH-ORCA.
struct NhOrcaOptions {
  OrcaOptions orca;
  double tracking_error = 0.06;  ///< m, > 0: epsilon, max distance to the holonomic trajectory
  double tracking_time = 0.35;   ///< s, > 0: T, time to reach the holonomic heading
  std::int64_t polygon_sides = 32;  ///< >= 8: sides of the polygon approximating the trackable set

  /// nh-orca's defaults differ from orca's in two of our additions: the step
  /// guard is on, and so is the jam-breaking noise (stall_perturbation 1
  /// m/s): without it, robots meeting at the centre of a circle of 3 to 12
  /// stay there (results/README.md, "nh-orca at its defaults").
  NhOrcaOptions() {
    orca.step_guard = true;
    orca.stall_perturbation = 1.0;
  }
  static NhOrcaOptions from(const Params& p);
};

/// The set of holonomic velocities that a differential robot (v_max, w_max)
/// tracks with error <= epsilon using the NH-ORCA controller with time T,
/// approximated from inside by a convex polygon, in the robot frame (x
/// forward), counter-clockwise, containing the origin.
///
/// Boundary in direction phi (heading difference): V(phi) = min(v_max,
/// epsilon / e1(phi)), where e1(phi) is the largest tracking error over the
/// manoeuvre for unit holonomic speed (computed with NLopt, see docs/orca.md).
MNAV_BASELINES_API std::vector<Vec2> nh_trackable_polygon(double v_max, double w_max, double epsilon,
                                                          double T, int sides);

/// Max holonomic speed with tracking error <= epsilon at heading difference phi.
MNAV_BASELINES_API double nh_max_tracking_speed(double phi, double v_max, double w_max, double epsilon,
                                                double T);

/// The NH-ORCA controller: (v, w) that tracks the holonomic velocity `u`
/// (world frame) from heading `theta`: w = clamp(phi / T, +-w_max) and the
/// v minimising the tracking error of the arc, v = |u| phi sin(phi) /
/// (2 (1 - cos phi)) (|u| at phi = 0), phi = bearing(u) - theta.
MNAV_BASELINES_API Action nh_tracking_control(Vec2 u, double theta, double v_max, double w_max, double T);

/// Optimal Reciprocal Collision Avoidance for non-holonomic robots
/// (Alonso-Mora et al. 2013): ORCA on holonomic velocities, with radius
/// R + epsilon and the trackable-set polygon as extra hard constraints, and
/// the chosen velocity tracked by nh_tracking_control(). Holonomic agents in
/// the group are treated as by `orca`.
class MNAV_BASELINES_API NhOrcaPolicy final : public Policy {
 public:
  explicit NhOrcaPolicy(const Params& p);
  explicit NhOrcaPolicy(const NhOrcaOptions& o);
  ~NhOrcaPolicy() override;
  static std::vector<ParamSpec> params();

  void reset(const Scene& scene, std::span<const AgentId> agents, std::uint64_t seed) override;
  void act(const StepContext& ctx, std::span<const AgentId> agents, std::span<Action> actions) override;
  /// Group membership and the roadmap's goal fields are re-derived.
  void on_change(const Scene& scene, std::span<const AgentId> agents, const SceneChange& change) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mnav::baselines
