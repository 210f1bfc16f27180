// Network shapes for both presets, local-drl -> deepmnavigate
// initialisation, weights round trip and every way a weights file can be bad.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "mnav/baselines/baselines.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/policies/policies.hpp"
#include "network.hpp"
#include "weights.hpp"

using namespace mnav;
using namespace mnav::policies;
namespace fs = std::filesystem;

namespace {

NetConfig config(const std::string& net, int cells) {
  NetConfig c;
  c.network = net;
  c.map_cells = cells;
  return c;
}

WeightsMeta meta_for(const NetConfig& c) {
  WeightsMeta m;
  m.net = c;
  m.obs.laser.beams = static_cast<std::uint32_t>(c.beams);
  m.obs.laser.frames = static_cast<std::uint32_t>(c.frames);
  m.obs.use_map = c.has_map();
  m.obs.map.cells = static_cast<std::uint32_t>(c.map_cells);
  m.obs.map.extent = 12.0;
  m.norm = RunningNorm(m.obs.vec_size());
  return m;
}

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("mnav-test-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(Networks, LocalDrlShapes) {
  ActorCritic net(config("local-drl", 0));
  auto s = torch::zeros({2, 3, 512});
  auto x = torch::relu(net->actor_scan->conv1(s));
  EXPECT_EQ(x.sizes(), (std::vector<int64_t>{2, 32, 254}));
  x = torch::relu(net->actor_scan->conv2(x));
  EXPECT_EQ(x.sizes(), (std::vector<int64_t>{2, 32, 126}));
  EXPECT_EQ(net->actor_scan->fc->weight.sizes(), (std::vector<int64_t>{256, 32 * 126}));
  EXPECT_EQ(net->actor_fc->weight.sizes(), (std::vector<int64_t>{128, 256 + 4}));
  EXPECT_EQ(net->actor_out->weight.sizes(), (std::vector<int64_t>{2, 128}));
  EXPECT_EQ(net->critic_out->weight.sizes(), (std::vector<int64_t>{1, 128}));
  auto out = net->forward(torch::zeros({5, 3 * 512 + 4}), MapWindow{});
  EXPECT_EQ(out.mean.sizes(), (std::vector<int64_t>{5, 2}));
  EXPECT_EQ(out.value.sizes(), (std::vector<int64_t>{5}));
  // v in (0, 1) by a sigmoid, w in (-1, 1) by a tanh.
  auto big = net->forward(torch::randn({64, 3 * 512 + 4}) * 100, MapWindow{}).mean;
  EXPECT_TRUE((big.select(1, 0) >= 0).all().item<bool>() && (big.select(1, 0) <= 1).all().item<bool>());
  EXPECT_TRUE((big.select(1, 1).abs() <= 1).all().item<bool>());
}

// Table I of the paper: 250 -> 125 -> 63 -> 32 cells, 8/12/20 channels,
// 20480 features into FC 128.
TEST(Networks, DeepMNavigatePaperPresetShapes) {
  ActorCritic net(config("deepmnavigate", 250));
  auto& m = *net->actor_map;
  namespace F = torch::nn::functional;
  const auto pool = F::MaxPool2dFuncOptions(3).stride(2).padding(1);
  torch::NoGradGuard ng;
  auto x = torch::zeros({1, 1, 250, 250});
  x = torch::relu(m.conv1(x));
  EXPECT_EQ(x.sizes(), (std::vector<int64_t>{1, 8, 250, 250}));
  x = F::max_pool2d(x, pool);
  EXPECT_EQ(x.sizes(), (std::vector<int64_t>{1, 8, 125, 125}));
  x = F::max_pool2d(torch::relu(m.conv2(x)), pool);
  EXPECT_EQ(x.sizes(), (std::vector<int64_t>{1, 12, 63, 63}));
  x = F::max_pool2d(torch::relu(m.conv3(x)), pool);
  EXPECT_EQ(x.sizes(), (std::vector<int64_t>{1, 20, 32, 32}));
  EXPECT_EQ(m.conv1->weight.sizes(), (std::vector<int64_t>{8, 1, 7, 7}));
  EXPECT_EQ(m.conv2->weight.sizes(), (std::vector<int64_t>{12, 8, 7, 7}));
  EXPECT_EQ(m.conv3->weight.sizes(), (std::vector<int64_t>{20, 12, 7, 7}));
  EXPECT_EQ(m.fc->weight.sizes(), (std::vector<int64_t>{128, 20480}));
  EXPECT_EQ(net->actor_fc->weight.sizes(), (std::vector<int64_t>{128, 256 + 128 + 4}));
}

TEST(Networks, CompactPresetShapes) {
  EXPECT_EQ(MapBranchImpl::pooled(48), 6);
  EXPECT_EQ(MapBranchImpl::pooled(64), 8);
  ActorCritic net(config("deepmnavigate", 48));
  EXPECT_EQ(net->actor_map->fc->weight.sizes(), (std::vector<int64_t>{128, 20 * 6 * 6}));
  auto out = net->forward(torch::zeros({3, 3 * 512 + 4}), torch::zeros({3, 1, 48, 48}));
  EXPECT_EQ(out.mean.sizes(), (std::vector<int64_t>{3, 2}));
}

// Initialised from local-drl, deepmnavigate computes local-drl's function
// whatever the map says (its map columns start at zero).
TEST(Networks, DeepMNavigateStartsAsLocalDrl) {
  torch::manual_seed(5);
  ActorCritic local(config("local-drl", 0));
  ActorCritic deep(config("deepmnavigate", 48));
  deep->init_from_local(*local);
  torch::NoGradGuard ng;
  auto vec = torch::randn({16, 3 * 512 + 4});
  auto map = torch::randint(0, 5, {16, 1, 48, 48}).to(torch::kFloat32);
  auto a = local->forward(vec, MapWindow{});
  auto b = deep->forward(vec, map);
  EXPECT_TRUE(torch::allclose(a.mean, b.mean, 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(a.value, b.value, 1e-5, 1e-5));
  EXPECT_TRUE(torch::equal(local->log_std, deep->log_std));
}

// The imitation loss by hand: -log N(label; mean, exp(log_std)^2) summed over
// the two actions, its gradient in the mean -(label - mean) / sigma^2, and in
// the log-std 1 - z^2 when it is fitted, none when it is held.
TEST(Networks, ImitationLossByHand) {
  for (bool fit_std : {true, false}) {
    auto mean = torch::tensor({{0.5f, 0.1f}}).requires_grad_(true);
    auto log_std = torch::tensor({-1.0f, -0.5f}).requires_grad_(true);
    const auto label = torch::tensor({{0.3f, 0.1f}});
    auto loss = imitation_nll(mean, log_std, label, fit_std);
    ASSERT_EQ(loss.sizes(), (std::vector<int64_t>{1}));
    const double z0 = -0.2 * std::exp(1.0), log_sqrt_2pi = 0.5 * std::log(2.0 * M_PI);
    EXPECT_NEAR(loss.item<double>(), 0.5 * z0 * z0 + (-1.0 + log_sqrt_2pi) + (-0.5 + log_sqrt_2pi), 1e-5);
    loss.sum().backward();
    EXPECT_NEAR(mean.grad()[0][0].item<double>(), 0.2 * std::exp(2.0), 1e-4);
    EXPECT_NEAR(mean.grad()[0][1].item<double>(), 0.0, 1e-6);
    if (fit_std) {
      ASSERT_TRUE(log_std.grad().defined());
      EXPECT_NEAR(log_std.grad()[0].item<double>(), 1.0 - z0 * z0, 1e-4);
      EXPECT_NEAR(log_std.grad()[1].item<double>(), 1.0, 1e-6);
    } else {
      EXPECT_FALSE(log_std.grad().defined());
    }
  }
}

TEST(Weights, RoundTripGivesIdenticalOutputs) {
  const fs::path d = temp_dir("roundtrip");
  torch::manual_seed(9);
  for (const auto& [net, cells] : {std::pair{"local-drl", 0}, std::pair{"deepmnavigate", 48}}) {
    ActorCritic a(config(net, cells));
    WeightsMeta m = meta_for(a->cfg);
    m.norm.mean[3] = 0.25;
    m.norm.var[3] = 4.0;
    const std::string pt = (d / (std::string(net) + ".pt")).string();
    save_weights(pt, a, m);
    LoadedWeights w = load_weights(pt, net);
    EXPECT_FALSE(w.meta.obs.guide);
    EXPECT_EQ(w.meta.norm.mean[3], 0.25);
    EXPECT_EQ(w.meta.norm.var[3], 4.0);
    torch::NoGradGuard ng;
    auto vec = torch::randn({8, 3 * 512 + 4});
    torch::Tensor map = cells ? torch::randint(0, 5, {8, 1, cells, cells}).to(torch::kFloat32) : torch::Tensor();
    a->eval();
    EXPECT_TRUE(torch::equal(a->forward(vec, map).mean, w.net->forward(vec, map).mean));
    EXPECT_TRUE(torch::equal(a->forward(vec, map).value, w.net->forward(vec, map).value));
    // The guide travels in the sidecar.
    m.obs.guide = true;
    m.obs.guide_clearance = 0.35;
    save_weights(pt, a, m);
    w = load_weights(pt, net);
    EXPECT_TRUE(w.meta.obs.guide);
    EXPECT_EQ(w.meta.obs.guide_clearance, 0.35);
  }
  fs::remove_all(d);
}

TEST(Weights, BadFilesAreClearErrors) {
  const fs::path d = temp_dir("badweights");
  ActorCritic a(config("local-drl", 0));
  const std::string pt = (d / "model.pt").string(), js = (d / "model.json").string();
  save_weights(pt, a, meta_for(a->cfg));
  auto expect_error = [&](const std::string& want) {
    try {
      load_weights(pt, "local-drl");
      ADD_FAILURE() << "no error, wanted: " << want;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  };
  const std::string good_pt = [&] { std::ifstream f(pt, std::ios::binary); return std::string(std::istreambuf_iterator<char>(f), {}); }();
  const std::string good_js = [&] { std::ifstream f(js); return std::string(std::istreambuf_iterator<char>(f), {}); }();
  auto write = [](const std::string& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; };

  write(pt, good_pt.substr(0, good_pt.size() / 2));
  expect_error("truncated");
  std::string flipped = good_pt;
  flipped[flipped.size() / 2] ^= 0x5A;
  write(pt, flipped);
  expect_error("corrupt weights file (hash mismatch)");
  write(pt, good_pt);
  write(js, "{ not json");
  expect_error("not valid JSON");
  write(js, good_js);
  try {
    load_weights(pt, "deepmnavigate");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("these are local-drl weights, not deepmnavigate"), std::string::npos);
  }
  // The sidecar promises another shape: the archive does not fit it.
  nlohmann::json j = nlohmann::json::parse(good_js);
  j["net"]["beams"] = 256;
  j["obs"]["laser"]["beams"] = 256;
  j["obs_norm"]["mean"] = std::vector<double>(3 * 256 + 4, 0.0);
  j["obs_norm"]["var"] = std::vector<double>(3 * 256 + 4, 1.0);
  write(js, j.dump());
  expect_error("cannot load weights");
  j = nlohmann::json::parse(good_js);
  j["obs_norm"]["var"][0] = -1.0;
  write(js, j.dump());
  expect_error("obs_norm.var");
  j = nlohmann::json::parse(good_js);
  j["obs_norm"]["count"] = -1.0;
  write(js, j.dump());
  expect_error("obs_norm.count");
  // Absurd shapes are refused before anything is allocated.
  j = nlohmann::json::parse(good_js);
  j["net"]["map_cells"] = 1000000000;
  write(js, j.dump());
  expect_error("net.map_cells");
  j["net"]["map_cells"] = 0;
  j["net"]["map_channels"] = 1000000;
  write(js, j.dump());
  expect_error("net.map_channels");
  j = nlohmann::json::parse(good_js);
  j["obs"]["guide"] = {{"kind", "potential"}, {"clearance", 0.1}};
  write(js, j.dump());
  expect_error("obs.guide.kind");
  j["obs"]["guide"] = {{"kind", "roadmap"}, {"clearance", -0.5}};
  write(js, j.dump());
  expect_error("obs.guide.clearance");
  j["obs"]["guide"] = {{"kind", "roadmap"}};
  write(js, j.dump());
  expect_error("obs.guide.clearance");
  // Integers are integers that fit (512.7 was read as 512).
  j = nlohmann::json::parse(good_js);
  j["obs"]["laser"]["beams"] = 64.7;
  write(js, j.dump());
  expect_error("obs.laser.beams: expected an integer, got 64.7");
  j = nlohmann::json::parse(good_js);
  j["model_bytes"] = static_cast<double>(j["model_bytes"].get<std::uint64_t>()) + 0.5;
  write(js, j.dump());
  expect_error("model_bytes: expected an integer");
  j = nlohmann::json::parse(good_js);
  j["obs"]["laser"]["frames"] = -3;
  write(js, j.dump());
  expect_error("obs.laser.frames: integer out of range");
  j["obs"]["laser"]["frames"] = 1LL << 40;
  write(js, j.dump());
  expect_error("obs.laser.frames: integer out of range");
  // A key given twice (nlohmann would keep the last one silently).
  const std::string dup = good_js.substr(0, good_js.rfind('}')) + ", \"network\": \"deepmnavigate\"}";
  write(js, dup);
  expect_error("network: given twice");
  fs::remove(js);
  expect_error("sidecar not found");
  fs::remove(pt);
  expect_error("weights file not found");
  fs::remove_all(d);
}

// The plugins drive robots in mnav::Simulation with one batched forward per
// step, deterministically and at any thread count.
TEST(Plugins, LearnedPoliciesRunEpisodesDeterministically) {
  const fs::path d = temp_dir("plugins");
  Registries reg;
  baselines::register_baselines(reg);
  register_policies(reg);
  torch::manual_seed(2);
  for (const auto& [net, cells] : {std::pair{"local-drl", 0}, std::pair{"deepmnavigate", 32}}) {
    ActorCritic a(config(net, cells));
    const std::string pt = (d / (std::string(net) + ".pt")).string();
    save_weights(pt, a, meta_for(a->cfg));
    Scenario s = generate_scenario("room", 5, 1);
    s.config.time_limit = 5.0;
    std::uint64_t h[2];
    for (int k = 0; k < 2; ++k) {
      RunOptions o;
      o.policy = net;
      o.params = {{"weights", pt}};
      o.threads = static_cast<std::size_t>(k + 1);
      Simulation sim(s, reg, o);
      sim.run();
      h[k] = sim.scene().state_hash();
      double moved = 0;
      for (AgentId i = 0; i < 5; ++i) moved += sim.scene().path_length(i);
      EXPECT_GT(moved, 0.1) << net;
    }
    EXPECT_EQ(h[0], h[1]) << net;
    // Sampling (the default) differs from the mean; zero noise is the mean.
    auto run = [&](std::map<std::string, std::string> extra) {
      RunOptions o;
      o.policy = net;
      o.params = {{"weights", pt}};
      o.params.insert(extra.begin(), extra.end());
      Simulation sim(s, reg, o);
      sim.run();
      return sim.scene().state_hash();
    };
    const std::uint64_t mean = run({{"stochastic", "false"}});
    EXPECT_NE(mean, h[0]) << net;
    EXPECT_EQ(run({{"noise", "0"}}), mean) << net;
    RunOptions bad;
    bad.policy = net;
    bad.params = {{"weights", (d / "nothing.pt").string()}};
    EXPECT_THROW(Simulation(s, reg, bad), Error);
  }
  fs::remove_all(d);
}

// The recovery, with a network that never drives (its speed output,
// sigmoid(-20), is 2e-9 of the top speed): the robot starts in a pocket (walls 0.1 m ahead and 0.1 m
// to either side, open behind) with its goal behind it. Without the
// recovery it never moves; with it, it turns toward the open side and drives
// out, and the guard keeps it off the walls throughout.
TEST(Plugins, RecoveryTurnsAStillRobotOutOfAPocket) {
  const fs::path d = temp_dir("recovery");
  torch::manual_seed(4);
  ActorCritic a(config("local-drl", 0));
  {
    torch::NoGradGuard ng;
    a->actor_out->weight.zero_();
    a->actor_out->bias.copy_(torch::tensor({-20.0f, 0.0f}));
  }
  const std::string pt = (d / "still.pt").string();
  save_weights(pt, a, meta_for(a->cfg));
  Registries reg;
  register_policies(reg);
  Scenario s;
  s.config.time_limit = 15.0;
  auto box = [&](double x0, double y0, double x1, double y1) {
    s.obstacles.push_back(normalize_polygon({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, "box"));
  };
  box(0.22, -0.5, 0.4, 0.5);    // ahead
  box(-1.0, 0.22, 0.22, 0.4);   // left
  box(-1.0, -0.4, 0.22, -0.22); // right
  s.agents.push_back({{0.0, 0.0}, 0.0, {-3.0, 0.0}, {}, std::nullopt});
  auto run = [&](const std::string& after) {
    RunOptions o;
    o.policy = "local-drl";
    o.params = {{"weights", pt}, {"stochastic", "false"}, {"recovery_after", after}};
    Simulation sim(s, reg, o);
    sim.run();
    return std::pair{sim.scene().path_length(0), sim.scene().status(0)};
  };
  const auto [still, still_status] = run("0");
  EXPECT_LT(still, 1e-6);
  const auto [moved, status] = run("1");
  EXPECT_GT(moved, 0.5);
  EXPECT_NE(status, AgentStatus::Collided);
  fs::remove_all(d);
}

namespace {
// Random sparse maps whose non-zero cells lie in [r0, r1) x [c0, c1).
std::vector<SparseMap> random_maps(int n, int cells, int r0, int r1, int c0, int c1, std::uint64_t seed) {
  torch::manual_seed(seed);
  std::vector<SparseMap> maps(n);
  for (auto& m : maps) {
    m.cells = cells;
    for (int r = r0; r < r1; ++r)
      for (int c = c0; c < c1; ++c)
        if (torch::rand({1}).item<float>() < 0.3f)
          m.entries.emplace_back(r * cells + c, static_cast<float>(1 + torch::randint(0, 4, {1}).item<int>()));
  }
  return maps;
}
torch::Tensor dense(const std::vector<SparseMap>& maps, int cells) {
  return make_window(maps, cells, 1, false).crop;
}
}  // namespace

// The inference max-pool is libtorch's, bit for bit: odd and even sizes,
// both paddings, -inf padding cells and NaN among the inputs.
TEST(Networks, MaxPoolEqualsLibtorchs) {
  torch::manual_seed(3);
  namespace F = torch::nn::functional;
  torch::NoGradGuard ng;
  for (int64_t h : {3, 4, 7, 16, 33})
    for (int64_t w : {3, 5, 8, 31})
      for (int pad : {0, 1}) {
        auto x = torch::randn({2, 3, h, w});
        x.index_put_({0, 1, 0, 0}, -INFINITY);
        x.index_put_({1, 2, 1, w / 2}, NAN);  // a cell every window layout reads
        const auto want = F::max_pool2d(x, F::MaxPool2dFuncOptions(3).stride(2).padding(pad));
        const auto got = max_pool_3x3s2(x, pad);
        ASSERT_EQ(got.sizes(), want.sizes()) << h << "x" << w << " pad " << pad;
        const auto nan_want = torch::isnan(want), nan_got = torch::isnan(got);
        EXPECT_TRUE(torch::equal(nan_got, nan_want)) << h << "x" << w << " pad " << pad;
        EXPECT_GT(nan_want.sum().item<int64_t>(), 0);
        EXPECT_TRUE(torch::equal(torch::where(nan_want, torch::zeros_like(want), want),
                                 torch::where(nan_got, torch::zeros_like(got), got)))
            << h << "x" << w << " pad " << pad;
      }
}

// The first layer from the non-zero cells equals libtorch's convolution
// up to float rounding: cells at the borders and corners, one and two
// channels, negative values, an empty map.
TEST(Networks, ScatteredFirstLayerEqualsTheConvolution) {
  torch::manual_seed(5);
  torch::NoGradGuard ng;
  for (int channels : {1, 2}) {
    MapBranch branch(channels, 32);
    auto map = torch::zeros({4, channels, 32, 32});
    const int64_t cells[][2] = {{0, 0}, {0, 31}, {31, 0}, {31, 31}, {16, 16}, {2, 29}, {30, 1}, {15, 3}};
    for (int64_t k = 1; k < 4; ++k)
      for (const auto& rc : cells)
        for (int c = 0; c < channels; ++c)
          map.index_put_({k, c, (rc[0] + 5 * k) % 32, (rc[1] + 3 * c) % 32}, torch::randn({}).item<float>());
    const auto want = branch->conv1(map);
    const auto got = branch->first_layer_scattered(map);
    ASSERT_EQ(got.sizes(), want.sizes());
    EXPECT_LE((got - want).abs().max().item<float>(), 1e-5f) << channels << " channels";
    // Map 0 is empty: every output is the bias.
    EXPECT_TRUE(torch::allclose(got[0], branch->conv1->bias.view({-1, 1, 1}).expand({-1, 32, 32}), 0, 0));
  }
}

// The windowed evaluation of the map branch equals the dense one, for
// windows in the middle, at the borders and corners, and its gradients do
// too (training uses it).
TEST(Networks, WindowedMapBranchEqualsDense) {
  for (int cells : {250, 48, 33}) {
    torch::manual_seed(cells);
    MapBranch m(1, cells);
    const int q = cells / 10 + 1;
    const std::vector<std::array<int, 4>> boxes{{cells / 2 - q, cells / 2 + q, cells / 2 - q, cells / 2 + q},
                                                 {0, q, 0, q},
                                                 {cells - q, cells, cells / 3, cells / 3 + 2},
                                                 {5, 6, cells - 1, cells}};
    for (const auto& b : boxes) {
      const auto maps = random_maps(3, cells, b[0], b[1], b[2], b[3], 17);
      const MapWindow w = make_crop(maps, cells);
      ASSERT_LT(w.crop.size(2), cells);
      torch::NoGradGuard ng;
      const auto a = m->forward(dense(maps, cells));
      const auto c = m->forward(w);
      EXPECT_TRUE(torch::allclose(a, c, 1e-4, 1e-5)) << cells << " max diff " << (a - c).abs().max().item<float>();
    }
    // Gradients through the windowed path match the dense ones.
    const auto maps = random_maps(2, cells, 1, 1 + q, cells / 2, cells / 2 + q, 3);
    m->zero_grad();
    m->forward(dense(maps, cells)).sum().backward();
    const auto g_dense = m->conv1->weight.grad().clone();
    m->zero_grad();
    m->forward(make_crop(maps, cells)).sum().backward();
    EXPECT_TRUE(torch::allclose(g_dense, m->conv1->weight.grad(), 1e-3, 1e-4)) << cells;
  }
  // An all-empty batch.
  MapBranch m(1, 48);
  std::vector<SparseMap> none(4);
  for (auto& s : none) s.cells = 48;
  torch::NoGradGuard ng;
  EXPECT_TRUE(torch::allclose(m->forward(dense(none, 48)), m->forward(make_crop(none, 48)), 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(m->forward(dense(none, 48)), m->forward(make_window(none, 48)), 1e-5, 1e-6));
}
