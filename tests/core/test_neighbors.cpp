// The SDK's query helpers: the neighbour index (against the scene's O(n)
// scans), the obstacle queries (against hand-computed cases and dense
// sampling), and the step context's shared index inside a Simulation.
#include <gtest/gtest.h>

#include <algorithm>

#include <atomic>
#include <cmath>

#include "mnav/baselines/baselines.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"
#include "mnav/core/neighbors.hpp"
#include "mnav/core/parallel.hpp"
#include "mnav/core/policy.hpp"
#include "mnav/core/rng.hpp"
#include "mnav/core/simulation.hpp"

using namespace mnav;

namespace {

// Coarse coordinates so that equal distances (ties) are common.
Scene grid_scene(std::uint64_t seed, int agents, double spread) {
  Rng rng(seed, 7);
  Scene s;
  for (int i = 0; i < agents; ++i)
    s.add_agent({}, {std::round(spread * (2 * rng.uniform() - 1)), std::round(spread * (2 * rng.uniform() - 1))}, 0.0,
                {0, 0});
  return s;
}

}  // namespace

// The index answers exactly what the scene's direct scans answer, in the
// same order, for every radius, k and exclusion, removed agents included.
TEST(NeighborIndex, SameAnswersAsTheScansOfTheScene) {
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    const int n = 1 + static_cast<int>(seed * 37 % 300);
    Scene s = grid_scene(seed, n, 12.0);
    if (seed % 3 == 0)
      for (AgentId i = 0; i < s.num_agents(); i += 5) s.remove_agent(i);
    NeighborIndex idx;
    idx.build(s);
    Rng rng(seed, 8);
    for (int q = 0; q < 60; ++q) {
      const Vec2 p{std::round(30 * rng.uniform() - 15), std::round(30 * rng.uniform() - 15)};
      const double r = q % 10 == 0 ? 0.0 : std::round(10 * rng.uniform());
      const std::optional<AgentId> ex =
          q % 2 ? std::optional<AgentId>(static_cast<AgentId>(rng.uniform() * n)) : std::nullopt;
      EXPECT_EQ(idx.agents_within(p, r, ex), s.agents_within(p, r, ex)) << seed << " " << q;
      const std::size_t k = q % 7 == 0 ? 1000 : static_cast<std::size_t>(q % 13);
      EXPECT_EQ(idx.nearest_agents(p, k, ex), s.nearest_agents(p, k, ex)) << seed << " " << q;
    }
  }
  NeighborIndex empty;
  EXPECT_TRUE(empty.agents_within({0, 0}, 5).empty());
  EXPECT_TRUE(empty.nearest_agents({0, 0}, 5).empty());
  EXPECT_THROW(empty.agents_within({NAN, 0}, 1), Error);
  EXPECT_THROW(empty.agents_within({0, 0}, -1), Error);
}

// close_pairs: every pair within the distance (ties at exactly the distance
// included: the coordinates are integers), each once, however the leaves
// are split into ranges, on a fresh and on a refitted tree, removed agents
// left out; against all pairs.
TEST(NeighborIndex, ClosePairsAreEveryPairOnce) {
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    const std::size_t n = 1 + seed * 53 % 700;
    Rng rng(seed, 11);
    std::vector<double> x(n), y(n);
    std::vector<AgentStatus> status(n, AgentStatus::Active);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = std::round(40 * rng.uniform() - 20);
      y[i] = std::round(40 * rng.uniform() - 20);
      if (seed % 2 == 0 && i % 7 == 1) status[i] = AgentStatus::Removed;
    }
    NeighborIndex idx;
    idx.build(x, y, status);
    for (int round = 0; round < 2; ++round) {
      const double d2 = static_cast<double>(seed % 4 + 1);
      std::vector<std::pair<std::uint32_t, std::uint32_t>> want;
      for (std::uint32_t i = 0; i < n; ++i)
        for (std::uint32_t j = i + 1; j < n; ++j) {
          if (status[i] == AgentStatus::Removed || status[j] == AgentStatus::Removed) continue;
          const double dx = x[j] - x[i], dy = y[j] - y[i];
          if (dx * dx + dy * dy <= d2) want.emplace_back(i, j);
        }
      EXPECT_FALSE(n > 100 && want.empty());
      for (std::size_t split : {std::size_t{1}, std::size_t{3}, idx.leaves() + 1}) {
        std::vector<std::pair<std::uint32_t, std::uint32_t>> got;
        for (std::size_t b = 0; b < idx.leaves(); b += split) idx.close_pairs(d2, b, b + split, got);
        std::sort(got.begin(), got.end());
        EXPECT_EQ(got, want) << "seed " << seed << " round " << round << " split " << split;
      }
      // Move a third of the points and refit (the boxes are refitted, not rebuilt).
      for (std::size_t i = 0; i < n; i += 3) x[i] += 1.0;
      idx.update(x, y, status);
    }
  }
}

// Built and refitted on a pool's threads, the tree is the one built on one:
// close_pairs, whose order follows the tree's leaves and points, gives the
// same list in the same order, and the nearest neighbours are the same.
TEST(NeighborIndex, BuiltOnSeveralThreadsIsTheSameTree) {
  Rng rng(5, 1);
  const std::size_t n = 30000;
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = 100 * rng.uniform();
    y[i] = 100 * rng.uniform();
  }
  std::vector<AgentStatus> status(n, AgentStatus::Active);
  status[17] = AgentStatus::Removed;
  ThreadPool two(2), three(3);
  NeighborIndex one_t, two_t, three_t;
  auto same = [&](const char* when) {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> a, b, c;
    one_t.close_pairs(0.05, 0, one_t.leaves(), a);
    two_t.close_pairs(0.05, 0, two_t.leaves(), b);
    three_t.close_pairs(0.05, 0, three_t.leaves(), c);
    EXPECT_GT(a.size(), 100u) << when;
    EXPECT_EQ(a, b) << when;
    EXPECT_EQ(a, c) << when;
    for (int q = 0; q < 50; ++q) {
      const Vec2 p{100 * rng.uniform(), 100 * rng.uniform()};
      const auto want = one_t.nearest_agents(p, 12);
      EXPECT_EQ(two_t.nearest_agents(p, 12), want) << when;
      EXPECT_EQ(three_t.nearest_agents(p, 12), want) << when;
    }
  };
  one_t.build(x, y, status);
  two_t.build(x, y, status, &two);
  three_t.build(x, y, status, &three);
  same("built");
  for (int step = 0; step < 10; ++step) {  // refits, and a rebuild on the 8th
    for (std::size_t i = 0; i < n; ++i) x[i] += 0.3 * (rng.uniform() - 0.5);
    one_t.update(x, y, status);
    two_t.update(x, y, status, &two);
    three_t.update(x, y, status, &three);
    same(("update " + std::to_string(step)).c_str());
  }
}

// Refitting moved points (and the periodic rebuild) changes no answer.
TEST(NeighborIndex, RefitGivesTheAnswersOfAFreshBuild) {
  Scene s = grid_scene(3, 200, 10.0);
  NeighborIndex refit;
  refit.build(s);
  std::vector<Action> a(s.num_agents());
  Rng rng(3, 9);
  for (int step = 0; step < 20; ++step) {
    for (auto& x : a) x = Action::unicycle(rng.uniform(), 2 * rng.uniform() - 1);
    s.step(a);
    refit.update(s.px(), s.py(), s.status());
    NeighborIndex fresh;
    fresh.build(s);
    for (int q = 0; q < 20; ++q) {
      const Vec2 p{20 * rng.uniform() - 10, 20 * rng.uniform() - 10};
      EXPECT_EQ(refit.nearest_agents(p, 10), fresh.nearest_agents(p, 10));
      EXPECT_EQ(refit.agents_within(p, 2.0), s.agents_within(p, 2.0));
    }
  }
}

// The cached query answers what brute force over all points answers (the
// k nearest below range2, ties by id), whatever the cache last held: queries
// from each agent's own position in id order (leaf by leaf, as ORCA asks),
// in a random order, from a point off its leaf, with a range beyond the
// cache's reach, after refits and rebuilds, and alternating between two
// indices that share one cache.
TEST(NeighborIndex, CachedNearestIsBruteForce) {
  Scene s = grid_scene(5, 400, 9.0);  // integer coordinates: many ties
  Scene t = grid_scene(6, 300, 9.0);
  NeighborIndex a, b;
  a.build(s);
  b.build(t);
  std::vector<Action> act(s.num_agents()), act_t(t.num_agents());
  Rng rng(5, 11);
  NeighborIndex::NearestCache cache;
  std::vector<NeighborIndex::Hit> got, want;
  auto brute = [](const Scene& sc, Vec2 p, double range2, std::size_t k, AgentId self) {
    std::vector<NeighborIndex::Hit> all;
    for (AgentId j = 0; j < sc.num_agents(); ++j) {
      if (j == self) continue;
      const double dx = sc.px()[j] - p.x, dy = sc.py()[j] - p.y, d2 = dx * dx + dy * dy;
      if (d2 < range2) all.emplace_back(d2, j);
    }
    std::sort(all.begin(), all.end());
    if (all.size() > k) all.resize(k);
    return all;
  };
  std::size_t checked = 0;
  for (int step = 0; step < 12; ++step) {
    for (auto& x : act) x = Action::unicycle(rng.uniform(), 2 * rng.uniform() - 1);
    for (auto& x : act_t) x = Action::unicycle(rng.uniform(), 2 * rng.uniform() - 1);
    s.step(act);
    t.step(act_t);
    a.update(s.px(), s.py(), s.status());
    b.update(t.px(), t.py(), t.status());
    cache.reach2 = step % 3 == 2 ? 4.0 : 9.0;
    for (AgentId i = 0; i < s.num_agents(); ++i) {
      const bool shuffled = step % 2 == 1;
      const AgentId q = shuffled ? static_cast<AgentId>(rng.below(s.num_agents())) : i;
      const bool from_t = shuffled && q < t.num_agents() && i % 5 == 0;
      const Scene& sc = from_t ? t : s;
      const NeighborIndex& idx = from_t ? b : a;
      Vec2 p{sc.px()[q], sc.py()[q]};
      if (i % 17 == 0) p = p + Vec2{3.0, -2.0};  // off the agent's leaf
      const double range2 = i % 11 == 0 ? 16.0 : (i % 3 == 0 ? 2.0 : 9.0);
      const std::size_t k = 1 + i % 12;
      idx.nearest(p, range2, k, q, got, cache);
      want = brute(sc, p, range2, k, q);
      ASSERT_EQ(got, want) << "step " << step << " query " << i;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 12u * 400u);
}

// Obstacle queries by hand: a unit square from (0,0) to (1,1).
TEST(ObstacleQueries, ByHand) {
  const Polygon sq = normalize_polygon({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, "t");
  ObstaclePoint c = closest_boundary_point({0.5, -2.0}, sq);  // below the bottom edge
  EXPECT_DOUBLE_EQ(c.distance, 2.0);
  EXPECT_DOUBLE_EQ(c.point.x, 0.5);
  EXPECT_DOUBLE_EQ(c.point.y, 0.0);
  EXPECT_DOUBLE_EQ(c.normal.y, -1.0);
  c = closest_boundary_point({4.0, 5.0}, sq);  // beyond the corner (1,1): 3-4-5
  EXPECT_DOUBLE_EQ(c.distance, 5.0);
  EXPECT_DOUBLE_EQ(c.normal.x, 0.6);
  EXPECT_DOUBLE_EQ(c.normal.y, 0.8);
  c = closest_boundary_point({0.75, 0.5}, sq);  // inside, 0.25 from the right edge
  EXPECT_DOUBLE_EQ(c.distance, -0.25);
  EXPECT_DOUBLE_EQ(c.point.x, 1.0);
  EXPECT_DOUBLE_EQ(c.normal.x, 1.0);  // outward, towards the nearest way out
  c = closest_boundary_point({0.5, 1.0}, sq);  // on the top edge
  EXPECT_EQ(c.distance, 0.0);
  EXPECT_DOUBLE_EQ(c.normal.y, 1.0);
  EXPECT_DOUBLE_EQ(disc_signed_distance({3, 0.5}, 0.5, sq), 1.5);
  EXPECT_DOUBLE_EQ(disc_signed_distance({1.25, 0.5}, 0.5, sq), -0.25);

  Scene s;
  s.add_obstacle(sq);
  s.add_obstacle(normalize_polygon({{5, 0}, {6, 0}, {6, 1}, {5, 1}}, "t"));
  auto o = s.closest_obstacle({4.5, 0.5});
  ASSERT_TRUE(o);
  EXPECT_EQ(o->obstacle, 1u);
  EXPECT_DOUBLE_EQ(o->distance, 0.5);
  EXPECT_FALSE(s.closest_obstacle({4.5, 0.5}, 0.4));
  EXPECT_DOUBLE_EQ(s.obstacle_clearance({3.0, 0.5}, 0.5), 1.5);
  EXPECT_FALSE(Scene().closest_obstacle({0, 0}));
  EXPECT_EQ(Scene().obstacle_clearance({0, 0}, 1.0), INFINITY);
  EXPECT_THROW(s.closest_obstacle({NAN, 0}), Error);
}

// Against dense sampling of the boundary: no sample is nearer than the
// answer, the answer's point is on the boundary, the sign is the
// containment, and the normal points from the solid to the free side.
TEST(ObstacleQueries, MatchSampledBoundary) {
  const Polygon poly = normalize_polygon({{0, 0}, {4, 0}, {4, 3}, {2, 1}, {0, 3}}, "t");  // non-convex
  Rng rng(11, 1);
  for (int q = 0; q < 300; ++q) {
    const Vec2 p{8 * rng.uniform() - 2, 7 * rng.uniform() - 2};
    const ObstaclePoint c = closest_boundary_point(p, poly);
    double best = INFINITY;
    for (std::size_t e = 0; e < poly.size(); ++e) {
      const Vec2 a = poly[e], b = poly[(e + 1) % poly.size()];
      for (int t = 0; t <= 2000; ++t) best = std::min(best, norm(p - (a + (b - a) * (t / 2000.0))));
    }
    EXPECT_LE(std::abs(c.distance), best + 1e-12);
    EXPECT_GE(std::abs(c.distance), best - 3e-3);  // the samples are 2.5e-3 m apart at most
    EXPECT_NEAR(std::sqrt(dist2_point_boundary(c.point, poly)), 0.0, 1e-12);
    EXPECT_EQ(c.distance < 0, point_in_polygon(p, poly) && c.distance != 0);
    EXPECT_NEAR(norm(c.normal), 1.0, 1e-12);
    // A small step along the normal from the boundary point leaves the solid.
    EXPECT_FALSE(point_in_polygon(c.point + c.normal * 1e-6, poly)) << p.x << " " << p.y;
  }
}

// A context made by hand uses the scene's own index, or the one it is
// given; either serves every thread of a parallel_for the same tree, and
// goes stale by itself when an agent moves.
TEST(StepContextNeighbors, SharedAcrossThreadsAndRefreshed) {
  Scene s = grid_scene(5, 400, 15.0);
  ThreadPool pool(4);
  SceneNeighbors cache;
  for (SceneNeighbors* given : {static_cast<SceneNeighbors*>(nullptr), &cache}) {
    const StepContext ctx{s, pool, 0, given};
    std::vector<std::vector<AgentId>> got(s.num_agents());
    pool.parallel_for(s.num_agents(), [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i)
        got[i] = ctx.neighbors().nearest_agents(s.position(static_cast<AgentId>(i)), 6, static_cast<AgentId>(i));
    });
    for (AgentId i = 0; i < s.num_agents(); ++i) EXPECT_EQ(got[i], s.nearest_agents(s.position(i), 6, i));
    // Moved, and no one told the index: it refits at the next question.
    const Vec2 away{100.0 + (given ? 50.0 : 0.0), 100.0};
    s.set_pose(0, away, 0.0);
    EXPECT_EQ(ctx.neighbors().nearest_agents(away, 1), std::vector<AgentId>{0});
    // Removed: left out at once.
    s.remove_agent(given ? 2 : 1);
    EXPECT_EQ(ctx.neighbors().size(), s.num_agents() - (given ? 2 : 1));
  }
  // Two scenes of the same agents never share a revision.
  Scene a = grid_scene(5, 400, 15.0), b = grid_scene(5, 400, 15.0);
  EXPECT_NE(a.revision(), b.revision());
}

namespace {

// Checks at every step that the context's index matches the scene's scan.
std::atomic<int> g_checked{0}, g_wrong{0};
struct Checker final : Policy {
  void act(const StepContext& ctx, std::span<const AgentId> agents, std::span<Action> actions) override {
    for (std::size_t k = 0; k < agents.size(); ++k) {
      const Vec2 p = ctx.scene.position(agents[k]);
      if (ctx.neighbors().nearest_agents(p, 3, agents[k]) != ctx.scene.nearest_agents(p, 3, agents[k])) ++g_wrong;
      ++g_checked;
      const Vec2 d = ctx.scene.goal(agents[k]) - p;
      actions[k] = Action::velocity(d * std::min(1.0, 1.0 / std::max(norm(d), 1e-9)));
    }
  }
};

}  // namespace

// Inside a Simulation, with a second policy group asking too and a live
// move between steps, the index is the one of the step's state.
TEST(StepContextNeighbors, FreshAtEveryStepOfASimulation) {
  Registries r;
  baselines::register_baselines(r);
  r.policies.add({"checker", "compares the index with the scan", {},
                  [](const Params&) -> std::unique_ptr<Policy> { return std::make_unique<Checker>(); }});
  Scenario sc;
  sc.robot.kinematics = Kinematics::Holonomic;
  sc.policy = {"checker", {}};
  sc.config.time_limit = 30.0;
  for (int i = 0; i < 12; ++i) {
    const double a = 2 * 3.14159265358979 * i / 12;
    sc.agents.push_back({{4 * std::cos(a), 4 * std::sin(a)}, 0.0, {-4 * std::cos(a), -4 * std::sin(a)}, sc.robot,
                         i % 3 ? std::optional<PolicySpec>() : std::optional<PolicySpec>(PolicySpec{"orca", {}})});
  }
  g_checked = g_wrong = 0;
  Simulation sim(sc, r);
  for (int t = 0; t < 40 && !sim.scene().done(); ++t) {
    if (t == 10) sim.set_pose(1, {0.0, 9.0}, 0.0);
    sim.step();
  }
  EXPECT_GT(g_checked.load(), 100);
  EXPECT_EQ(g_wrong.load(), 0);
}
