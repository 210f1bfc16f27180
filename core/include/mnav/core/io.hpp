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

// The pictures (trajectories.png / .svg, video frames, curves) are
// mnav::render's: <mnav/render/render.hpp>, so the core needs no cairo.

}  // namespace mnav
