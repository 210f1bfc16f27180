// Output files: written to a temporary name beside the target and renamed,
// so a reader never sees a half-written file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mnav/core/export.hpp"
#include "mnav/core/metrics.hpp"
#include "mnav/core/simulation.hpp"

namespace mnav {

/// Writes `content` to `path` atomically (temp file + rename). Throws
/// mnav::Error naming the path on failure.
MNAV_CORE_API void write_file_atomic(const std::string& path, const std::string& content);

/// A set of output files written all or nothing. add() stages a file under a
/// temporary name beside its target; commit() renames every staged file into
/// place, after checking that no target is in the way (a directory of that
/// name). A failure while staging (disk full, a file-size limit, no
/// permission) or committing throws mnav::Error naming the file, and every
/// staged file is removed; so does destruction without commit(). A
/// directory made for the outputs (make_dir) is removed again when nothing
/// was committed to it and it is empty.
class MNAV_CORE_API OutputFiles {
 public:
  OutputFiles() = default;
  OutputFiles(const OutputFiles&) = delete;
  OutputFiles& operator=(const OutputFiles&) = delete;
  ~OutputFiles();

  /// Creates `dir` and its parents if missing (field names the option, e.g.
  /// "--out", in errors); refuses a path that exists and is not a directory.
  void make_dir(const std::string& dir, const std::string& field);
  void add(const std::string& path, const std::string& content);
  void commit();

 private:
  void discard() noexcept;
  std::vector<std::pair<std::string, std::string>> staged_;  // (target, temporary)
  std::vector<std::string> made_dirs_;                       // innermost last
};

/// trajectories.csv: header t,agent,x,y,theta,v,w,status, one row per agent
/// per recorded sample.
MNAV_CORE_API std::string trajectory_csv(const Trajectory& tr);

/// A PNG in the paper's style: obstacles blue, each agent's path drawn from
/// its start (yellow) to its end (red) with colour marking time, discs at
/// the start and at the end. Written atomically.
MNAV_CORE_API void write_trajectory_png(const std::string& path, const Scene& scene,
                                        const Trajectory& tr, const std::string& title);
/// The same PNG's bytes.
MNAV_CORE_API std::string trajectory_png(const Scene& scene, const Trajectory& tr, const std::string& title);
/// The same figure as SVG (vector, for papers): the document's text.
MNAV_CORE_API std::string trajectory_svg(const Scene& scene, const Trajectory& tr, const std::string& title);

/// The scene now as an RGB image (height x width x 3 bytes, row-major, top
/// row first): obstacles blue, goals grey crosses, robots as discs by status
/// (active orange, arrived green, collided red, stuck grey) with a heading
/// line; the view fits every present agent, goal and obstacle. Throws
/// mnav::Error for a size outside 16..8192 pixels per side.
MNAV_CORE_API std::vector<std::uint8_t> render_frame(const Scene& scene, int width, int height);
/// The same for recorded sample `sample` of `trajectory` (this scene's run),
/// with the clock in the top-left corner; the view fits every recorded
/// position, so the frames of one run share it (a video's frames).
MNAV_CORE_API std::vector<std::uint8_t> render_frame(const Scene& scene, const Trajectory& trajectory,
                                                     std::size_t sample, int width, int height);

/// One line of a curve plot.
struct CurveSeries {
  std::string name;
  std::vector<double> x, y;
};

/// A line plot (e.g. a reward curve) as PNG, axes scaled to the data;
/// non-finite points are skipped. Written atomically.
MNAV_CORE_API void write_curve_png(const std::string& path, const std::string& title, const std::string& xlabel,
                                   const std::vector<CurveSeries>& series);
/// The same PNG's bytes.
MNAV_CORE_API std::string curve_png(const std::string& title, const std::string& xlabel,
                                    const std::vector<CurveSeries>& series);

}  // namespace mnav
