// Perturbation saliency (saliency.hpp) against closed forms: a function that
// reads one cell (or one beam) must light that cell only, exactly as the
// Gaussian perturbation there predicts; constant images have none; results
// repeat. And PolicyNetwork, the network it explains, against the plugin.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "mnav/core/error.hpp"
#include "mnav/core/parallel.hpp"
#include "mnav/core/rng.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/policies/observer.hpp"
#include "mnav/policies/policies.hpp"
#include "mnav/policies/policy_network.hpp"
#include "mnav/policies/saliency.hpp"

using namespace mnav;
using namespace mnav::policies;

namespace {

std::vector<float> random_image(std::size_t n, std::uint64_t seed) {
  Rng rng(seed, 0);
  std::vector<float> v(n);
  for (auto& x : v) x = static_cast<float>(std::floor(5.0 * rng.uniform()));  // codes 0..4, like a map
  return v;
}

// The oracle's blur at one cell, straight from the definition: the 2-D
// Gaussian truncated at radius ceil(4 s) in each axis, weights renormalised
// over the cells inside the image.
double blur_at(const std::vector<float>& img, int rows, int cols, int ch, int r, int c, double s) {
  const int R = static_cast<int>(std::ceil(4.0 * s));
  double sum = 0.0, norm = 0.0;
  for (int q = std::max(0, r - R); q <= std::min(rows - 1, r + R); ++q)
    for (int p = std::max(0, c - R); p <= std::min(cols - 1, c + R); ++p) {
      const double w = std::exp(-((q - r) * (q - r) + (p - c) * (p - c)) / (2.0 * s * s));
      sum += w * img[static_cast<std::size_t>((ch * rows + q) * cols + p)];
      norm += w;
    }
  return sum / norm;
}

// f reads cell `cell` of every input: outputs (a I[cell], b I[cell]).
BatchFunction reads_one(std::size_t size, std::size_t cell, float a, float b, int* calls = nullptr) {
  return [=](std::span<const float> in, std::size_t n) {
    if (calls) ++*calls;
    EXPECT_EQ(in.size(), n * size);
    std::vector<float> y;
    for (std::size_t k = 0; k < n; ++k) {
      y.push_back(a * in[k * size + cell]);
      y.push_back(b * in[k * size + cell]);
    }
    return y;
  };
}

}  // namespace

TEST(Saliency, OneCellPolicyLightsThatCellAsTheGaussianPredicts) {
  const int C = 2, H = 17, W = 23;
  const std::vector<float> img = random_image(static_cast<std::size_t>(C * H * W), 3);
  const int ch = 1, rc = 6, cc = 15;  // the cell f reads
  const std::size_t cell = static_cast<std::size_t>((ch * H + rc) * W + cc);
  SaliencyOptions o;
  o.sigma = 2.5;
  o.blur = 1.5;
  o.batch = 64;
  const float a = 0.7f, b = -2.0f;
  const Saliency s = map_saliency(reads_one(img.size(), cell, a, b), img, C, H, W, o);
  ASSERT_EQ(s.rows.size(), static_cast<std::size_t>(H));
  ASSERT_EQ(s.cols.size(), static_cast<std::size_t>(W));
  ASSERT_EQ(s.outputs, 2u);
  EXPECT_EQ(s.base[0], a * img[cell]);
  // Only the read cell's perturbation matters: phi(cell) - I(cell) =
  // M(i,j)(cell) (A(cell) - I(cell)), so S_k = 1/2 k^2 M^2 (A - I)^2.
  const double dA = blur_at(img, H, W, ch, rc, cc, o.blur) - img[cell];
  ASSERT_GT(std::fabs(dA), 0.1);  // the test means something
  double best = -1.0;
  std::size_t best_r = 0, best_c = 0;
  for (int i = 0; i < H; ++i)
    for (int j = 0; j < W; ++j) {
      const double m = std::exp(-((i - rc) * (i - rc) + (j - cc) * (j - cc)) / (2.0 * o.sigma * o.sigma));
      // phi is stored as float: allow its rounding.
      const double tol = 1e-6 * std::fabs(dA) + 1e-12;
      for (int k = 0; k < 2; ++k) {
        const double coef = k == 0 ? a : b;
        const double want = 0.5 * coef * coef * (m * dA) * (m * dA);
        const double got = s.at(static_cast<std::size_t>(i), static_cast<std::size_t>(j), static_cast<std::size_t>(k));
        EXPECT_NEAR(got, want, std::fabs(coef) * std::fabs(coef) * (m * std::fabs(dA) + tol) * tol) << i << "," << j;
      }
      if (s.at(static_cast<std::size_t>(i), static_cast<std::size_t>(j), 0) > best)
        best = s.at(static_cast<std::size_t>(i), static_cast<std::size_t>(j), 0), best_r = static_cast<std::size_t>(i),
        best_c = static_cast<std::size_t>(j);
    }
  EXPECT_EQ(best_r, static_cast<std::size_t>(rc));
  EXPECT_EQ(best_c, static_cast<std::size_t>(cc));
}

TEST(Saliency, StrideTakesTheSameCentres) {
  const int H = 12, W = 10;
  const std::vector<float> img = random_image(static_cast<std::size_t>(H * W), 5);
  SaliencyOptions o;
  o.sigma = 1.7;
  o.blur = 1.0;
  const auto f = reads_one(img.size(), 4 * W + 7, 1.0f, 3.0f);
  const Saliency all = map_saliency(f, img, 1, H, W, o);
  o.stride = 3;
  const Saliency some = map_saliency(f, img, 1, H, W, o);
  ASSERT_EQ(some.rows, (std::vector<std::uint32_t>{0, 3, 6, 9}));
  ASSERT_EQ(some.cols, (std::vector<std::uint32_t>{0, 3, 6, 9}));
  for (std::size_t a = 0; a < some.rows.size(); ++a)
    for (std::size_t b = 0; b < some.cols.size(); ++b)
      for (std::size_t k = 0; k < 2; ++k) EXPECT_EQ(some.at(a, b, k), all.at(3 * a, 3 * b, k));
}

TEST(Saliency, OneBeamPolicyLightsThatBeam) {
  // Three laser frames of 64 beams; f reads beam 40 of the newest frame.
  const int F = 3, B = 64, frame = 2, beam = 40;
  std::vector<float> scan(static_cast<std::size_t>(F * B));
  for (int k = 0; k < F * B; ++k) scan[static_cast<std::size_t>(k)] = 0.5f + 0.4f * std::sin(0.37f * k);
  const std::size_t cell = static_cast<std::size_t>(frame * B + beam);
  SaliencyOptions o;
  o.sigma = 4.0;
  o.blur = 2.0;
  o.batch = 16;
  // All three frames under one mask.
  const Saliency s = signal_saliency(reads_one(scan.size(), cell, 1.0f, 0.0f), scan, F, B, o);
  ASSERT_EQ(s.rows, std::vector<std::uint32_t>{0});
  ASSERT_EQ(s.cols.size(), static_cast<std::size_t>(B));
  const double dA = blur_at(scan, 1, B, frame, 0, beam, o.blur) - scan[cell];
  ASSERT_GT(std::fabs(dA), 0.01);
  std::size_t best = 0;
  for (int j = 0; j < B; ++j) {
    const double m = std::exp(-(j - beam) * (j - beam) / (2.0 * o.sigma * o.sigma));
    EXPECT_NEAR(s.at(0, static_cast<std::size_t>(j), 0), 0.5 * m * m * dA * dA, 1e-7 * std::fabs(dA)) << j;
    EXPECT_EQ(s.at(0, static_cast<std::size_t>(j), 1), 0.0);  // an output that ignores the input
    if (s.at(0, static_cast<std::size_t>(j), 0) > s.at(0, best, 0)) best = static_cast<std::size_t>(j);
  }
  EXPECT_EQ(best, static_cast<std::size_t>(beam));
  // One frame alone (the frames as separate signals): reading another
  // frame, the perturbation of frame 0 changes nothing.
  const std::vector<float> f0(scan.begin(), scan.begin() + B);
  const auto reads_frame2 = [&](std::span<const float> in, std::size_t n) {
    std::vector<float> y;
    for (std::size_t k = 0; k < n; ++k) {
      std::vector<float> full = scan;
      std::copy_n(in.begin() + static_cast<std::ptrdiff_t>(k * B), B, full.begin());
      y.push_back(full[cell]);
    }
    return y;
  };
  const Saliency s0 = signal_saliency(reads_frame2, f0, 1, B, o);
  for (int j = 0; j < B; ++j) EXPECT_EQ(s0.at(0, static_cast<std::size_t>(j), 0), 0.0);
}

TEST(Saliency, ConstantImageHasNoneEvenAtTheBorder) {
  // A nonlinear function of every cell; the image constant: its blur is the
  // same constant everywhere (the kernel is renormalised at the border,
  // nothing is padded in), so no perturbation changes anything.
  const int C = 2, H = 9, W = 11;
  const std::size_t size = static_cast<std::size_t>(C * H * W);
  const auto f = [&](std::span<const float> in, std::size_t n) {
    std::vector<float> y;
    for (std::size_t k = 0; k < n; ++k) {
      double acc = 0.0;
      for (std::size_t q = 0; q < size; ++q) acc += std::sin(0.1 * static_cast<double>(q)) * in[k * size + q];
      y.push_back(static_cast<float>(std::tanh(acc)));
      y.push_back(static_cast<float>(acc * acc));
    }
    return y;
  };
  SaliencyOptions o;
  o.sigma = 2.0;
  o.blur = 3.0;  // wider than the image's half: every cell is near a border
  const std::vector<float> constant(size, 2.0f);
  const Saliency s = map_saliency(f, constant, C, H, W, o);
  for (const double v : s.values) EXPECT_EQ(v, 0.0);
  const std::vector<double> blurred = gaussian_blur(constant, C, H, W, o.blur);
  for (const double v : blurred) EXPECT_NEAR(v, 2.0, 1e-14);
  // Control: a step edge is not constant, and the same f sees it.
  std::vector<float> edge = constant;
  for (int r = 0; r < H; ++r) edge[static_cast<std::size_t>(r * W)] = 4.0f;
  const Saliency e = map_saliency(f, edge, C, H, W, o);
  EXPECT_GT(*std::max_element(e.values.begin(), e.values.end()), 1e-6);
}

TEST(Saliency, DeterministicAndIndependentOfTheBatchSize) {
  const int H = 8, W = 8;
  const std::vector<float> img = random_image(static_cast<std::size_t>(H * W), 9);
  const auto f = [&](std::span<const float> in, std::size_t n) {
    std::vector<float> y;
    for (std::size_t k = 0; k < n; ++k) {
      float acc = 0.0f;
      for (std::size_t q = 0; q < img.size(); ++q) acc += static_cast<float>(q % 5) * in[k * img.size() + q];
      y.push_back(std::sin(acc));
    }
    return y;
  };
  SaliencyOptions o;
  o.sigma = 1.5;
  o.blur = 1.2;
  int calls = 0;
  const auto counted = [&](std::span<const float> in, std::size_t n) {
    ++calls;
    return f(in, n);
  };
  o.batch = 10;  // 64 centres, 9 per call: 8 calls
  const Saliency a = map_saliency(counted, img, 1, H, W, o);
  EXPECT_EQ(calls, 8);
  const Saliency b = map_saliency(f, img, 1, H, W, o);
  EXPECT_EQ(a.values, b.values);
  o.batch = 2;
  EXPECT_EQ(map_saliency(f, img, 1, H, W, o).values, a.values);
  o.batch = 1000;
  EXPECT_EQ(map_saliency(f, img, 1, H, W, o).values, a.values);
}

TEST(Saliency, RefusesBadParameters) {
  const std::vector<float> img(16, 1.0f);
  const auto f = reads_one(16, 0, 1.0f, 1.0f);
  auto field = [&](SaliencyOptions o, std::span<const float> image) {
    try {
      map_saliency(f, image, 1, 4, 4, o);
    } catch (const Error& e) {
      return e.field();
    }
    return std::string("(no error)");
  };
  SaliencyOptions o;
  o.sigma = 0.0;
  EXPECT_EQ(field(o, img), "sigma");
  o.sigma = -1.0;
  EXPECT_EQ(field(o, img), "sigma");
  o.sigma = std::nan("");
  EXPECT_EQ(field(o, img), "sigma");
  o = {};
  o.blur = 0.0;
  EXPECT_EQ(field(o, img), "blur");
  o = {};
  o.stride = 0;
  EXPECT_EQ(field(o, img), "stride");
  o = {};
  o.batch = 1;
  EXPECT_EQ(field(o, img), "batch");
  EXPECT_EQ(field({}, std::span<const float>(img).first(15)), "image");
  const auto wrong = [](std::span<const float>, std::size_t n) { return std::vector<float>(n + 1, 0.0f); };
  EXPECT_THROW(map_saliency(wrong, img, 1, 4, 4, {}), Error);
}

TEST(PolicyNetwork, MeanIsThePluginsActionOnTheObserversInput) {
  ASSERT_FALSE(default_weights("deepmnavigate").empty()) << "no shipped deepmnavigate model";
  Registries reg;
  register_policies(reg);
  const Scenario sc = generate_scenario("corridor", 8, 1);
  RunOptions opt;
  opt.policy = "deepmnavigate";
  Simulation sim(sc, reg, opt);
  for (int k = 0; k < 20; ++k) sim.step();
  const Scene& scene = sim.scene();
  std::vector<AgentId> agents;
  for (AgentId i = 0; i < scene.num_agents(); ++i)
    if (scene.status(i) == AgentStatus::Active) agents.push_back(i);
  ASSERT_FALSE(agents.empty());
  // The plugin's deterministic action without its additions: the mean.
  auto policy = reg.policies.create(
      "deepmnavigate", {{"stochastic", "false"}, {"guard", "0"}, {"goal_approach", "0"}, {"recovery_after", "0"}});
  policy->reset(scene, agents, 0);
  ThreadPool pool(1);
  std::vector<Action> actions(agents.size());
  policy->act(StepContext{scene, pool, 0}, agents, actions);

  Observer obs("deepmnavigate");
  obs.reset(scene, agents);
  std::vector<float> raw, maps;
  obs.observe(scene, agents, raw, &maps);
  const PolicyNetwork net("deepmnavigate");
  ASSERT_EQ(net.vec_size(), obs.vec_size());
  ASSERT_EQ(net.map_size(), obs.map_size());
  const std::vector<float> y = net.evaluate(raw, maps, agents.size());
  ASSERT_EQ(y.size(), agents.size() * PolicyNetwork::kOutputs);
  for (std::size_t k = 0; k < agents.size(); ++k) {
    const AgentParams& p = scene.params(agents[k]);
    // Dense here, sparse in the plugin: the same function within rounding.
    EXPECT_NEAR(actions[k].a, std::clamp(static_cast<double>(y[3 * k]), 0.0, 1.0) * p.max_speed, 1e-5) << k;
    EXPECT_NEAR(actions[k].b, std::clamp(static_cast<double>(y[3 * k + 1]), -1.0, 1.0) * p.max_angular, 1e-5) << k;
    EXPECT_TRUE(std::isfinite(y[3 * k + 2]));
  }
  // One observation alone gives its row of the batch (within rounding).
  const std::vector<float> one = net.evaluate(std::span<const float>(raw).first(obs.vec_size()),
                                              std::span<const float>(maps).first(obs.map_size()), 1);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(one[k], y[k], 1e-5);
  EXPECT_THROW(net.evaluate(raw, maps, agents.size() + 1), Error);
}
