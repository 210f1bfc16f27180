// The baselines (straight, orca, nh-orca) as mnav's built-in plugin module.
#include "mnav/baselines/baselines.hpp"
#include "mnav/plugin/plugin.hpp"

MNAV_PLUGIN(mnav::baselines::register_baselines)
