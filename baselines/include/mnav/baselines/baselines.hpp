// Geometric baseline policies: `straight` (turn to the goal and drive),
// `orca` and `nh-orca` (orca.hpp, building blocks in orca_geometry.hpp).
#pragma once

#include "mnav/baselines/export.hpp"
#include "mnav/core/registry.hpp"

namespace mnav::baselines {

/// Adds every baseline policy to `r.policies`.
MNAV_BASELINES_API void register_baselines(Registries& r);

}  // namespace mnav::baselines
