// Output files: written to a temporary name beside the target and renamed,
// so a reader never sees a half-written file.
#pragma once

#include <string>
#include <vector>

#include "mnav/core/export.hpp"
#include "mnav/core/metrics.hpp"
#include "mnav/core/simulation.hpp"

namespace mnav {

/// Writes `content` to `path` atomically (temp file + rename). Throws
/// mnav::Error naming the path on failure.
MNAV_CORE_API void write_file_atomic(const std::string& path, const std::string& content);

/// trajectories.csv: header t,agent,x,y,theta,v,w,status, one row per agent
/// per recorded sample.
MNAV_CORE_API std::string trajectory_csv(const Trajectory& tr);

/// A PNG in the paper's style: obstacles blue, each agent's path drawn from
/// its start (yellow) to its end (red) with colour marking time, discs at
/// the start and at the end. Written atomically.
MNAV_CORE_API void write_trajectory_png(const std::string& path, const Scene& scene,
                                        const Trajectory& tr, const std::string& title);

/// One line of a curve plot.
struct CurveSeries {
  std::string name;
  std::vector<double> x, y;
};

/// A line plot (e.g. a reward curve) as PNG, axes scaled to the data;
/// non-finite points are skipped. Written atomically.
MNAV_CORE_API void write_curve_png(const std::string& path, const std::string& title, const std::string& xlabel,
                                   const std::vector<CurveSeries>& series);

}  // namespace mnav
