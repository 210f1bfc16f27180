// Built-in map encoders (`global-map`, `local-map`) and the dense batch
// materialisation fed to a network. Semantics in docs/sensing.md.
#pragma once

#include <span>

#include "mnav/core/policy.hpp"
#include "mnav/core/registry.hpp"
#include "mnav/maps/export.hpp"

namespace mnav::maps {

/// Adds `global-map` and `local-map` to `r.maps`.
MNAV_MAPS_API void register_maps(Registries& r);

/// Materialises a batch of sparse maps into one contiguous float tensor
/// [N, C, h, w] (row-major, N = maps.size()): zero-filled, then every entry
/// scattered to out[n * C*h*w + index]. All maps must share cells and
/// channels; `out` must hold exactly N*C*h*w floats (else mnav::Error).
/// Cost: one fill of `out` plus the number of entries.
MNAV_MAPS_API void materialize(std::span<const SparseMap> maps, std::span<float> out);

}  // namespace mnav::maps
