// Inference cost of the learned policies: one whole step (laser, map,
// normalisation, one batched forward for all agents, integration, collision
// check) of circle crossing with 90 robots, for local-drl and deepmnavigate
// with the compact and the paper map presets. Weights come from a one-
// iteration training run (the cost does not depend on the weights' values).
// The straight policy's step is the reference measured in the same run.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>

#include "mnav/baselines/baselines.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/policies/policies.hpp"

namespace {

namespace fs = std::filesystem;

std::string weights(const std::string& name, const std::string& net, const std::string& map) {
  const fs::path dir = fs::temp_directory_path() / ("mnav-bench-" + name);
  if (fs::exists(dir / "model.pt")) return (dir / "model.pt").string();
  fs::create_directories(dir);
  std::ofstream(dir / "cfg.yaml") << "network: " << net << "\n" << map
                                  << "envs: 1\nhorizon: 8\nppo: {epochs: 1, minibatch: 8}\n"
                                     "stages: [{iterations: 1, scenes: [{family: free, agents: 2}]}]\n";
  mnav::policies::train({(dir / "cfg.yaml").string(), dir.string(), false, 1, true});
  return (dir / "model.pt").string();
}

mnav::Registries& reg() {
  static mnav::Registries r;
  static const bool once = (mnav::baselines::register_baselines(r), mnav::policies::register_policies(r), true);
  (void)once;
  return r;
}

void run_steps(benchmark::State& st, const std::string& policy, const std::string& file) {
  const int n = static_cast<int>(st.range(0));
  mnav::Scenario sc = mnav::generate_scenario("circle", n, 0);
  sc.config.time_limit = 1e6;
  mnav::RunOptions o;
  o.policy = policy;
  if (!file.empty()) o.params = {{"weights", file}};
  auto sim = std::make_unique<mnav::Simulation>(sc, reg(), o);
  for (auto _ : st) {
    if (sim->scene().done()) {
      st.PauseTiming();
      sim = std::make_unique<mnav::Simulation>(sc, reg(), o);
      st.ResumeTiming();
    }
    benchmark::DoNotOptimize(sim->step());
  }
}

void BM_StepStraight(benchmark::State& st) { run_steps(st, "straight", ""); }
void BM_StepLocalDrl(benchmark::State& st) {
  run_steps(st, "local-drl", weights("local", "local-drl", ""));
}
void BM_StepDeepMNavigateCompact(benchmark::State& st) {
  run_steps(st, "deepmnavigate", weights("compact", "deepmnavigate", "map: {encoder: local-map, cells: 48, extent: 12}\n"));
}
void BM_StepDeepMNavigatePaperLocal(benchmark::State& st) {
  run_steps(st, "deepmnavigate", weights("paper-local", "deepmnavigate", "map: {encoder: local-map, cells: 250, extent: 250}\n"));
}
void BM_StepDeepMNavigatePaperGlobal(benchmark::State& st) {
  run_steps(st, "deepmnavigate", weights("paper-global", "deepmnavigate", "map: {encoder: global-map, cells: 250, extent: 500}\n"));
}

}  // namespace

BENCHMARK(BM_StepStraight)->Arg(90)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StepLocalDrl)->Arg(90)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StepDeepMNavigateCompact)->Arg(90)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StepDeepMNavigatePaperLocal)->Arg(90)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_StepDeepMNavigatePaperGlobal)->Arg(90)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_MAIN();
