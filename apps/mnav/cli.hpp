// Command-line parsing and shared helpers of the mnav tool.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mnav/core/io.hpp"
#include "mnav/core/metrics.hpp"
#include "mnav/core/registry.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/render/table.hpp"

namespace mnav::app {

/// Parsed arguments of one subcommand: positionals and --options.
/// Every option must be declared; an unknown one is an error naming it.
class Args {
 public:
  /// `flags`: options without a value; `single`: options taking one value;
  /// `multi`: options that may repeat.
  Args(const std::vector<std::string>& argv, std::vector<std::string> flags,
       std::vector<std::string> single, std::vector<std::string> multi);

  const std::vector<std::string>& positional() const { return pos_; }
  bool has(const std::string& opt) const;
  std::optional<std::string> get(const std::string& opt) const;
  std::vector<std::string> all(const std::string& opt) const;

  long long get_int(const std::string& opt, long long def, long long lo, long long hi) const;
  /// "a,b,c" -> {a, b, c}
  std::vector<std::string> list(const std::string& opt) const;
  /// --param k=v ... -> {k: v}
  std::map<std::string, std::string> params() const;

 private:
  std::vector<std::string> pos_;
  std::map<std::string, std::vector<std::string>> opts_;
};

/// One policy as written on the command line: NAME, or NAME:K=V[:K=V...].
/// In a --policies list an item K=V (a '=' before any ':') continues the
/// variant before it, so 'orca:time_horizon=5,neighbor_dist=10,nh-orca' is
/// two variants. `label` is the variant as written (its table row).
struct PolicyVariant {
  std::string label, name;
  std::map<std::string, std::string> params;
};

/// Splits `items` (already split at commas) into variants. Errors name `flag`.
std::vector<PolicyVariant> policy_variants(const std::vector<std::string>& items, const std::string& flag);

/// Checks a variant against the registry before anything runs: the name is
/// registered and each of its parameters is declared and valid. `common`
/// (--param) is added where the policy declares the parameter (a variant's
/// own value wins); `declared` collects the --param names some variant
/// declares. Errors name `flag` (or --param), not a file.
void resolve_variant(PolicyVariant& v, const std::map<std::string, std::string>& common, const std::string& flag,
                     std::map<std::string, bool>* declared = nullptr);

/// Refuses a --param that none of the variants declares.
void check_common_params(const std::map<std::string, std::string>& common, const std::map<std::string, bool>& declared,
                         const std::vector<PolicyVariant>& variants);

/// A directory name for a variant's label (or a table's name): characters
/// that a path would read as separators or that shells need quoted become '_'.
std::string dir_name(const std::string& label);

/// The help of one command (every option), or "" for an unknown one.
std::string command_help(const std::string& cmd);
/// The top-level usage (every command with every option).
const char* usage_text();

/// Human-readable metrics block.
std::string metrics_table(const Metrics& m, const std::string& scenario, const std::string& policy,
                          std::uint64_t seed);

/// Registries with every built-in plus plugins from MNAV_PLUGIN_PATH and
/// --plugin files.
Registries& registries();
void load_plugins(const std::vector<std::string>& files);

/// --step-timeout S (seconds a policy's act() may take; RunOptions::step_timeout), 0 when absent.
double step_timeout_option(const Args& a);
/// The recorded run as a video (.mp4 or .webm, `size` x `size` pixels,
/// one frame per recorded step at `fps`), encoded by ffmpeg into a
/// temporary file beside `path` and checked (ffmpeg's exit status, its
/// error log, and the container itself: a complete MP4 or WebM); staged
/// in `files`, which renames it into place with the run's other outputs.
/// mnav::Error naming the file and --video, --fps or --video-size for bad
/// values, a missing ffmpeg or a failed encode; nothing is left behind.
void stage_video(OutputFiles& files, const std::string& path, const Scene& scene, const Trajectory& trajectory,
                 double fps, int size);
/// The checks stage_video makes before encoding, for a command to make
/// before its run.
void check_video_args(const std::string& path, double fps, int size);
/// The renderer (libmnav_render, whose functions draw every picture the
/// tool writes), opened on first use: commands that draw nothing never load
/// cairo. Found beside libmnav_core (the build's lib/, an install's
/// <libdir>), or at $MNAV_RENDER_LIBRARY. Throws mnav::Error naming the file
/// when it is missing or is not the renderer of this mnav; a command that
/// will draw calls it before its work, so the error costs no episode.
const RenderTable& renderer();
int cmd_saliency(const std::vector<std::string>& argv);
int cmd_run(const std::vector<std::string>& argv);
int cmd_compare(const std::vector<std::string>& argv);
int cmd_bench(const std::vector<std::string>& argv);
int cmd_scenario(const std::vector<std::string>& argv);
int cmd_check(const std::vector<std::string>& argv);
int cmd_plugins(const std::vector<std::string>& argv);
int cmd_observe(const std::vector<std::string>& argv);
int cmd_train(const std::vector<std::string>& argv);

}  // namespace mnav::app
