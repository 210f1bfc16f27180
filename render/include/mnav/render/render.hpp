// mnav::render — every picture mnav draws, with cairo: the trajectory figure
// (PNG, SVG), video frames, curve plots, and the figures of `mnav observe`
// and `mnav saliency`. A module of its own so that the core, and a program
// that draws nothing, never load cairo and its X11/font stack
// (docs/design.md, "Outputs"). Link mnav::render
// (find_package(mnav COMPONENTS render)); or open it on demand through the
// table in <mnav/render/table.hpp>, as the mnav tool does.
//
// The same inputs give the same bytes (no clock, no machine state in the
// output), with the same cairo build.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "mnav/core/simulation.hpp"
#include "mnav/render/export.hpp"

namespace mnav {

/// The trajectory figure draws at most this many path segments: beyond,
/// every k-th sample of each agent (and its last) with k the smallest that
/// fits, so the SVG of a very large or very long run stays about 50 MB.
inline constexpr std::size_t kMaxTrajectorySegments = 1000000;

/// A PNG in the paper's style: obstacles blue, each agent's path drawn from
/// its start (yellow) to its end (red) with colour marking time, discs at
/// the start and at the end. Written atomically (write_file_atomic).
MNAV_RENDER_API void write_trajectory_png(const std::string& path, const Scene& scene,
                                          const Trajectory& tr, const std::string& title);
/// The same PNG's bytes.
MNAV_RENDER_API std::string trajectory_png(const Scene& scene, const Trajectory& tr, const std::string& title);
/// The same figure as SVG (vector, for papers): the document's text.
MNAV_RENDER_API std::string trajectory_svg(const Scene& scene, const Trajectory& tr, const std::string& title);

/// The scene now as an RGB image (height x width x 3 bytes, row-major, top
/// row first): obstacles blue, goals grey crosses, robots as discs by status
/// (active orange, arrived green, collided red, stuck grey) with a heading
/// line; the view fits every present agent, goal and obstacle. Throws
/// mnav::Error for a size outside 16..8192 pixels per side.
MNAV_RENDER_API std::vector<std::uint8_t> render_frame(const Scene& scene, int width, int height);
/// The same for recorded sample `sample` of `trajectory` (this scene's run),
/// with the clock in the top-left corner; the view fits every recorded
/// position, so the frames of one run share it (a video's frames).
MNAV_RENDER_API std::vector<std::uint8_t> render_frame(const Scene& scene, const Trajectory& trajectory,
                                                       std::size_t sample, int width, int height);

/// One line of a curve plot.
struct CurveSeries {
  std::string name;
  std::vector<double> x, y;
};

/// A line plot (e.g. a reward curve) as PNG, axes scaled to the data;
/// non-finite points are skipped. Written atomically.
MNAV_RENDER_API void write_curve_png(const std::string& path, const std::string& title, const std::string& xlabel,
                                     const std::vector<CurveSeries>& series);
/// The same PNG's bytes.
MNAV_RENDER_API std::string curve_png(const std::string& title, const std::string& xlabel,
                                      const std::vector<CurveSeries>& series);

/// What observe.png shows (mnav observe): the agent's motion-information
/// map (codes 0..4, cells x cells, row 0 at the top) and one laser scan in
/// the agent's frame (angle rad, range m per beam; `range` the maximum).
struct ObserveFigure {
  std::string title;
  std::uint32_t cells = 0;
  std::vector<int> codes;  // (cells x cells)
  std::vector<double> beam_angle, beam_range;
  double range = 4.0;
};
/// The figure as PNG bytes: the map left (codes coloured: own disc red,
/// other robots orange, own goal green, obstacles blue), the scan right
/// (hits red, beams at full range grey).
MNAV_RENDER_API std::string observe_png(const ObserveFigure& fig);

/// What saliency.png shows (mnav saliency): the map's codes (cells x cells,
/// channel 0) with the action's and the value's saliency at the mask
/// centres (rows x cols, every `stride` cells), and the newest laser frame
/// (angle rad, range m per beam) with the action's saliency per beam.
struct SaliencyFigure {
  std::string title;
  std::uint32_t cells = 0;  ///< 0: no map (local-drl)
  bool local = true;        ///< the map in the agent's frame (heading to the right)
  std::vector<int> codes;
  std::vector<std::uint32_t> rows, cols;
  std::uint32_t stride = 1;
  std::vector<double> action, value;  // (rows x cols)
  std::vector<double> beam_angle, beam_range, beam_action;
  double range = 4.0;
};
/// The figure as PNG bytes: the two map panels (yellow where the saliency
/// is, opacity by value over the panel's largest) and the scan.
MNAV_RENDER_API std::string saliency_png(const SaliencyFigure& fig);

}  // namespace mnav
