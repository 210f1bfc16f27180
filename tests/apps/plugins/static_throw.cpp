// Test fixture: a plugin whose static initialisation throws (while dlopen
// runs it, before the loader sees any entry point).
#include <stdexcept>

#include <mnav/plugin/plugin.hpp>

namespace {
struct Boom {
  Boom() { throw std::runtime_error("deliberate failure in a static initialiser"); }
};
const Boom boom;
void register_nothing(mnav::Registries&) {}
}  // namespace

MNAV_PLUGIN(register_nothing)
