#include <algorithm>

#include "mnav/core/error.hpp"
#include "mnav/maps/maps.hpp"

namespace mnav::maps {

void materialize(std::span<const SparseMap> maps, std::span<float> out) {
  if (maps.empty()) {
    if (!out.empty()) throw Error("", "out", "expected 0 floats for an empty batch");
    return;
  }
  const std::size_t cells = maps[0].cells, channels = maps[0].channels;
  const std::size_t per = channels * cells * cells;
  if (out.size() != maps.size() * per)
    throw Error("", "out", "expected N*C*h*w = " + std::to_string(maps.size() * per) + " floats, got " +
                               std::to_string(out.size()));
  std::fill(out.begin(), out.end(), 0.0f);
  for (std::size_t n = 0; n < maps.size(); ++n) {
    const SparseMap& m = maps[n];
    if (m.cells != cells || m.channels != channels)
      throw Error("", "maps[" + std::to_string(n) + "]", "cells/channels differ from maps[0]");
    float* dst = out.data() + n * per;
    for (const auto& [idx, val] : m.entries) {
      if (idx >= per) throw Error("", "maps[" + std::to_string(n) + "]", "entry index out of range");
      dst[idx] = val;
    }
  }
}

}  // namespace mnav::maps
