// The renderer as a table of functions, for a program that opens
// libmnav_render on demand (dlopen + dlsym of one C name) instead of
// linking it, so that cairo is loaded only when something is drawn. The
// mnav tool does this (apps/mnav/renderer.cpp); docs/design.md, "Outputs".
//
// The entry point has C linkage (a plain name for dlsym); the functions
// behind it are the C++ ones of <mnav/render/render.hpp>, taking mnav's
// types and throwing mnav::Error. So the library opened must come from the
// same build as the caller's libmnav_core: the mnav tool takes the one
// beside it. `version` and `size` catch a library of another mnav.
#pragma once

#include <cstdint>

#include "mnav/render/render.hpp"

namespace mnav {

/// Bumped whenever a field of RenderTable changes.
inline constexpr std::uint32_t kRenderTableVersion = 1;

struct RenderTable {
  std::uint32_t version;  ///< kRenderTableVersion of the library
  std::uint32_t size;     ///< sizeof(RenderTable) in the library
  std::string (*trajectory_png)(const Scene&, const Trajectory&, const std::string& title);
  std::string (*trajectory_svg)(const Scene&, const Trajectory&, const std::string& title);
  std::vector<std::uint8_t> (*render_frame)(const Scene&, const Trajectory&, std::size_t sample, int width,
                                            int height);
  std::string (*curve_png)(const std::string& title, const std::string& xlabel,
                           const std::vector<CurveSeries>& series);
  std::string (*observe_png)(const ObserveFigure&);
  std::string (*saliency_png)(const SaliencyFigure&);
};

}  // namespace mnav

/// The name to dlsym: returns the library's table (static storage).
#define MNAV_RENDER_TABLE_SYMBOL "mnav_render_table"
extern "C" MNAV_RENDER_API const mnav::RenderTable* mnav_render_table(void);
