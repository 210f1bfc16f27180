// The sparse map branch (policies/src/map_cnn.cpp) against the dense libtorch
// evaluation of the same MapBranch: outputs within 1e-4 absolute and the
// gradient of every parameter within 1e-4 relative, on maps of the benchmark
// families (global and local, with and without the motion channels, at 32,
// 64, 128 and 250 cells) and on adversarial maps (full of obstacles, robots
// on the map's edges and corners, overlapping codes, random values in every
// channel).
#include <gtest/gtest.h>

#include "mnav/baselines/baselines.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/maps/motion_map.hpp"
#include "network.hpp"

using namespace mnav;
using namespace mnav::policies;

// The worst differences seen by every comparison, printed after each test.
struct Worst : ::testing::EmptyTestEventListener {
  void OnTestEnd(const ::testing::TestInfo& t) override {
    if (std::string(t.test_suite_name()) != "SparseMapBranch" || worst_out + worst_grad == 0) return;
    std::printf("  worst |out - dense| %.3g, worst gradient relative error %.3g\n", worst_out, worst_grad);
    worst_out = worst_grad = 0;
  }
  static inline double worst_out = 0, worst_grad = 0;
};
[[maybe_unused]] const bool kWorstRegistered = [] {
  ::testing::UnitTest::GetInstance()->listeners().Append(new Worst);
  return true;
}();

namespace {

struct Diff {
  double out = 0;       // max |sparse - dense| of the outputs
  double grad = 0;      // max over parameters of max|g_s - g_d| / max|g_d|
  std::string worst;    // the parameter of `grad`
  int levels = 0;       // shared slots of the sparse plan
};

// Dense and sparse evaluation of `m` on the maps, outputs and the gradients
// of a random linear function of the outputs.
Diff compare(MapBranch& m, std::span<const SparseMap> maps, int cells, int channels, bool grads = true) {
  const MapWindow sparse = make_window(maps, cells, channels);
  const torch::Tensor dense = sparse.sparse->dense();
  Diff d;
  if (!grads) {
    torch::NoGradGuard ng;
    const auto a = m->forward(dense), b = m->forward_sparse(*sparse.sparse, false);
    d.out = (a - b).abs().max().item<double>();
    d.levels = sparse_plan_levels(*sparse.sparse);
    Worst::worst_out = std::max(Worst::worst_out, d.out);
    return d;
  }
  torch::manual_seed(99);
  auto coef = torch::randn({static_cast<int64_t>(maps.size()), 128});
  const auto a = m->forward(dense);
  const auto b = m->forward_sparse(*sparse.sparse, false);
  d.out = (a - b).abs().max().item<double>();
  d.levels = sparse_plan_levels(*sparse.sparse);
  // An output whose pre-activation is within float rounding of the ReLU's
  // kink (|pre| < 1e-6; seen once, -3e-9 dense vs +1e-8 sparse) has two
  // correct subgradients; such outputs are left out of the loss.
  const auto kink = [](const torch::Tensor& t) { return (t.detach() > 0) & (t.detach() < 1e-6); };
  coef = coef * (~(kink(a) | kink(b))).to(torch::kFloat32);
  m->zero_grad();
  (a * coef).sum().backward();
  std::vector<torch::Tensor> ga;
  for (const auto& p : m->parameters()) ga.push_back(p.grad().clone());
  m->zero_grad();
  (b * coef).sum().backward();
  std::size_t k = 0;
  for (const auto& p : m->named_parameters()) {
    const auto& g = ga[k++];
    const double scale = std::max(g.abs().max().item<double>(), 1e-12);
    const double e = (p.value().grad() - g).abs().max().item<double>() / scale;
    if (e > d.grad) d.grad = e, d.worst = p.key();
  }
  Worst::worst_out = std::max(Worst::worst_out, d.out);
  Worst::worst_grad = std::max(Worst::worst_grad, d.grad);
  return d;
}

Registries& reg() {
  static Registries r;
  static const bool once = (baselines::register_baselines(r), true);
  (void)once;
  return r;
}

// The maps of up to `count` agents of a family scene after `steps` steps of
// the straight policy (so that the robots move: the speed channel is set).
std::vector<SparseMap> scene_maps(const std::string& family, int agents, std::uint64_t seed, maps::MapConfig cfg,
                                  int count, int steps = 3) {
  RunOptions o;
  o.policy = "straight";
  Simulation sim(generate_scenario(family, agents, seed), reg(), o);
  for (int k = 0; k < steps && !sim.scene().done(); ++k) sim.step();
  maps::MotionMapEncoder enc(cfg);
  std::vector<AgentId> ids;
  const auto n = sim.scene().num_agents();
  for (AgentId i = 0; i < n && static_cast<int>(ids.size()) < count; i += std::max<AgentId>(1, n / count)) ids.push_back(i);
  std::vector<SparseMap> out(ids.size());
  enc.encode(sim.scene(), ids, out);
  return out;
}

double extent_for(maps::MapFrame f, int cells) {
  if (cells == 250) return f == maps::MapFrame::Global ? 500.0 : 250.0;  // the paper preset
  if (f == maps::MapFrame::Global) return cells <= 64 ? 32.0 : 64.0;
  return cells <= 64 ? 16.0 : 32.0;
}

constexpr double kOut = 1e-4, kGrad = 1e-4;

}  // namespace



// Every benchmark family, both frames, both channel counts, the four sizes.
TEST(SparseMapBranch, FamilyScenesEqualDense) {
  const std::vector<std::pair<std::string, int>> families{
      {"circle", 30}, {"corridor", 12}, {"room", 10}, {"random", 20}, {"evacuation", 6}};
  for (int cells : {32, 64, 128, 250}) {
    for (auto frame : {maps::MapFrame::Global, maps::MapFrame::Local}) {
      for (auto extra : {maps::MapExtra::None, maps::MapExtra::Motion}) {
        const int ch = static_cast<int>(maps::map_channels(extra));
        torch::manual_seed(static_cast<std::uint64_t>(cells * 7 + ch));
        MapBranch m(ch, cells);
        // Dense evaluation at 250 cells costs ~0.1 s per map: fewer maps there.
        const int count = cells == 250 ? 2 : cells == 128 ? 3 : 6;
        for (std::size_t f = 0; f < families.size(); ++f) {
          // At 250 cells one family per configuration (rotating), else all.
          if (cells == 250 && f != (static_cast<std::size_t>(frame) * 2 + static_cast<std::size_t>(extra)) % families.size())
            continue;
          const auto& [family, agents] = families[f];
          const auto maps = scene_maps(family, agents, 1, {frame, static_cast<std::uint32_t>(cells), extent_for(frame, cells), extra}, count);
          const Diff d = compare(m, maps, cells, ch);
          EXPECT_LE(d.out, kOut) << family << " cells " << cells << " ch " << ch << " frame " << int(frame);
          EXPECT_LE(d.grad, kGrad) << family << " cells " << cells << " ch " << ch << " frame " << int(frame) << " "
                                   << d.worst;
        }
      }
    }
  }
}

// A batch of many global maps of one scene uses the shared-scene level
// (every map differs from the shared scene by its own disc and goal), and
// still equals the dense evaluation.
TEST(SparseMapBranch, SharedSceneLevelEqualsDense) {
  for (auto extra : {maps::MapExtra::None, maps::MapExtra::Motion}) {
    const int ch = static_cast<int>(maps::map_channels(extra));
    for (int cells : {64, 250}) {
      torch::manual_seed(5 + ch);
      MapBranch m(ch, cells);
      const auto maps = scene_maps("circle", 40, 2, {maps::MapFrame::Global, static_cast<std::uint32_t>(cells),
                                                      cells == 250 ? 500.0 : 32.0, extra},
                                   cells == 250 ? 6 : 12);
      const Diff d = compare(m, maps, cells, ch);
      EXPECT_EQ(d.levels, 2) << cells;
      EXPECT_LE(d.out, kOut) << cells << " ch " << ch;
      EXPECT_LE(d.grad, kGrad) << cells << " ch " << ch << " " << d.worst;
    }
  }
}

namespace {
SparseMap synthetic(int cells, int ch, const std::vector<std::tuple<int, int, int, float>>& cells_values) {
  std::vector<std::pair<std::uint32_t, float>> e;
  for (const auto& [c, r, col, v] : cells_values)
    if (v != 0.0f && r >= 0 && col >= 0 && r < cells && col < cells && c < ch)
      e.emplace_back(static_cast<std::uint32_t>((c * cells + r) * cells + col), v);
  std::sort(e.begin(), e.end());
  e.erase(std::unique(e.begin(), e.end(), [](auto& a, auto& b) { return a.first == b.first; }), e.end());
  SparseMap m;
  m.cells = static_cast<std::uint32_t>(cells);
  m.channels = static_cast<std::uint32_t>(ch);
  m.entries = std::move(e);
  return m;
}
}  // namespace

TEST(SparseMapBranch, AdversarialMapsEqualDense) {
  for (int cells : {32, 64, 128, 250}) {
    for (int ch : {1, 4}) {
      torch::manual_seed(static_cast<std::uint64_t>(cells + ch));
      MapBranch m(ch, cells);
      std::vector<SparseMap> maps;
      const int n = cells;
      // 1. Full of obstacles (code 4 everywhere), two robots and a goal inside.
      {
        std::vector<std::tuple<int, int, int, float>> v;
        for (int r = 0; r < n; ++r)
          for (int c = 0; c < n; ++c) v.emplace_back(0, r, c, 4.0f);
        v[static_cast<std::size_t>(n / 2 * n + n / 3)] = {0, n / 2, n / 3, 1.0f};
        v[static_cast<std::size_t>(1 * n + 1)] = {0, 1, 1, 2.0f};
        v[static_cast<std::size_t>((n - 2) * n + n - 1)] = {0, n - 2, n - 1, 3.0f};
        for (int k = 1; k < ch; ++k) v.emplace_back(k, n / 2, n / 3, 0.5f * k), v.emplace_back(k, 1, 1, -0.7f);
        maps.push_back(synthetic(n, ch, v));
      }
      // 2. Robots (1, 2) and goals (3) on every edge and corner, obstacles along one border.
      {
        std::vector<std::tuple<int, int, int, float>> v{{0, 0, 0, 1}, {0, 0, n - 1, 2}, {0, n - 1, 0, 2},
                                                       {0, n - 1, n - 1, 3}, {0, 0, n / 2, 2}, {0, n / 2, 0, 3},
                                                       {0, n - 1, n / 2 + 1, 2}, {0, n / 2 - 1, n - 1, 2}};
        for (int c = 0; c < n; ++c) v.emplace_back(0, 1, c, 4.0f);
        for (int k = 1; k < ch; ++k) v.emplace_back(k, 0, 0, 1.0f), v.emplace_back(k, n - 1, n - 1, -1.0f), v.emplace_back(k, 0, n - 1, 0.3f);
        maps.push_back(synthetic(n, ch, v));
      }
      // 3. Overlapping codes: random codes 1-4 in clusters, random values in the other channels.
      {
        torch::manual_seed(static_cast<std::uint64_t>(cells * 3 + ch));
        std::vector<std::tuple<int, int, int, float>> v;
        for (int k = 0; k < 3 * n; ++k) {
          const int r = torch::randint(0, n, {1}).item<int>(), c = torch::randint(0, n, {1}).item<int>();
          for (int dr = 0; dr < 3; ++dr)
            for (int dc = 0; dc < 2; ++dc) {
              v.emplace_back(0, r + dr, c + dc, static_cast<float>(1 + torch::randint(0, 4, {1}).item<int>()));
              for (int q = 1; q < ch; ++q) v.emplace_back(q, r + dr, c + dc, torch::randn({1}).item<float>());
            }
        }
        maps.push_back(synthetic(n, ch, v));
      }
      // 4. Empty map; 5. one single robot cell in the middle.
      maps.push_back(synthetic(n, ch, {}));
      maps.push_back(synthetic(n, ch, {{0, n / 2, n / 2, 1.0f}}));
      // The full map costs a dense-sized sparse evaluation: outputs only at 250 cells.
      const Diff d = compare(m, maps, cells, ch, cells < 250);
      EXPECT_LE(d.out, kOut) << cells << " ch " << ch;
      EXPECT_LE(d.grad, kGrad) << cells << " ch " << ch << " " << d.worst;
    }
  }
  // Gradients at 250 cells on the edge / overlap maps (not the full one).
  torch::manual_seed(1);
  MapBranch m(1, 250);
  std::vector<SparseMap> maps{synthetic(250, 1, {{0, 0, 0, 1}, {0, 249, 249, 2}, {0, 0, 249, 3}, {0, 125, 0, 4}}),
                              synthetic(250, 1, {{0, 3, 3, 4}, {0, 3, 4, 1}, {0, 4, 3, 2}, {0, 4, 4, 3}})};
  const Diff d = compare(m, maps, 250, 1);
  EXPECT_LE(d.out, kOut);
  EXPECT_LE(d.grad, kGrad) << d.worst;
}

// The whole actor-critic on the sparse batch equals it on the dense batch,
// and the sparse path is what make_window gives the plugin and the trainer.
TEST(SparseMapBranch, ActorCriticUsesSparseMaps) {
  NetConfig c;
  c.network = "deepmnavigate";
  c.map_cells = 64;
  c.map_channels = 4;
  torch::manual_seed(3);
  ActorCritic net(c);
  const auto maps = scene_maps("room", 10, 0, {maps::MapFrame::Local, 64, 16.0, maps::MapExtra::Motion}, 5);
  const MapWindow w = make_window(maps, 64, 4);
  ASSERT_TRUE(w.sparse);
  ASSERT_EQ(w.batch(), 5);
  const auto vec = torch::randn({5, 3 * 512 + 4});
  torch::NoGradGuard ng;
  const auto a = net->forward(vec, w.sparse->dense()), b = net->forward(vec, w);
  EXPECT_LE((a.mean - b.mean).abs().max().item<double>(), 1e-5);
  EXPECT_LE((a.value - b.value).abs().max().item<double>(), 1e-4);
  EXPECT_TRUE(torch::equal(make_window(maps, 64, 4, false).crop, w.sparse->dense()));
}
