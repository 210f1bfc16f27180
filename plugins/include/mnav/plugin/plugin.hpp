// The plugin SDK: a plugin is a shared library with two C entry points,
//
//   unsigned mnav_plugin_abi_version(void);
//   int      mnav_plugin_register(void* registries, char* error, size_t error_size);
//
// The loader calls the first, refuses any version but its own, compares
// the plugin's build (mnav_plugin_build_abi: compiler and standard-library
// ABI, sizes of the types that cross; mnav::plugin_build_abi_string) with
// its own and refuses a difference, naming it, then calls the second with a
// mnav::Registries*. C++ lives inside; exceptions never
// cross the boundary (they come back as the error text).
//
// Write one function that adds your entries and name it in MNAV_PLUGIN:
//
//   static void register_mine(mnav::Registries& r) { r.policies.add({...}); }
//   MNAV_PLUGIN(register_mine)
#pragma once

#include <cstddef>
#include <cstdio>
#include <exception>

// What a plugin's act() uses, so that this one include is enough (docs/
// plugins.md, "What the SDK gives you"): the scene and its queries, the
// step's neighbour index, obstacle geometry, the roadmap guide, the thread
// pool, parameters, seeded random streams and errors.
#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"
#include "mnav/core/neighbors.hpp"
#include "mnav/core/parallel.hpp"
#include "mnav/core/params.hpp"
#include "mnav/core/plugin_loader.hpp"
#include "mnav/core/policy.hpp"
#include "mnav/core/registry.hpp"
#include "mnav/core/rng.hpp"
#include "mnav/core/roadmap.hpp"
#include "mnav/core/scene.hpp"

#define MNAV_PLUGIN_EXPORT __attribute__((visibility("default")))

#define MNAV_PLUGIN(register_fn)                                                        \
  extern "C" MNAV_PLUGIN_EXPORT unsigned mnav_plugin_abi_version(void) {                \
    return ::mnav::kPluginAbiVersion;                                                   \
  }                                                                                     \
  extern "C" MNAV_PLUGIN_EXPORT void mnav_plugin_build_abi(char* out, std::size_t n) {  \
    std::snprintf(out, n, "%s", ::mnav::plugin_build_abi_string().c_str());             \
  }                                                                                     \
  extern "C" MNAV_PLUGIN_EXPORT int mnav_plugin_register(void* registries, char* error, \
                                                         std::size_t error_size) {      \
    try {                                                                               \
      register_fn(*static_cast<::mnav::Registries*>(registries));                       \
      return 0;                                                                         \
    } catch (const std::exception& e) {                                                 \
      std::snprintf(error, error_size, "%s", e.what());                                 \
    } catch (...) {                                                                     \
      std::snprintf(error, error_size, "unknown exception");                            \
    }                                                                                   \
    return 1;                                                                           \
  }
