// The map encoders (global-map, local-map) as mnav's built-in plugin module.
#include "mnav/maps/maps.hpp"
#include "mnav/plugin/plugin.hpp"

MNAV_PLUGIN(mnav::maps::register_maps)
