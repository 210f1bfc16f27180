// The bare step: integration + FCL collision check + termination, no
// sensors, no policy. Agents sit on a 2 m grid and drive circles of radius
// 0.6 m, so all stay active and none collide: the cost is the honest
// steady-state cost of a step. Reported per agent-step; it must stay flat
// from 100 to 10 000 agents (no all-pairs loops). The brute-force all-pairs
// contact check is the reference that shows what quadratic would cost.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "mnav/core/scene.hpp"

namespace {

mnav::Scene grid_scene(int n) {
  mnav::SceneConfig c;
  c.time_limit = 1e9;
  mnav::Scene s(c);
  const int side = static_cast<int>(std::ceil(std::sqrt(n)));
  for (int i = 0; i < n; ++i) {
    const double x = 2.0 * (i % side), y = 2.0 * (i / side);
    s.add_agent({}, {x, y}, 0.0, {x + 1000.0, y});
  }
  return s;
}

void BM_BareStep(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  mnav::Scene s = grid_scene(n);
  std::vector<mnav::Action> a(n, mnav::Action::unicycle(0.3, 0.5));
  s.step(a);  // build the collision world outside the timing
  for (auto _ : st) {
    auto r = s.step(a);
    benchmark::DoNotOptimize(r);
  }
  if (s.active_count() != static_cast<std::size_t>(n)) st.SkipWithError("agents collided");
  st.counters["ns_per_agent_step"] = benchmark::Counter(
      static_cast<double>(st.iterations()) * n, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_BareStep)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

// Reference: all pairs, exact distance test.
void BM_BruteForceContacts(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  mnav::Scene s = grid_scene(n);
  for (auto _ : st) {
    std::size_t hits = 0;
    const auto px = s.px(), py = s.py();
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        const double dx = px[i] - px[j], dy = py[i] - py[j], r = s.radius(i) + s.radius(j);
        hits += dx * dx + dy * dy <= r * r;
      }
    benchmark::DoNotOptimize(hits);
  }
  st.counters["ns_per_agent_step"] = benchmark::Counter(
      static_cast<double>(st.iterations()) * n, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_BruteForceContacts)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
