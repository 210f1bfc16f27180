// Test fixture: a plugin whose registration throws.
#include <stdexcept>

#include <mnav/plugin/plugin.hpp>

static void register_throwing(mnav::Registries&) { throw std::runtime_error("deliberate failure in registration"); }
MNAV_PLUGIN(register_throwing)
