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
  /// A file already written under the temporary name `tmp` beside `path`
  /// (by another program): committed and discarded like the others. It is
  /// registered with cleanup:: until then.
  void adopt(const std::string& path, const std::string& tmp);
  void commit();

 private:
  void discard() noexcept;
  std::vector<std::pair<std::string, std::string>> staged_;  // (target, temporary)
  std::vector<std::string> made_dirs_;                       // innermost last
};

/// trajectories.csv: header t,agent,x,y,theta,v,w,status, one row per agent
/// per recorded sample.
MNAV_CORE_API std::string trajectory_csv(const Trajectory& tr);
/// The header line of trajectories.csv, and the rows of one sample (time t,
/// n agents) appended to `out`: what trajectory_csv writes, for a recording
/// that streams its samples.
MNAV_CORE_API extern const char* const kTrajectoryCsvHeader;
MNAV_CORE_API void append_trajectory_rows(std::string& out, double t, std::size_t n, const float* x, const float* y,
                                          const float* theta, const float* v, const float* w,
                                          const AgentStatus* status);

/// What an interrupted or aborted run must not leave behind: the temporary
/// files it is writing (OutputFiles registers its own) and the child
/// processes it started (the video encoder). Thread-safe.
namespace cleanup {
MNAV_CORE_API void add_file(const std::string& path);
MNAV_CORE_API void remove_file(const std::string& path);
/// A directory made for outputs: removed by run_now() if it is empty then.
MNAV_CORE_API void add_dir(const std::string& path);
MNAV_CORE_API void remove_dir(const std::string& path);
MNAV_CORE_API void add_child(int pid);
MNAV_CORE_API void remove_child(int pid);
/// Kills (SIGKILL, then reaps) every registered child, removes every
/// registered file and then every registered directory left empty (the
/// newest first); the registry is empty afterwards.
MNAV_CORE_API void run_now() noexcept;
/// For a program's main(), before it starts any thread: SIGINT, SIGTERM and
/// SIGHUP are blocked in every thread and taken by one thread of their
/// own, which runs run_now(), prints one line naming the signal and ends
/// the process with status 128 + the signal's number. Children started
/// with posix_spawn must be given an empty signal mask
/// (POSIX_SPAWN_SETSIGMASK), or they inherit the blocked set.
MNAV_CORE_API void handle_termination_signals(const char* program);
/// Once the signal thread of handle_termination_signals has taken a signal,
/// blocks the calling thread for good (the signal thread ends the process);
/// otherwise returns at once. For the end of main() and its error handlers:
/// a run that fails because the signal's cleanup killed its encoder ends
/// with the signal's status and line, not with the failure it caused.
MNAV_CORE_API void yield_to_signal() noexcept;
/// Prints `line` to stderr, runs run_now() and ends the process with
/// `status` at once (no destructors, no other thread waited for): for a
/// thread that finds the run cannot go on (a policy that never returns).
[[noreturn]] MNAV_CORE_API void abort_run(const std::string& line, int status) noexcept;
}  // namespace cleanup

// The pictures (trajectories.png / .svg, video frames, curves) are
// mnav::render's: <mnav/render/render.hpp>, so the core needs no cairo.

}  // namespace mnav
