#include "targets.hpp"

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "mnav/core/error.hpp"
#include "mnav/core/plugin_loader.hpp"
#include "mnav/core/registry.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/policies/policies.hpp"
#include "train_config.hpp"
#include "weights.hpp"

namespace fs = std::filesystem;

namespace mnav::fuzz {

namespace {

void write(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

void scratch(Context& c, const char* name) {
  c.dir = (fs::temp_directory_path() / ("mnav-fuzz-" + std::string(name) + "-" + std::to_string(::getpid()))).string();
  fs::remove_all(c.dir);
  fs::create_directories(c.dir);
}

// A tiny local-drl training run (64 beams, one iteration, a checkpoint):
// the weights for the sidecar target and the directory for resume.
const char* kTinyConfig =
    "network: local-drl\nseed: 1\nthreads: 1\ncheckpoint_every: 1\nenvs: 1\nhorizon: 8\n"
    "laser: {beams: 64, frames: 3}\nppo: {epochs: 1, minibatch: 8}\n"
    "stages: [{iterations: 1, scenes: [{family: free, agents: 2}]}]\n";

void train_tiny(const Context& c) {
  write(fs::path(c.dir) / "tiny.yaml", kTinyConfig);
  policies::train({(fs::path(c.dir) / "tiny.yaml").string(), (fs::path(c.dir) / "run").string(), false, 1, true});
}

template <class F>
bool refused_or(F&& f) {
  try {
    f();
    return true;
  } catch (const Error&) {
    return false;
  }
}

// --- targets ---------------------------------------------------------------

void setup_plain(Context& c) { scratch(c, "parse"); }

bool run_scenario(Context&, const std::string& in) {
  return refused_or([&] { parse_scenario(in, "fuzz.yaml"); });
}

bool run_train_config(Context& c, const std::string& in) {
  const std::string p = (fs::path(c.dir) / "config.yaml").string();
  write(p, in);
  return refused_or([&] { policies::load_train_config(p); });
}

void setup_sidecar(Context& c) {
  scratch(c, "sidecar");
  train_tiny(c);
}

bool run_sidecar(Context& c, const std::string& in) {
  const fs::path run = fs::path(c.dir) / "run";
  write(run / "fuzz.json", in);
  fs::copy_file(run / "model.pt", run / "fuzz.pt", fs::copy_options::overwrite_existing);
  return refused_or([&] { policies::load_weights((run / "fuzz.pt").string()); });
}

void setup_resume(Context& c) {
  scratch(c, "resume");
  train_tiny(c);
}

// The input's first line is checkpoints/latest, the rest log.csv; then the
// run resumes (with nothing left to train it writes the final model).
bool run_resume(Context& c, const std::string& in) {
  const fs::path run = fs::path(c.dir) / "run";
  const std::size_t nl = in.find('\n');
  write(run / "checkpoints" / "latest", in.substr(0, nl));
  write(run / "log.csv", nl == std::string::npos ? "" : in.substr(nl + 1));
  return refused_or([&] {
    policies::train({(fs::path(c.dir) / "tiny.yaml").string(), run.string(), true, 1, true});
  });
}

// Plugin directories: the input is a MNAV_PLUGIN_PATH-style list whose
// entries name directories of the scratch directory (no '/': a fuzzer must
// not dlopen the system's libraries), each holding a mix of files a user
// may have lying about: a good plugin, one with the wrong ABI, text named
// .so, an empty .so.
void setup_plugin_path(Context& c) {
  scratch(c, "plugins");
  const fs::path d(c.dir);
  for (const char* sub : {"good", "bad", "mixed", "empty"}) fs::create_directories(d / sub);
  fs::copy_file(MNAV_FUZZ_GOOD_PLUGIN, d / "good" / "good.so");
  fs::copy_file(MNAV_FUZZ_WRONG_ABI_PLUGIN, d / "bad" / "wrong_abi.so");
  write(d / "bad" / "text.so", "not a plugin\n");
  write(d / "bad" / "zero.so", "");
  fs::copy_file(MNAV_FUZZ_GOOD_PLUGIN, d / "mixed" / "a_good.so");
  write(d / "mixed" / "b_text.so", "\x7f" "ELF garbage");
  write(d / "mixed" / "notes.txt", "ignored: not .so\n");
}

bool run_plugin_path(Context& c, const std::string& in) {
  std::string list;
  std::size_t pos = 0;
  while (pos <= in.size()) {
    const std::size_t end = std::min(in.find(':', pos), in.size());
    std::string entry = in.substr(pos, end - pos);
    pos = end + 1;
    std::erase(entry, '/');
    std::erase(entry, '\0');
    if (entry == "." || entry == "..") entry.clear();
    if (!list.empty() || pos > 1) list += ':';
    if (!entry.empty()) list += (fs::path(c.dir) / entry).string();
  }
  Registries reg;
  return refused_or([&] { load_plugin_path(list, reg); });
}

}  // namespace

const std::vector<Target>& targets() {
  static const std::vector<Target> all = {
      {"scenario", setup_plain, run_scenario,
       {"agents:", "obstacles:", "policy:", "params:", "start:", "goal:", "radius:", "dt:", "time_limit:",
        "robot:", "kinematics:", "holonomic", "seed:", "name:", "- ", "[", "]", "{", "}", ",", ": ", "\n", "  ",
        "...", "---", "%YAML 1.2", "!!str ", "!!int ", "&a ", "*a", "<<: ", "\"", "'", ".nan", ".inf", "-1",
        "1e308", "1e-310", "0x10", "+5", "\\u2028", "#"}},
      {"train_config", setup_plain, run_train_config,
       {"network:", "local-drl", "deepmnavigate", "stages:", "iterations:", "scenes:", "family:", "agents:",
        "weight:", "imitation:", "beta:", "bc:", "critic_only:", "true", "guide:", "reward:", "approach:", "path",
        "map:", "cells:", "extent:", "extra:", "motion", "laser:", "beams:", "ppo:", "lr:", "expert:", "{", "}",
        "[", "]", ",", ": ", "\n", "  ", "- ", "1e9", "-1", ".nan"}},
      {"sidecar", setup_sidecar, run_sidecar,
       {"\"format\"", "\"mnav-weights\"", "\"version\"", "\"network\"", "\"net\"", "\"map_cells\"", "\"beams\"",
        "\"obs\"", "\"laser\"", "\"guide\"", "\"obs_norm\"", "\"mean\"", "\"var\"", "\"count\"", "\"provenance\"",
        "\"model_bytes\"", "\"model_fnv1a64\"", "{", "}", "[", "]", ",", ":", "null", "true", "-1", "1e400",
        "4294967296", "512.7", "\"\""}},
      {"resume_log", setup_resume, run_resume,
       {"ckpt-0000001", "ckpt-", "../", "\n", ",", "0,", "1,", "-1,", "x,", "iteration,stage", "nan", "1e12"}},
      {"plugin_path", setup_plugin_path, run_plugin_path, {"good", "bad", "mixed", "empty", ":", "nosuch", "."}},
  };
  return all;
}

}  // namespace mnav::fuzz
