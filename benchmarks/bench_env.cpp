// The multi-agent environment step driven from C++: integrate
// every robot and sense every robot's laser observation
// (mnav::policies::Environment, local-drl's observation), the reference
// for the Python parallel_env's step. Fixed commands (v = 0.6 m/s, w = 0.2
// rad/s) from a fresh circle scene, restarted every 50 steps (restarts not
// timed), as benchmarks/python/bench_parallel_env.py does through Python.
// Results: BENCHMARKS.md, section "Python".
//
//   bench_env --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <vector>

#include "mnav/core/scenario.hpp"
#include "mnav/policies/environment.hpp"

namespace {

constexpr int kEpisodeSteps = 50;

// args: agents
void BM_EnvironmentStep(benchmark::State& st) {
  const mnav::Scenario sc = mnav::generate_scenario("circle", static_cast<int>(st.range(0)), 0);
  mnav::policies::Environment env({});
  env.reset(sc);
  const std::size_t n = env.num_agents();
  const std::vector<mnav::Action> actions(n, mnav::Action::unicycle(0.6, 0.2));
  std::vector<float> rewards(n);
  int k = 0;
  for (auto _ : st) {
    if (k == kEpisodeSteps) {
      st.PauseTiming();
      env.reset(sc);
      k = 0;
      st.ResumeTiming();
    }
    env.step(actions, rewards);
    benchmark::DoNotOptimize(env.raw().data());
    ++k;
  }
  st.counters["agents"] = static_cast<double>(n);
}

}  // namespace

BENCHMARK(BM_EnvironmentStep)->Arg(90)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
