// The laser (laser2d) as mnav's built-in plugin module.
#include "mnav/plugin/plugin.hpp"
#include "mnav/sensors/sensors.hpp"

MNAV_PLUGIN(mnav::sensors::register_sensors)
