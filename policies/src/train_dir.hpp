// The training directory (internal): its lock, its log and its checkpoints'
// names. No libtorch here: ppo.cpp trains, this keeps the directory.
//
//   OUT/.lock                  held for the life of a run (flock)
//   OUT/log.csv                one row per iteration
//   OUT/reward.png             the log drawn
//   OUT/checkpoints/ckpt-NNNNNNN/{model.pt, model.json, optim.pt}
//   OUT/checkpoints/latest     the name of the newest complete checkpoint
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace mnav::policies {
struct TrainConfig;
}

namespace mnav::policies::detail {

// An exclusive lock on DIR/.lock for the life of the object (flock: the
// kernel drops it when the process dies, so a killed run never leaves a
// stale lock). Two `mnav train` on one directory would overwrite each
// other's checkpoints and log.
class DirLock {
 public:
  explicit DirLock(const std::string& dir);
  ~DirLock();
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

 private:
  int fd_ = -1;
};

/// The checkpoint to resume from under `root` (OUT/checkpoints): the one
/// `latest` names, or, without `latest` (killed before or while writing
/// it), the newest complete one. Empty when there is none. A `latest` that
/// is empty or names no checkpoint is an mnav::Error naming it.
std::string checkpoint_to_resume(const std::filesystem::path& root);

/// After checkpoint `name` was moved into place under `root`: `latest`
/// names it (atomically); of the checkpoints older than it, the newest is
/// kept and the rest removed. Nothing newer than `name` is touched.
void commit_checkpoint(const std::filesystem::path& root, const std::string& name);

/// A run that does not resume starts in a directory without another run's
/// checkpoints or log: mnav::Error naming `out` and what it holds otherwise.
void check_fresh_directory(const std::string& out);

/// What a resumed run must share with the run it continues for the resume
/// to be exact: every setting the finished `iteration`s depended on (the
/// top level, `obs` as the weights record it, and the stages they ran in;
/// not threads, checkpoint_every or the stages still to come).
nlohmann::json resume_key(const TrainConfig& c, int iteration, const nlohmann::json& obs);
/// mnav::Error naming the configuration file and the first field that
/// differs from `saved` (the checkpoint's resume_key), or a last stage cut
/// below what the run has done in it.
void check_resume_key(const nlohmann::json& saved, const TrainConfig& c, int iteration, const nlohmann::json& obs,
                      const std::string& checkpoint);

/// The rows of `log_path` (OUT/log.csv) for the iterations before `start`,
/// each checked to begin with an iteration number (mnav::Error naming the
/// line otherwise). No file: none.
std::vector<std::string> log_rows_before(const std::string& log_path, int start);

/// OUT/log.csv (atomically) from the rows, under the header.
void write_log(const std::string& out, const std::vector<std::string>& rows);

/// OUT/reward.png: mean episode return and success rate per iteration.
void plot_log(const std::string& out, const std::string& title, const std::vector<std::string>& rows);

}  // namespace mnav::policies::detail
