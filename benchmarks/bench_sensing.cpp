// Sensing cost per step: the 3-frame laser observation and the motion-
// information map of every agent, on the paper's scenes (docs/sensing.md).
// Results: BENCHMARKS.md, section "Sensing".
//
//   bench_sensing --benchmark_filter=. --benchmark_repetitions=5 \
//                 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mnav/core/policy.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/scene.hpp"
#include "mnav/maps/maps.hpp"
#include "mnav/maps/motion_map.hpp"
#include "mnav/sensors/laser2d.hpp"

namespace {

using mnav::AgentId;

// Scenes by (family, agents), built once.
const mnav::Scene& scene(const std::string& family, int agents) {
  static std::map<std::pair<std::string, int>, std::unique_ptr<mnav::Scene>> cache;
  auto& s = cache[{family, agents}];
  if (!s) s = std::make_unique<mnav::Scene>(mnav::make_scene(mnav::generate_scenario(family, agents, 0)));
  return *s;
}

std::vector<AgentId> all(const mnav::Scene& s) {
  std::vector<AgentId> ids(s.num_agents());
  for (AgentId i = 0; i < ids.size(); ++i) ids[i] = i;
  return ids;
}

const char* kFamilies[] = {"circle", "random"};
const char* kPresets[] = {"paper", "compact"};

// args: family (0 circle, 1 random), agents
void BM_Laser(benchmark::State& st) {
  const auto& s = scene(kFamilies[st.range(0)], static_cast<int>(st.range(1)));
  const auto ids = all(s);
  mnav::sensors::Laser2D laser;
  laser.reset(s, ids);
  std::vector<float> out(ids.size() * laser.size());
  for (auto _ : st) {
    laser.observe(s, ids, out);
    benchmark::DoNotOptimize(out.data());
  }
  st.counters["agents"] = static_cast<double>(ids.size());
  st.counters["us_per_agent"] = benchmark::Counter(static_cast<double>(ids.size()),
                                                   benchmark::Counter::kIsIterationInvariantRate |
                                                       benchmark::Counter::kInvert);
}

// args: family, agents, preset (0 paper, 1 compact), frame (0 global, 1 local)
void BM_Map(benchmark::State& st) {
  const auto& s = scene(kFamilies[st.range(0)], static_cast<int>(st.range(1)));
  const auto ids = all(s);
  const auto frame = st.range(3) == 0 ? mnav::maps::MapFrame::Global : mnav::maps::MapFrame::Local;
  mnav::maps::MotionMapEncoder enc(mnav::maps::map_preset(frame, kPresets[st.range(2)]));
  enc.reset(s);
  std::vector<mnav::SparseMap> maps(ids.size());
  std::size_t entries = 0;
  for (auto _ : st) {
    enc.encode(s, ids, maps);
    benchmark::DoNotOptimize(maps.data());
  }
  for (const auto& m : maps) entries += m.entries.size();
  st.counters["agents"] = static_cast<double>(ids.size());
  st.counters["cells_per_map"] = static_cast<double>(entries) / static_cast<double>(ids.size());
}

// The full observation of a step: 3-frame laser + map for every agent.
void BM_Observation(benchmark::State& st) {
  const auto& s = scene(kFamilies[st.range(0)], static_cast<int>(st.range(1)));
  const auto ids = all(s);
  const auto frame = st.range(3) == 0 ? mnav::maps::MapFrame::Global : mnav::maps::MapFrame::Local;
  mnav::sensors::Laser2D laser;
  laser.reset(s, ids);
  mnav::maps::MotionMapEncoder enc(mnav::maps::map_preset(frame, kPresets[st.range(2)]));
  enc.reset(s);
  std::vector<float> scan(ids.size() * laser.size());
  std::vector<mnav::SparseMap> maps(ids.size());
  for (auto _ : st) {
    laser.observe(s, ids, scan);
    enc.encode(s, ids, maps);
    benchmark::DoNotOptimize(scan.data());
    benchmark::DoNotOptimize(maps.data());
  }
  st.counters["agents"] = static_cast<double>(ids.size());
}

// Dense [N, 1, h, w] batch of the maps (what a CNN consumes).
void BM_Materialize(benchmark::State& st) {
  const auto& s = scene("circle", static_cast<int>(st.range(0)));
  const auto ids = all(s);
  mnav::maps::MotionMapEncoder enc(mnav::maps::map_preset(mnav::maps::MapFrame::Local, kPresets[st.range(1)]));
  std::vector<mnav::SparseMap> maps(ids.size());
  enc.encode(s, ids, maps);
  std::vector<float> dense(ids.size() * std::size_t{enc.cells()} * enc.cells());
  for (auto _ : st) {
    mnav::maps::materialize(maps, dense);
    benchmark::DoNotOptimize(dense.data());
  }
}

void scenes(benchmark::internal::Benchmark* b, bool with_map) {
  const std::vector<std::pair<int, int>> sc = {{0, 90}, {1, 50}, {0, 250}, {0, 500}, {0, 1000}};
  for (auto [f, n] : sc) {
    if (!with_map) {
      b->Args({f, n});
      continue;
    }
    for (int preset : {0, 1})
      for (int frame : {0, 1}) b->Args({f, n, preset, frame});
  }
}

BENCHMARK(BM_Laser)->ArgNames({"random", "agents"})->Apply([](auto* b) { scenes(b, false); })
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Map)->ArgNames({"random", "agents", "compact", "local"})->Apply([](auto* b) { scenes(b, true); })
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Observation)->ArgNames({"random", "agents", "compact", "local"})
    ->Apply([](auto* b) { scenes(b, true); })->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Materialize)->ArgNames({"agents", "compact"})->Args({90, 0})->Args({90, 1})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
