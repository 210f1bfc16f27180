// The metrics as a JSON object (internal to the core): what to_json writes,
// and what the provenance of a run (provenance.cpp) extends.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "mnav/core/metrics.hpp"

namespace mnav {

/// The metrics, in to_json's order (NaN as null), without the wall time.
nlohmann::ordered_json metrics_object(const Metrics& m, const std::string& scenario, const std::string& policy,
                                      std::uint64_t seed);
/// Appends "wall_seconds" and "ms_per_step" when `wall_seconds` is finite.
void add_wall_time(nlohmann::ordered_json& j, const Metrics& m, double wall_seconds);

}  // namespace mnav
