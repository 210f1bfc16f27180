// The paper's metrics (Section V-B), computed from a finished scene.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "mnav/core/export.hpp"
#include "mnav/core/scene.hpp"

namespace mnav {

struct Metrics {
  std::uint32_t agents = 0;
  std::uint64_t steps = 0;
  double success_rate = 0.0;    ///< arrived (never collided) / agents
  double collision_rate = 0.0;  ///< collided / agents
  double stuck_rate = 0.0;      ///< neither arrived nor collided / agents
  /// Mean travel time of arrived agents minus the mean of their lower bounds
  /// |goal - start| / v_max, s; NaN when no agent arrived.
  double extra_time = 0.0;
  /// Mean over arrived agents of path length / travel time, m/s; NaN when none.
  double average_speed = 0.0;
  /// Time the last agent arrived, s; NaN when none arrived.
  double makespan = 0.0;
  double sim_time = 0.0;  ///< s, clock when the episode ended
};

MNAV_CORE_API Metrics compute_metrics(const Scene& scene);

/// {"agents": ..., "success_rate": ...}; NaN is written as null. A finite
/// `wall_seconds` (Simulation::wall_seconds) is written last, as
/// "wall_seconds" and "ms_per_step"; identical runs differ only there.
MNAV_CORE_API std::string to_json(const Metrics& m, const std::string& scenario,
                                  const std::string& policy, std::uint64_t seed,
                                  double wall_seconds = std::numeric_limits<double>::quiet_NaN());

}  // namespace mnav
