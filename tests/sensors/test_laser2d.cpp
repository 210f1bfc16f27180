// laser2d against brute-force ray casting written independently of the
// production code (every beam against every object), plus beam layout,
// frame stacking, normalisation and noise.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mnav/core/geometry.hpp"
#include "mnav/core/parallel.hpp"
#include "mnav/core/registry.hpp"
#include "mnav/core/rng.hpp"
#include "mnav/core/scene.hpp"
#include "mnav/sensors/laser2d.hpp"
#include "mnav/sensors/sensors.hpp"

namespace {

using mnav::AgentId;
using mnav::Scene;
using mnav::Vec2;
using mnav::sensors::Laser2D;
using mnav::sensors::LaserConfig;

constexpr double kPi = 3.14159265358979323846;

// Smallest t >= 0 with o + t u in the closed disc (c, r), or +inf.
double ray_disc(Vec2 o, Vec2 u, Vec2 c, double r) {
  const Vec2 m = o - c;  // |m + t u|^2 = r^2, |u| = 1
  const double B = mnav::dot(m, u), C = mnav::dot(m, m) - r * r;
  if (C <= 0.0) return 0.0;
  const double D = B * B - C;
  if (D < 0.0) return std::numeric_limits<double>::infinity();
  const double t = -B - std::sqrt(D);
  return t >= 0.0 ? t : std::numeric_limits<double>::infinity();
}

// Smallest t >= 0 with o + t u on the closed segment [a, b], or +inf.
double ray_segment(Vec2 o, Vec2 u, Vec2 a, Vec2 b) {
  const double inf = std::numeric_limits<double>::infinity();
  const Vec2 e = b - a, w = o - a;
  // Solve t u - s e = a - o by Cramer's rule on the 2 x 2 system.
  const double det = -u.x * e.y + u.y * e.x;
  if (det == 0.0) {
    if (w.x * e.y - w.y * e.x != 0.0) return inf;
    const double ta = mnav::dot(a - o, u), tb = mnav::dot(b - o, u);
    if (ta <= 0.0 && tb >= 0.0) return 0.0;
    if (tb <= 0.0 && ta >= 0.0) return 0.0;
    if (ta < 0.0) return inf;
    return std::min(ta, tb);
  }
  const Vec2 rhs = a - o;
  const double t = (rhs.x * -e.y + e.x * rhs.y) / det;
  const double s = (u.x * rhs.y - u.y * rhs.x) / det;
  if (t < 0.0 || s < 0.0 || s > 1.0) return inf;
  return t;
}

std::vector<double> brute_scan(const Scene& sc, AgentId i, const LaserConfig& cfg) {
  std::vector<double> out(cfg.beams);
  const Vec2 o = sc.position(i);
  for (std::uint32_t k = 0; k < cfg.beams; ++k) {
    const double rel = cfg.beams == 1 ? 0.0 : -cfg.fov / 2 + k * cfg.fov / (cfg.beams - 1);
    const double a = sc.theta()[i] + rel;
    const Vec2 u{std::cos(a), std::sin(a)};
    double best = cfg.range;
    for (AgentId j = 0; j < sc.num_agents(); ++j)
      if (j != i) best = std::min(best, ray_disc(o, u, sc.position(j), sc.radius(j)));
    for (const auto& poly : sc.obstacles())
      for (std::size_t v = 0; v < poly.size(); ++v)
        best = std::min(best, ray_segment(o, u, poly[v], poly[(v + 1) % poly.size()]));
    out[k] = best;
  }
  return out;
}

mnav::Polygon box(Vec2 c, double w, double h, double a) {
  std::vector<Vec2> v;
  for (auto [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
    const double x = sx * w / 2, y = sy * h / 2;
    v.push_back({c.x + x * std::cos(a) - y * std::sin(a), c.y + x * std::sin(a) + y * std::cos(a)});
  }
  return mnav::normalize_polygon(v, "box");
}

Scene random_scene(std::uint64_t seed, int agents, int boxes, double half) {
  mnav::Rng rng(seed, 7);
  Scene sc;
  for (int b = 0; b < boxes; ++b)
    sc.add_obstacle(box({rng.uniform(-half, half), rng.uniform(-half, half)}, rng.uniform(0.2, 2.0),
                        rng.uniform(0.1, 1.5), rng.uniform(0.0, kPi)));
  // A non-convex obstacle too.
  sc.add_obstacle(mnav::normalize_polygon({{0, 0}, {2, 0}, {2, 2}, {1.2, 0.6}, {0, 2}}, "l"));
  for (int k = 0; k < agents; ++k) {
    mnav::AgentParams p;
    p.radius = rng.uniform(0.05, 0.4);
    sc.add_agent(p, {rng.uniform(-half, half), rng.uniform(-half, half)}, rng.uniform(-kPi, kPi), {0, 0});
  }
  return sc;
}

void expect_matches_brute(const Scene& sc, const LaserConfig& cfg) {
  Laser2D laser(cfg);
  std::vector<double> r(cfg.beams);
  for (AgentId i = 0; i < sc.num_agents(); ++i) {
    laser.scan(sc, i, r);
    const auto ref = brute_scan(sc, i, cfg);
    for (std::uint32_t k = 0; k < cfg.beams; ++k)
      ASSERT_NEAR(r[k], ref[k], 1e-9) << "agent " << i << " beam " << k;
  }
}

TEST(Laser2D, MatchesBruteForceOnRandomScenes) {
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    const Scene sc = random_scene(seed, 40, 8, 6.0);
    expect_matches_brute(sc, LaserConfig{});
  }
}

TEST(Laser2D, MatchesBruteForceOtherLayouts) {
  const Scene sc = random_scene(99, 30, 10, 4.0);
  for (auto [beams, fov, range] : {std::tuple{7u, 2.0 * kPi, 3.0}, {1u, kPi, 4.0}, {360u, 2.0 * kPi, 10.0},
                                   {100u, 0.3, 2.0}, {2u, 4.0, 1.0}}) {
    LaserConfig c;
    c.beams = beams;
    c.fov = fov;
    c.range = range;
    expect_matches_brute(sc, c);
  }
}

TEST(Laser2D, BeamLayoutFirstBeamOnTheRight) {
  Laser2D laser;
  EXPECT_DOUBLE_EQ(laser.beam_angle(0), -kPi / 2);
  EXPECT_DOUBLE_EQ(laser.beam_angle(511), kPi / 2);
  // Agent at origin facing +y; another agent at (+1, 0) is on its right.
  Scene sc;
  sc.add_agent({}, {0, 0}, kPi / 2, {0, 5});
  sc.add_agent({}, {1, 0}, 0.0, {5, 5});
  std::vector<double> r(512);
  laser.scan(sc, 0, r);
  EXPECT_NEAR(r[0], 1.0 - 0.12, 1e-12);
  EXPECT_DOUBLE_EQ(r[511], 4.0);
  EXPECT_DOUBLE_EQ(r[256], 4.0);
}

TEST(Laser2D, InsideADiscReadsZero) {
  Scene sc;
  sc.add_agent({}, {0, 0}, 0.0, {5, 5});
  sc.add_agent({}, {0.1, 0}, 0.0, {5, 5});
  Laser2D laser;
  std::vector<double> r(512);
  laser.scan(sc, 0, r);
  for (double v : r) EXPECT_EQ(v, 0.0);
}

TEST(Laser2D, EdgeHitExact) {
  Scene sc;
  sc.add_obstacle(mnav::normalize_polygon({{2, -1}, {3, -1}, {3, 1}, {2, 1}}, "wall"));
  sc.add_agent({}, {0, 0}, 0.0, {0, 5});
  LaserConfig c;
  c.beams = 3;  // -90, 0, +90 degrees
  Laser2D laser(c);
  std::vector<double> r(3);
  laser.scan(sc, 0, r);
  EXPECT_DOUBLE_EQ(r[1], 2.0);
  EXPECT_DOUBLE_EQ(r[0], 4.0);
  EXPECT_DOUBLE_EQ(r[2], 4.0);
}

TEST(Laser2D, FramesStackOldestFirstAndNormalised) {
  Scene sc;
  sc.add_obstacle(mnav::normalize_polygon({{2, -1}, {3, -1}, {3, 1}, {2, 1}}, "wall"));
  sc.add_agent({}, {0, 0}, 0.0, {1.5, 0});
  LaserConfig c;
  c.beams = 3;
  c.frames = 3;
  Laser2D laser(c);
  const AgentId ids[] = {0};
  laser.reset(sc, ids);
  std::vector<float> obs(laser.size());
  ASSERT_EQ(obs.size(), 9u);
  laser.observe(sc, ids, obs);
  // After reset the first scan fills every frame.
  for (int f = 0; f < 3; ++f) {
    EXPECT_FLOAT_EQ(obs[f * 3 + 1], 0.5f);
    EXPECT_FLOAT_EQ(obs[f * 3 + 0], 1.0f);
  }
  std::vector<mnav::Action> act{mnav::Action::unicycle(1.0, 0.0)};
  sc.step(act);  // 0.1 m forward
  laser.observe(sc, ids, obs);
  EXPECT_FLOAT_EQ(obs[1], 0.5f);
  EXPECT_FLOAT_EQ(obs[4], 0.5f);
  EXPECT_NEAR(obs[7], 1.9f / 4.0f, 1e-6);
  sc.step(act);
  laser.observe(sc, ids, obs);
  EXPECT_FLOAT_EQ(obs[1], 0.5f);
  EXPECT_NEAR(obs[4], 1.9f / 4.0f, 1e-6);
  EXPECT_NEAR(obs[7], 1.8f / 4.0f, 1e-6);
  // reset starts again.
  laser.reset(sc, ids);
  laser.observe(sc, ids, obs);
  EXPECT_NEAR(obs[1], 1.8f / 4.0f, 1e-6);
  EXPECT_NEAR(obs[7], 1.8f / 4.0f, 1e-6);
}

TEST(Laser2D, BatchDoesNotDependOnOrder) {
  const Scene sc = random_scene(5, 20, 5, 4.0);
  Laser2D a, b;
  std::vector<AgentId> fwd, rev;
  for (AgentId i = 0; i < sc.num_agents(); ++i) fwd.push_back(i);
  rev.assign(fwd.rbegin(), fwd.rend());
  a.reset(sc, fwd);
  b.reset(sc, rev);
  std::vector<float> oa(a.size() * fwd.size()), ob(oa.size());
  a.observe(sc, fwd, oa);
  b.observe(sc, rev, ob);
  const std::size_t n = a.size();
  for (std::size_t k = 0; k < fwd.size(); ++k)
    for (std::size_t q = 0; q < n; ++q) ASSERT_EQ(oa[k * n + q], ob[(fwd.size() - 1 - k) * n + q]);
}

// On a pool (ConcurrentSensor::observe) the output is the serial one, bit
// for bit, step after step (the frame history included), with noise, for a
// subset of the agents in shuffled order, with an agent listed twice, and
// each scan is the brute-force one.
TEST(Laser2D, ConcurrentObserveIsTheSerialOne) {
  Scene sc = random_scene(9, 150, 12, 8.0);
  LaserConfig c;
  c.beams = 64;
  c.noise = 0.02;
  c.seed = 5;
  Laser2D serial(c), parallel(c);
  std::vector<AgentId> agents;
  for (AgentId i = 0; i < sc.num_agents(); ++i)
    if (i % 7 != 3) agents.push_back(i);
  mnav::Rng rng(9, 1);
  for (std::size_t k = agents.size(); k > 1; --k) std::swap(agents[k - 1], agents[rng.below(k)]);
  serial.reset(sc, agents);
  parallel.reset(sc, agents);
  mnav::ThreadPool pool(3);
  std::vector<mnav::Action> act(sc.num_agents());
  for (auto& a : act) a = mnav::Action::unicycle(0.3, 0.5);
  for (int step = 0; step < 4; ++step) {
    std::vector<float> a(serial.size() * agents.size()), b(a.size());
    serial.observe(sc, agents, a);
    parallel.observe(sc, agents, b, pool);
    ASSERT_EQ(a, b) << "step " << step;
    sc.step(act);
  }
  // A batch that lists an agent twice advances its history twice, as on
  // one thread.
  std::vector<AgentId> twice = agents;
  twice.push_back(agents[0]);
  std::vector<float> a(serial.size() * twice.size()), b(a.size());
  serial.observe(sc, twice, a);
  parallel.observe(sc, twice, b, pool);
  EXPECT_EQ(a, b);
  // And without noise each scan is the brute-force one.
  Laser2D exact(LaserConfig{}), exact_serial(LaserConfig{});
  const std::size_t ss = exact.size(), nb = LaserConfig{}.beams;
  std::vector<float> e(ss * agents.size());
  exact.observe(sc, agents, e, pool);
  for (std::size_t k = 0; k < agents.size(); k += 13) {
    const auto ref = brute_scan(sc, agents[k], LaserConfig{});
    for (std::size_t q = 0; q < nb; ++q)
      ASSERT_NEAR(e[k * ss + ss - nb + q], ref[q] / LaserConfig{}.range, 1e-6) << agents[k] << " " << q;
  }
}

TEST(Laser2D, NoiseIsSeededAndDeterministic) {
  const Scene sc = random_scene(3, 10, 4, 3.0);
  LaserConfig c;
  c.noise = 0.05;
  c.seed = 42;
  Laser2D a(c), b(c);
  c.seed = 43;
  Laser2D d(c);
  std::vector<double> ra(512), rb(512), rd(512), exact(512);
  a.scan(sc, 2, ra, 7);
  b.scan(sc, 2, rb, 7);
  d.scan(sc, 2, rd, 7);
  Laser2D().scan(sc, 2, exact);
  EXPECT_EQ(ra, rb);
  EXPECT_NE(ra, rd);
  EXPECT_NE(ra, exact);
  for (double v : ra) {
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 4.0);
  }
}

TEST(Laser2D, Registered) {
  mnav::Registries r;
  mnav::sensors::register_sensors(r);
  auto s = r.sensors.create("laser2d", {{"beams", "64"}, {"frames", "2"}});
  EXPECT_EQ(s->size(), 128u);
  EXPECT_THROW(r.sensors.create("laser2d", {{"range", "-1"}}), mnav::Error);
  EXPECT_THROW(r.sensors.create("laser2d", {{"beams", "0"}}), mnav::Error);
}

}  // namespace
