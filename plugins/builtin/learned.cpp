// The learned policies (local-drl, deepmnavigate) as mnav's built-in plugin
// module: the one that links libtorch, opened only when one is used.
#include "mnav/plugin/plugin.hpp"
#include "mnav/policies/policies.hpp"

MNAV_PLUGIN(mnav::policies::register_policies)
