// The renderer's table of functions (mnav/render/table.hpp), for programs
// that open this library on demand.
#include "mnav/render/table.hpp"

namespace {

using FrameFn = std::vector<std::uint8_t> (*)(const mnav::Scene&, const mnav::Trajectory&, std::size_t, int, int);

constexpr mnav::RenderTable kTable{
    mnav::kRenderTableVersion,
    sizeof(mnav::RenderTable),
    &mnav::trajectory_png,
    &mnav::trajectory_svg,
    static_cast<FrameFn>(&mnav::render_frame),
    &mnav::curve_png,
    &mnav::observe_png,
    &mnav::saliency_png,
};

}  // namespace

extern "C" const mnav::RenderTable* mnav_render_table(void) { return &kTable; }
