// Every agent's 10 nearest neighbours, as a policy asks inside act(): the
// scene's O(n) scan per query against the step's k-d tree
// (StepContext::neighbors(): one refit, then O(log n + k) per query).
// Agents uniform in a square with 10 per 16 m^2, as in a dense crowd.
#include <benchmark/benchmark.h>

#include <cmath>

#include "mnav/core/neighbors.hpp"
#include "mnav/core/rng.hpp"
#include "mnav/core/scene.hpp"

namespace {

mnav::Scene crowd(int n) {
  mnav::Rng rng(3, 0);
  const double side = std::sqrt(1.6 * n);
  mnav::Scene s;
  for (int i = 0; i < n; ++i) s.add_agent({}, {rng.uniform(0, side), rng.uniform(0, side)}, 0.0, {0, 0});
  return s;
}

void BM_NearestByScan(benchmark::State& st) {
  const mnav::Scene s = crowd(static_cast<int>(st.range(0)));
  for (auto _ : st)
    for (mnav::AgentId i = 0; i < s.num_agents(); ++i) benchmark::DoNotOptimize(s.nearest_agents(s.position(i), 10, i));
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(s.num_agents()));
}

void BM_WithinByScan(benchmark::State& st) {
  const mnav::Scene s = crowd(static_cast<int>(st.range(0)));
  for (auto _ : st)
    for (mnav::AgentId i = 0; i < s.num_agents(); ++i) benchmark::DoNotOptimize(s.agents_within(s.position(i), 2.0, i));
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(s.num_agents()));
}

// The tree is refitted every round (as once per step) and its cost counted.
void BM_NearestByIndex(benchmark::State& st) {
  const mnav::Scene s = crowd(static_cast<int>(st.range(0)));
  mnav::SceneNeighbors cache;
  std::vector<mnav::NeighborIndex::Hit> hits;
  for (auto _ : st) {
    cache.invalidate();
    const mnav::NeighborIndex& idx = cache.get(s);
    for (mnav::AgentId i = 0; i < s.num_agents(); ++i) {
      idx.nearest(s.position(i), INFINITY, 10, i, hits);
      benchmark::DoNotOptimize(hits.data());
    }
  }
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(s.num_agents()));
}

void BM_WithinByIndex(benchmark::State& st) {
  const mnav::Scene s = crowd(static_cast<int>(st.range(0)));
  mnav::SceneNeighbors cache;
  std::vector<mnav::NeighborIndex::Hit> hits;
  for (auto _ : st) {
    cache.invalidate();
    const mnav::NeighborIndex& idx = cache.get(s);
    for (mnav::AgentId i = 0; i < s.num_agents(); ++i) {
      idx.within(s.position(i), 4.0, i, hits);
      benchmark::DoNotOptimize(hits.data());
    }
  }
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(s.num_agents()));
}

}  // namespace

BENCHMARK(BM_NearestByScan)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NearestByIndex)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WithinByScan)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WithinByIndex)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
