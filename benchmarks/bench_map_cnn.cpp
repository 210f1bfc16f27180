// The map branch alone: dense libtorch, the windowed evaluation
// and the sparse evaluation (policies/src/map_cnn.cpp) of the same MapBranch
// on the same maps, in one run, libtorch on one thread.
//
//   BM_Forward/<method>/<map>/<snapshot>: inference, the maps of every agent
//     of a 90-robot circle step (generate_scenario("circle", 90, 0)) at the
//     initial state (0: symmetric, all local maps equal) and at step 30 (3),
//     no gradient; the index plan is built inside the timing.
//   BM_Train/<method>/<map>: a training minibatch, forward + backward of
//     sum(out) (gradients of every parameter), over maps of the same scene
//     at 12 different steps (so no shared scene: every map is separate).
//     Dense at 250 cells runs a 64-map minibatch (1024 would take minutes);
//     compare per map (the `maps` counter).
//
// Maps: global-250 (paper global preset, 500 m), local-250 (paper local,
// 250 m), local-32/64/128 (0.5 m cells: 16, 32, 64 m).
//
// Links the policies module's objects directly (private headers).
#include <benchmark/benchmark.h>

#include "mnav/baselines/baselines.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/maps/motion_map.hpp"
#include "network.hpp"
#include "observation.hpp"

namespace {

using namespace mnav;
using namespace mnav::policies;

struct MapKind {
  const char* name;
  maps::MapFrame frame;
  int cells;
  double extent;
};
const MapKind kKinds[] = {{"global-250", maps::MapFrame::Global, 250, 500.0},
                          {"local-250", maps::MapFrame::Local, 250, 250.0},
                          {"local-32", maps::MapFrame::Local, 32, 16.0},
                          {"local-64", maps::MapFrame::Local, 64, 32.0},
                          {"local-128", maps::MapFrame::Local, 128, 64.0}};

Registries& reg() {
  static Registries r;
  static const bool r_once = [](Registries& x) {
    baselines::register_baselines(x);
    return true;
  }(r);
  (void)r_once;
  return r;
}

// Every agent's map at each of `steps` steps (0, 10, 20, ...) of 90-robot circle under `straight`.
std::vector<SparseMap> circle_maps(const MapKind& k, int steps) {
  RunOptions o;
  o.policy = "straight";
  Simulation sim(generate_scenario("circle", 90, 0), reg(), o);
  maps::MotionMapEncoder enc({k.frame, static_cast<std::uint32_t>(k.cells), k.extent});
  std::vector<SparseMap> all;
  for (int s = 0; s < steps; ++s) {
    std::vector<AgentId> ids;
    for (AgentId i = 0; i < sim.scene().num_agents(); ++i) ids.push_back(i);
    std::vector<SparseMap> out(ids.size());
    enc.encode(sim.scene(), ids, out);
    all.insert(all.end(), out.begin(), out.end());
    for (int q = 0; q < 10; ++q) sim.step();
  }
  return all;
}

// auto: make_window()'s batch, what the plugin and the trainer use (the
// cheapest exact method by estimate); sparse: forward_sparse() forced.
enum Method { Dense = 0, Window = 1, Auto = 2, Sparse = 3 };
const char* kMethod[] = {"dense", "window", "auto", "sparse"};

torch::Tensor run(MapBranch& net, Method m, const MapWindow& w) {
  return m == Sparse ? net->forward_sparse(*w.sparse, false) : net->forward(w);
}

MapWindow input(Method m, std::span<const SparseMap> maps, int cells) {
  if (m == Dense) return make_window(maps, cells, 1, false);
  if (m == Window) return make_crop(maps, cells);  // Auto, Sparse: the sparse batch
  return make_window(maps, cells);
}

void BM_Forward(benchmark::State& st) {
  tune_allocator();  // as the plugin and the trainer do
  torch::set_num_threads(1);
  const auto method = static_cast<Method>(st.range(0));
  const MapKind& k = kKinds[st.range(1)];
  // Snapshot 0: the initial state (symmetric: every local map is the same);
  // snapshot 3: step 30, robots moving toward the centre.
  const int snap = static_cast<int>(st.range(2));
  auto all = circle_maps(k, snap + 1);
  const std::vector<SparseMap> maps(all.end() - 90, all.end());
  torch::manual_seed(0);
  MapBranch net(1, k.cells);
  torch::NoGradGuard ng;
  for (auto _ : st) {
    const MapWindow w = input(method, maps, k.cells);
    benchmark::DoNotOptimize(run(net, method, w).data_ptr<float>());
  }
  st.SetLabel(std::string(kMethod[method]) + " " + k.name + " step " + std::to_string(10 * snap));
  st.counters["maps"] = static_cast<double>(maps.size());
}

void BM_Train(benchmark::State& st) {
  tune_allocator();
  torch::set_num_threads(1);
  const auto method = static_cast<Method>(st.range(0));
  const MapKind& k = kKinds[st.range(1)];
  auto maps = circle_maps(k, 12);
  const std::size_t batch = method == Dense && k.cells == 250 ? 64 : 1024;
  maps.resize(std::min(maps.size(), batch));
  torch::manual_seed(0);
  MapBranch net(1, k.cells);
  for (auto _ : st) {
    const MapWindow w = input(method, maps, k.cells);
    net->zero_grad();
    run(net, method, w).sum().backward();
    benchmark::DoNotOptimize(net->conv1->weight.grad().data_ptr<float>());
  }
  st.SetLabel(std::string(kMethod[method]) + " " + k.name);
  st.counters["maps"] = static_cast<double>(maps.size());
}

void forward_args(benchmark::internal::Benchmark* b) {
  for (int snap : {0, 3})
    for (int k = 0; k < 5; ++k)
      for (int m = 0; m < 4; ++m) b->Args({m, k, snap});
}
void train_args(benchmark::internal::Benchmark* b) {
  for (int k = 0; k < 5; ++k)
    for (int m = 0; m < 4; ++m) b->Args({m, k});
}

}  // namespace

BENCHMARK(BM_Forward)->Apply(forward_args)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(BM_Train)->Apply(train_args)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK_MAIN();
