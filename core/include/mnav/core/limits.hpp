// The input limits of every way into a scene: scenario files, the C++ live
// API (Scene, Simulation), Python, and the actions plugins return. One set of
// numbers and one set of checks, so that what a file refuses the live API
// refuses too, with the same message (docs/reliability.md, "Input limits").
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "mnav/core/export.hpp"
#include "mnav/core/types.hpp"

namespace mnav {

struct AgentParams;

namespace limits {

/// Agents in one scene, counting removed ones (their ids stay). A million
/// holonomic ORCA agents take about 1 GB (BENCHMARKS.md, "Scale").
inline constexpr std::size_t kMaxAgents = 1000000;
inline constexpr std::size_t kMaxObstacles = 100000;
/// Obstacle vertices, summed over the obstacles.
inline constexpr std::size_t kMaxVertices = 1000000;
/// |x| and |y| of any position or goal, m. Far beyond any robot scene, and
/// small enough that squared distances and FCL's bounding volumes stay exact
/// to well under a millimetre.
inline constexpr double kMaxCoordinate = 1.0e6;
/// |theta| of a heading given by a user, rad (it is wrapped to (-pi, pi]).
inline constexpr double kMaxAngle = 1.0e6;
/// An agent's radius, m, top speed, m/s, and top turn rate, rad/s: at
/// least a millimetre, a millimetre per second and a milliradian per
/// second (below that the baselines' time scales, such as NH-ORCA's turn
/// time phi / max_angular, overflow), at most a thousand.
inline constexpr double kMinRadius = 1e-3, kMaxRadius = 1000.0;
inline constexpr double kMinSpeed = 1e-3, kMaxSpeed = 1000.0;
inline constexpr double kMinAngular = 1e-3, kMaxAngular = 1000.0;
/// time_limit / dt.
inline constexpr double kMaxSteps = 1.0e8;
/// An episode seed given by a user (a file's `seed`, --seed, --first-seed):
/// 2^62, so that a run's seed + k for its k-th episode never wraps.
inline constexpr std::uint64_t kMaxSeed = std::uint64_t{1} << 62;
/// Bytes of a scenario or configuration file.
inline constexpr std::size_t kMaxFileBytes = std::size_t{64} << 20;

/// Each throws mnav::Error("", field, ...) naming the limit broken.
/// A coordinate: finite and |v| <= kMaxCoordinate.
MNAV_CORE_API void check_coordinate(double v, const std::string& field);
/// Both coordinates of a position or goal (fields `field[0]`, `field[1]`).
MNAV_CORE_API void check_point(Vec2 p, const std::string& field);
/// A heading: finite and |theta| <= kMaxAngle.
MNAV_CORE_API void check_angle(double theta, const std::string& field);
/// Radius, max_speed and max_angular: finite and within their minima and
/// maxima (fields `field.radius`, ...).
MNAV_CORE_API void check_agent_params(const AgentParams& p, const std::string& field);
/// Adding one agent to a scene that holds `n` (removed ones included).
MNAV_CORE_API void check_room_for_agent(std::size_t n, const std::string& field);

}  // namespace limits
}  // namespace mnav
