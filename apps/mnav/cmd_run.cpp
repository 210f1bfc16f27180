// mnav run / mnav compare
#include <algorithm>
#include <cmath>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>

#include <unistd.h>

#include "cli.hpp"
#include "distributed.hpp"
#include "default_scenario.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/hash.hpp"
#include "mnav/core/io.hpp"
#include "mnav/core/limits.hpp"
#include "mnav/core/provenance.hpp"
#include "mnav/core/simulation.hpp"
#include "replay.hpp"

namespace mnav::app {

namespace {

// Stages DIR's metrics.json, trajectories.csv, trajectories.png and .svg
// and replay.html (with `obs` when observations were recorded) in `files`
// (written all or nothing when it commits).
// A run's output files, as (path, content).
// `streamed`: trajectories.csv was written during the run (staged apart).
dist::Files run_outputs(const std::string& dir, const Simulation& sim, const Scenario& sc, const ScenarioSource& src,
                        bool policy_overridden, const Metrics& m, const RecordedObservations* obs = nullptr,
                        bool streamed = false) {
  const std::string label = sim.policy_label();
  dist::Files f;
  f.emplace_back(dir + "/metrics.json", run_json(m, sim.scene(), sc.name, label, sim.seed(), src, sim.provenance(),
                                                 policy_overridden, sim.wall_seconds()));
  if (!streamed) f.emplace_back(dir + "/trajectories.csv", trajectory_csv(sim.trajectory()));
  char title[256];
  std::snprintf(title, sizeof title, "%s | %s | success %.2f  collision %.2f  stuck %.2f", sc.name.c_str(),
                label.c_str(), m.success_rate, m.collision_rate, m.stuck_rate);
  f.emplace_back(dir + "/trajectories.png", renderer().trajectory_png(sim.scene(), sim.trajectory(), title));
  f.emplace_back(dir + "/trajectories.svg", renderer().trajectory_svg(sim.scene(), sim.trajectory(), title));
  f.emplace_back(dir + "/replay.html", replay_html(sim.scene(), sim.trajectory(), m, sc.name, label, sim.seed(), obs));
  return f;
}

void stage(OutputFiles& files, const std::string& dir, const dist::Files& f) {
  files.make_dir(dir, "--out");
  for (const auto& [path, content] : f) files.add(path, content);
}

void stage_outputs(OutputFiles& files, const std::string& dir, const Simulation& sim, const Scenario& sc,
                   const ScenarioSource& src, bool policy_overridden, const Metrics& m,
                   const RecordedObservations* obs = nullptr, bool streamed = false) {
  stage(files, dir, run_outputs(dir, sim, sc, src, policy_overridden, m, obs, streamed));
}

// Where the scenario came from: the file named, or the built-in one.
ScenarioSource source_of(const Args& a) {
  if (!a.positional().empty()) return scenario_file_source(a.positional()[0]);
  ScenarioSource s;
  s.embedded = kDefaultScenarioName;
  s.sha256 = sha256_hex(kDefaultScenario);
  return s;
}

Scenario load_or_default(const Args& a) {
  if (a.positional().size() > 1) throw Error("", a.positional()[1], "unexpected argument (one scenario file)");
  if (a.positional().empty()) {
    Scenario s = parse_scenario(kDefaultScenario, kDefaultScenarioName);
    return s;
  }
  return load_scenario(a.positional()[0]);
}

// The one policy of `run` / `observe`: --policy NAME[:K=V,...] with --param,
// or the scenario's own policy with --param. Checked here, so that a bad
// value names the flag and not the scenario file.
void apply_policy_flags(const Args& a, const Scenario& sc, RunOptions& opt, const std::string& flag) {
  const auto common = a.params();
  if (const auto p = a.get(flag)) {
    auto vs = policy_variants(a.list(flag), flag);
    if (vs.size() != 1) throw Error("", flag, "one policy, got '" + *p + "'");
    std::map<std::string, bool> declared;
    resolve_variant(vs[0], common, flag, &declared);
    check_common_params(common, declared, vs);
    opt.policy = vs[0].name;
    opt.params = vs[0].params;
    return;
  }
  if (common.empty()) return;
  PolicyVariant v{sc.policy.type, sc.policy.type, {}};
  std::map<std::string, bool> declared;
  resolve_variant(v, common, "--param", &declared);
  check_common_params(common, declared, {v});
  opt.params = common;
}

}  // namespace

std::string dir_name(const std::string& label) {
  std::string d = label;
  for (char& c : d)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || std::strchr("._:=,+-", c))) c = '_';
  if (d.empty() || d[0] == '.') d = "_" + d;
  return d;
}

int cmd_run(const std::vector<std::string>& argv) {
  Args a(argv, {"--record-observations"},
         {"--policy", "--seed", "--out", "--threads", "--video", "--fps", "--video-size", "--step-timeout"}, {"--param"});
  if (a.positional().empty()) throw Error("", "SCENARIO", "mnav run needs a scenario file");
  Scenario sc = load_or_default(a);
  RunOptions opt;
  apply_policy_flags(a, sc, opt, "--policy");
  if (a.has("--seed")) opt.seed = static_cast<std::uint64_t>(a.get_int("--seed", 0, 0, static_cast<long long>(limits::kMaxSeed)));
  opt.threads = static_cast<std::size_t>(a.get_int("--threads", 1, 1, 256));
  opt.step_timeout = step_timeout_option(a);
  const auto out = a.get("--out");
  const auto video = a.get("--video");
  if (!video && (a.has("--fps") || a.has("--video-size")))
    throw Error("", a.has("--fps") ? "--fps" : "--video-size", "only with --video FILE");
  // Default playback: real time (one frame per recorded step).
  const double fps = a.has("--fps") ? static_cast<double>(a.get_int("--fps", 10, 1, 240))
                                    : std::clamp(std::round(1.0 / sc.config.dt), 1.0, 240.0);
  const int vsize = static_cast<int>(a.get_int("--video-size", 720, 64, 4096));
  if (video) check_video_args(*video, fps, vsize);  // before the run: a bad name costs no episode
  const bool record_obs = a.has("--record-observations");
  if (record_obs && !out) throw Error("", "--record-observations", "only with --out DIR (it goes into DIR/replay.html)");
  opt.record = out.has_value() || video.has_value();
  if (out) renderer();  // the pictures' library, opened before the run (the video's: check_video_args)
  if (record_obs && static_cast<double>(sc.agents.size()) * (sc.config.time_limit / sc.config.dt + 1) > 2e6)
    throw Error("", "--record-observations",
                "at most 2e6 robot-samples (robots x time_limit / dt), got " + std::to_string(sc.agents.size()) +
                    " robots x " + std::to_string(static_cast<long long>(sc.config.time_limit / sc.config.dt + 1)));
  // All or nothing: the video is encoded and checked first, then every
  // output is renamed into place together. trajectories.csv is written as
  // the run goes, under a temporary name (removed if the run fails), so a
  // long run's memory does not grow with it.
  OutputFiles files;
  if (out) {
    files.make_dir(*out, "--out");
    const std::string path = *out + "/trajectories.csv";
    opt.trajectory_file = path + ".tmp-" + std::to_string(::getpid());
    files.adopt(path, opt.trajectory_file);
  }
  Simulation sim(sc, registries(), opt);
  std::unique_ptr<ObservationRecorder> rec;
  if (record_obs) rec = std::make_unique<ObservationRecorder>(sc, opt, sim.scene());
  if (rec) {
    // One recording per trajectory sample: the initial state, then after each step.
    rec->record(sim.scene());
    while (!sim.scene().done()) {
      sim.step();
      rec->record(sim.scene());
    }
  } else {
    sim.run();
  }
  for (const auto& w : sim.warnings()) std::fprintf(stderr, "mnav: warning: %s\n", one_line(w).c_str());
  const Metrics m = compute_metrics(sim.scene());
  std::fputs(metrics_table(m, sc.name, sim.policy_label(), sim.seed()).c_str(), stdout);
  try {
    sim.close_trajectory();
  } catch (const Error& e) {
    throw Error(*out + "/trajectories.csv", "", e.message());  // the file the user asked for, not its temporary
  }
  if (video) stage_video(files, *video, sim.scene(), sim.trajectory(), fps, vsize);
  if (out)
    stage_outputs(files, *out, sim, sc, source_of(a), opt.policy.has_value(), m, rec ? &rec->data() : nullptr, true);
  files.commit();
  return 0;
}

int cmd_compare(const std::vector<std::string>& argv) {
  Args a(argv, {}, {"--seed", "--seeds", "--out", "--threads", "--step-timeout"}, {"--policies", "--param"});
  Scenario sc = load_or_default(a);
  const auto common = a.params();
  std::vector<PolicyVariant> variants = policy_variants(a.list("--policies"), "--policies");
  // Without --policies: every registered policy that can be built (a
  // learned one without weights is reported and skipped, not an error).
  const bool all = variants.empty();
  if (all)
    for (const auto* e : registries().policies.entries()) variants.push_back({e->name, e->name, {}});
  const auto out = a.get("--out");
  // Every named policy is checked and built before any runs, so that a bad
  // name or parameter is refused with nothing written.
  std::map<std::string, bool> declared;
  for (auto& v : variants) resolve_variant(v, common, "--policies", &declared);
  check_common_params(common, declared, variants);
  RunOptions base;
  const std::uint64_t first =
      a.has("--seed") ? static_cast<std::uint64_t>(a.get_int("--seed", 0, 0, static_cast<long long>(limits::kMaxSeed))) : sc.seed;
  const int seeds = static_cast<int>(a.get_int("--seeds", 1, 1, 100000));
  if (a.has("--seed") || seeds > 1) base.seed = first;
  base.threads = static_cast<std::size_t>(a.get_int("--threads", 1, 1, 256));
  base.step_timeout = step_timeout_option(a);
  base.record = out.has_value();
  if (out) renderer();  // trajectories.png and .svg: the renderer opens before any run
  std::vector<std::vector<std::unique_ptr<Simulation>>> sims(variants.size());
  std::vector<std::string> skipped(variants.size());
  OutputFiles files;  // every policy's outputs, or none
  if (out) files.make_dir(*out, "--out");
  const ScenarioSource src = source_of(a);
  for (std::size_t k = 0; k < variants.size(); ++k) {
    for (int s = 0; s < seeds; ++s) {
      RunOptions opt = base;
      opt.policy = variants[k].name;
      opt.params = variants[k].params;
      if (base.seed) opt.seed = first + static_cast<std::uint64_t>(s);
      try {
        sims[k].push_back(std::make_unique<Simulation>(sc, registries(), opt));
      } catch (const Error& e) {
        if (!all) throw;
        sims[k].clear();
        skipped[k] = e.message();
        break;
      }
    }
  }
  // The runs, (policy, seed) in order. Under MPI rank r runs the runs k with
  // k % ranks == r, and rank 0 gathers their metrics and files: the table
  // and the outputs are those of one process.
  dist::sync();
  const auto& world = dist::world();
  struct RunResult {
    Metrics m;
    std::string dir;
    dist::Files files;
  };
  std::vector<std::pair<std::size_t, int>> runs;
  for (std::size_t k = 0; k < variants.size(); ++k)
    for (int s = 0; s < static_cast<int>(sims[k].size()); ++s) runs.emplace_back(k, s);
  std::vector<RunResult> results(runs.size());
  auto header = [&] {
    std::printf("Comparing %zu policies on %s (%zu agents, %zu obstacles", variants.size(), sc.name.c_str(),
                sc.agents.size(), sc.obstacles.size());
    if (seeds > 1)
      std::printf("; means over seeds %llu..%llu", static_cast<unsigned long long>(first),
                  static_cast<unsigned long long>(first + static_cast<std::uint64_t>(seeds) - 1));
    std::printf(")\n\n");
    std::printf("| policy | success | collision | stuck | extra time (s) | avg speed (m/s) | makespan (s) |\n");
    std::printf("|---|---|---|---|---|---|---|\n");
  };
  auto f = [](double v) {
    char b[32];
    if (!std::isfinite(v)) return std::string("-");
    std::snprintf(b, sizeof b, "%.3f", v);
    return std::string(b);
  };
  // Policy k's row: means over its seeds of the values that exist (extra
  // time and speed are undefined when no agent arrived).
  std::size_t next_row = 0;
  auto rows_until = [&](std::size_t end) {
    for (; next_row < end; ++next_row) {
      const std::size_t k = next_row;
      const std::string& p = variants[k].label;
      if (sims[k].empty()) {
        std::printf("| %s | skipped: %s |||||\n", p.c_str(), skipped[k].c_str());
        continue;
      }
      double sum[6] = {0, 0, 0, 0, 0, 0};
      int cnt[6] = {0, 0, 0, 0, 0, 0};
      for (std::size_t r = 0; r < runs.size(); ++r) {
        if (runs[r].first != k) continue;
        const Metrics& m = results[r].m;
        const double vals[6] = {m.success_rate, m.collision_rate, m.stuck_rate,
                                m.extra_time,   m.average_speed,  m.makespan};
        for (int q = 0; q < 6; ++q)
          if (std::isfinite(vals[q])) sum[q] += vals[q], ++cnt[q];
      }
      double mean[6];
      for (int q = 0; q < 6; ++q) mean[q] = cnt[q] ? sum[q] / cnt[q] : NAN;
      std::printf("| %s | %s | %s | %s | %s | %s | %s |\n", p.c_str(), f(mean[0]).c_str(), f(mean[1]).c_str(),
                  f(mean[2]).c_str(), f(mean[3]).c_str(), f(mean[4]).c_str(), f(mean[5]).c_str());
      std::fflush(stdout);
    }
  };
  if (world.size == 1) header();
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const auto [k, s] = runs[r];
    std::unique_ptr<Simulation> simp = std::move(sims[k][static_cast<std::size_t>(s)]);
    if (r % static_cast<std::size_t>(world.size) != static_cast<std::size_t>(world.rank)) continue;
    Simulation& sim = *simp;
    sim.run();
    for (const auto& w : sim.warnings()) std::fprintf(stderr, "mnav: warning: %s\n", one_line(w).c_str());
    RunResult& res = results[r];
    res.m = compute_metrics(sim.scene());
    if (out) {
      res.dir = *out + "/" + dir_name(variants[k].label) + (seeds > 1 ? "/seed-" + std::to_string(sim.seed()) : "");
      res.files = run_outputs(res.dir, sim, sc, src, true, res.m);
      if (dist::root()) {
        stage(files, res.dir, res.files);
        res.files.clear();
      }
    }
    // One process: each policy's row as soon as its last seed has run.
    if (world.size == 1 && (r + 1 == runs.size() || runs[r + 1].first != k)) rows_until(k + 1);
  }
  if (world.size > 1) {
    dist::sync();  // every rank ran its share
    dist::Pack pack;
    if (!dist::root())
      for (std::size_t r = static_cast<std::size_t>(world.rank); r < runs.size(); r += static_cast<std::size_t>(world.size)) {
        pack.u64(r);
        dist::put(pack, results[r].m);
        pack.str(results[r].dir);
        dist::put(pack, results[r].files);
      }
    const std::vector<std::string> parts = dist::gather(pack.bytes());
    dist::end_collectives();  // rank 0 writes alone from here
    if (!dist::root()) return 0;  // rank 0 prints and writes everything
    for (std::size_t q = 1; q < parts.size(); ++q) {
      dist::Unpack u(parts[q]);
      while (!u.done()) {
        const std::uint64_t r = u.u64();
        if (r >= runs.size()) throw Error("", "mpi", "a rank sent results of an unknown run");
        results[r].m = dist::get_metrics(u);
        results[r].dir = u.str();
        const dist::Files fs = dist::get_files(u);
        if (out) stage(files, results[r].dir, fs);
      }
    }
    header();
  }
  rows_until(variants.size());
  files.commit();  // every policy's outputs, or none
  if (out) std::printf("\nper-policy metrics.json, trajectories.csv and trajectories.png in %s/\n", out->c_str());
  return 0;
}

}  // namespace mnav::app
