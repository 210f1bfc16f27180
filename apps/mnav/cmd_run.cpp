// mnav run / mnav compare
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli.hpp"
#include "default_scenario.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/io.hpp"
#include "mnav/core/simulation.hpp"

namespace mnav::app {

namespace {

// Stages DIR's metrics.json, trajectories.csv and trajectories.png in
// `files` (written all or nothing when it commits).
void stage_outputs(OutputFiles& files, const std::string& dir, const Simulation& sim, const Scenario& sc,
                   const Metrics& m) {
  files.make_dir(dir, "--out");
  const std::string label = sim.policy_label();
  files.add(dir + "/metrics.json", to_json(m, sc.name, label, sim.seed()));
  files.add(dir + "/trajectories.csv", trajectory_csv(sim.trajectory()));
  char title[256];
  std::snprintf(title, sizeof title, "%s | %s | success %.2f  collision %.2f  stuck %.2f", sc.name.c_str(),
                label.c_str(), m.success_rate, m.collision_rate, m.stuck_rate);
  files.add(dir + "/trajectories.png", trajectory_png(sim.scene(), sim.trajectory(), title));
}

Scenario load_or_default(const Args& a) {
  if (a.positional().size() > 1) throw Error("", a.positional()[1], "unexpected argument (one scenario file)");
  if (a.positional().empty()) {
    Scenario s = parse_scenario(kDefaultScenario, kDefaultScenarioName);
    return s;
  }
  return load_scenario(a.positional()[0]);
}

}  // namespace

int cmd_run(const std::vector<std::string>& argv) {
  Args a(argv, {}, {"--policy", "--seed", "--out", "--threads"}, {"--param"});
  if (a.positional().empty()) throw Error("", "SCENARIO", "mnav run needs a scenario file");
  Scenario sc = load_or_default(a);
  RunOptions opt;
  opt.policy = a.get("--policy");
  opt.params = a.params();
  if (a.has("--seed")) opt.seed = static_cast<std::uint64_t>(a.get_int("--seed", 0, 0, (1LL << 62)));
  opt.threads = static_cast<std::size_t>(a.get_int("--threads", 1, 1, 256));
  const auto out = a.get("--out");
  opt.record = out.has_value();
  Simulation sim(sc, registries(), opt);
  sim.run();
  for (const auto& w : sim.warnings()) std::fprintf(stderr, "mnav: warning: %s\n", one_line(w).c_str());
  const Metrics m = compute_metrics(sim.scene());
  std::fputs(metrics_table(m, sc.name, sim.policy_label(), sim.seed()).c_str(), stdout);
  if (out) {
    OutputFiles files;
    stage_outputs(files, *out, sim, sc, m);
    files.commit();
  }
  return 0;
}

int cmd_compare(const std::vector<std::string>& argv) {
  Args a(argv, {}, {"--seed", "--out", "--threads"}, {"--policies"});
  Scenario sc = load_or_default(a);
  std::vector<std::string> policies = a.list("--policies");
  // Without --policies: every registered policy that can be built (a
  // learned one without weights is reported and skipped, not an error).
  const bool all = policies.empty();
  if (all)
    for (const auto* e : registries().policies.entries()) policies.push_back(e->name);
  const auto out = a.get("--out");
  // Every named policy is checked and built before any runs, so that a bad
  // name or parameter is refused with nothing written (issue 16).
  for (const auto& p : policies) registries().policies.at(p, "--policies");
  RunOptions base;
  if (a.has("--seed")) base.seed = static_cast<std::uint64_t>(a.get_int("--seed", 0, 0, (1LL << 62)));
  base.threads = static_cast<std::size_t>(a.get_int("--threads", 1, 1, 256));
  base.record = out.has_value();
  std::vector<std::unique_ptr<Simulation>> sims;
  std::vector<std::string> skipped(policies.size());
  OutputFiles files;  // every policy's outputs, or none
  if (out) files.make_dir(*out, "--out");
  for (std::size_t k = 0; k < policies.size(); ++k) {
    RunOptions opt = base;
    opt.policy = policies[k];
    try {
      sims.push_back(std::make_unique<Simulation>(sc, registries(), opt));
    } catch (const Error& e) {
      if (!all) throw;
      sims.push_back(nullptr);
      skipped[k] = e.message();
    }
  }
  std::printf("Comparing %zu policies on %s (%zu agents, %zu obstacles)\n\n", policies.size(),
              sc.name.c_str(), sc.agents.size(), sc.obstacles.size());
  std::printf("| policy | success | collision | stuck | extra time (s) | avg speed (m/s) | makespan (s) |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (std::size_t k = 0; k < policies.size(); ++k) {
    const std::string& p = policies[k];
    if (!sims[k]) {
      std::printf("| %s | skipped: %s |||||\n", p.c_str(), skipped[k].c_str());
      continue;
    }
    std::unique_ptr<Simulation> simp = std::move(sims[k]);
    Simulation& sim = *simp;
    sim.run();
    for (const auto& w : sim.warnings()) std::fprintf(stderr, "mnav: warning: %s\n", one_line(w).c_str());
    const Metrics m = compute_metrics(sim.scene());
    auto f = [](double v) {
      char b[32];
      if (!std::isfinite(v)) return std::string("-");
      std::snprintf(b, sizeof b, "%.3f", v);
      return std::string(b);
    };
    std::printf("| %s | %s | %s | %s | %s | %s | %s |\n", p.c_str(), f(m.success_rate).c_str(),
                f(m.collision_rate).c_str(), f(m.stuck_rate).c_str(), f(m.extra_time).c_str(),
                f(m.average_speed).c_str(), f(m.makespan).c_str());
    std::fflush(stdout);
    if (out) stage_outputs(files, *out + "/" + p, sim, sc, m);
  }
  files.commit();  // every policy's outputs, or none
  if (out) std::printf("\nper-policy metrics.json, trajectories.csv and trajectories.png in %s/\n", out->c_str());
  return 0;
}

}  // namespace mnav::app
