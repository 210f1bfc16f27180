// Built-in sensors: `laser2d` (see laser2d.hpp and docs/sensing.md).
#pragma once

#include "mnav/core/registry.hpp"
#include "mnav/sensors/export.hpp"

namespace mnav::sensors {

/// Adds every built-in sensor to `r.sensors`.
MNAV_SENSORS_API void register_sensors(Registries& r);

}  // namespace mnav::sensors
