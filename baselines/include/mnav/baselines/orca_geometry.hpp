// The geometric building blocks of ORCA, exposed in plain types so that tests
// and other planners can use them without the policy:
//
//   - half-planes of permitted velocities (OrcaLine) for a neighbouring disc
//     and for polygon obstacle edges,
//   - the 2-D incremental linear program over those half-planes inside a
//     speed disc, and its 3-D fallback for infeasible sets.
//
// @par External documentation
// J. van den Berg, S. J. Guy, M. Lin, D. Manocha, "Reciprocal n-body
// collision avoidance", Robotics Research (ISRR 2009), Springer Tracts in
// Advanced Robotics 70, 2011, pp. 3-19. Sections 4 (ORCA), 5.1 (the linear
// program) and 5.2 (densely packed conditions: the 3-D program).
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "mnav/baselines/export.hpp"
#include "mnav/core/scene.hpp"
#include "mnav/core/types.hpp"

namespace mnav::baselines {

/// A directed line in velocity space (m/s). The permitted half-plane is the
/// closed side to the LEFT of `direction`: { v : cross(direction, v - point) >= 0 }.
struct OrcaLine {
  Vec2 point;      ///< a point on the boundary, m/s
  Vec2 direction;  ///< unit vector along the boundary
};

/// Signed slack of v for a line: >= 0 inside the permitted half-plane, and
/// minus the Euclidean distance to it outside.
inline double slack(const OrcaLine& l, Vec2 v) { return cross(l.direction, v - l.point); }

// ---- linear programs (paper, section 5) -----------------------------------

/// Outcome of solve_velocity().
struct LpResult {
  Vec2 velocity;         ///< the chosen velocity, |velocity| <= speed (up to round-off)
  bool feasible = true;  ///< false when the 3-D fallback ran
  /// After the fallback: the largest violation (minus slack) over the soft
  /// lines, which the fallback minimises; 0 when feasible.
  double max_violation = 0.0;
};

/// Two-dimensional program: the point of { |v| <= speed } intersected with
/// all half-planes closest to `target` (or, with `maximise_direction`, the
/// point furthest along the unit vector `target`). Lines are added one by
/// one; when the current optimum violates line i, the optimum is re-solved on
/// line i (a 1-D program). Returns lines.size() on success, otherwise the
/// index of the first line that could not be satisfied; `result` then holds
/// the optimum of lines [0, index).
MNAV_BASELINES_API std::size_t solve_lp2(std::span<const OrcaLine> lines, double speed, Vec2 target,
                                         bool maximise_direction, Vec2& result);

/// Three-dimensional fallback (paper, section 5.2): lines [0, num_hard) stay
/// hard constraints; among the others, minimises the largest violation
/// max_i (-slack_i(v)), inside the speed disc. `result` must hold the output
/// of solve_lp2 that failed at `first_failed`.
MNAV_BASELINES_API void solve_lp3(std::span<const OrcaLine> lines, std::size_t num_hard,
                                  std::size_t first_failed, double speed, Vec2& result);

/// ORCA's velocity selection: the permitted velocity closest to `preferred`;
/// if the half-planes have no common point in the speed disc, the velocity
/// that violates the soft ones (lines [num_hard, size)) least in the minimax
/// sense while keeping the hard ones.
MNAV_BASELINES_API LpResult solve_velocity(std::span<const OrcaLine> lines, std::size_t num_hard,
                                           double speed, Vec2 preferred);

// ---- half-planes -----------------------------------------------------------

/// ORCA half-plane induced on agent A by a disc B (paper, section 4, eq. 5).
///
/// The truncated velocity obstacle VO^tau_{A|B} is the set of relative
/// velocities v_A - v_B that bring the discs (combined radius `radius`) into
/// contact within `tau` seconds: a cone from the origin tangent to the disc
/// D(p_B - p_A, radius), cut off by the disc D((p_B - p_A) / tau, radius / tau).
/// u is the smallest change of the relative velocity that leaves it; the
/// line passes through v_A + share * u with direction perpendicular to the
/// outward normal n at the closest boundary point. share = 1/2 is the
/// reciprocal case, 1 when B does not react (full responsibility).
///
/// When the discs already overlap, the cut-off uses `dt` (the step) as the
/// horizon, so the pair separates within one step.
MNAV_BASELINES_API OrcaLine agent_half_plane(Vec2 pos_a, Vec2 vel_a, Vec2 pos_b, Vec2 vel_b,
                                             double radius, double tau, double dt, double share);

/// One vertex of an obstacle polygon, with the edge from it to `next`.
/// Polygons are counter-clockwise, so the free side of each edge is its right.
struct ObstacleVertex {
  Vec2 point;
  Vec2 unit_dir;       ///< unit vector from point to next's point
  std::uint32_t next;  ///< index of the next vertex (same polygon)
  std::uint32_t prev;  ///< index of the previous vertex
  bool convex;         ///< interior angle <= 180 degrees
};

/// Every vertex of every polygon (CCW, as Scene stores them), in order.
MNAV_BASELINES_API std::vector<ObstacleVertex> obstacle_vertices(const std::vector<Polygon>& polygons);

/// Appends the half-planes of the obstacle edges `edges` (indices into
/// `vertices`; edge k goes from vertex k to its next) for an agent at `pos`
/// with current velocity `vel` and radius `radius`, horizon `tau_obst`.
/// `edges` should be ordered nearest first: an edge whose velocity obstacle
/// is already excluded by lines added before is skipped ("already covered").
/// Obstacles do not move, so the agent takes the full responsibility.
MNAV_BASELINES_API void add_obstacle_half_planes(std::span<const ObstacleVertex> vertices,
                                                 std::span<const std::uint32_t> edges, Vec2 pos,
                                                 Vec2 vel, double radius, double tau_obst,
                                                 std::vector<OrcaLine>& lines);

}  // namespace mnav::baselines
