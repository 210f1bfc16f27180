// Kinematics, termination and collision checks against hand computations
// and a brute-force all-pairs oracle.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"
#include "mnav/core/parallel.hpp"
#include "mnav/core/rng.hpp"
#include "mnav/core/scene.hpp"

using namespace mnav;

TEST(Scene, DifferentialStraightStep) {
  Scene s;
  s.add_agent({}, {0, 0}, 0.0, {10, 0});
  std::vector<Action> a{Action::unicycle(1.0, 0.0)};
  s.step(a);
  EXPECT_DOUBLE_EQ(s.px()[0], 0.1);
  EXPECT_DOUBLE_EQ(s.py()[0], 0.0);
  EXPECT_DOUBLE_EQ(s.path_length(0), 0.1);
}

TEST(Scene, DifferentialArcIsExact) {
  // v = 0.5, w = 0.5: a circle of radius 1. After pi / (w dt) steps the
  // robot has turned by pi and sits at (0, 2) from (0, 0) heading +x.
  SceneConfig c;
  c.dt = 0.1;
  c.time_limit = 1e3;
  Scene s(c);
  s.add_agent({}, {0, 0}, 0.0, {50, 50});
  const int steps = 20;  // 20 steps: 1 rad turned
  std::vector<Action> a{Action::unicycle(0.5, 0.5)};
  for (int k = 0; k < steps; ++k) s.step(a);
  EXPECT_NEAR(s.px()[0], std::sin(1.0), 1e-12);
  EXPECT_NEAR(s.py()[0], 1.0 - std::cos(1.0), 1e-12);
  EXPECT_NEAR(s.theta()[0], 1.0, 1e-12);
}

TEST(Scene, CommandsAreClippedAndNanIsZero) {
  Scene s;
  AgentParams p;
  p.max_speed = 0.5;
  p.max_angular = 0.2;
  s.add_agent(p, {0, 0}, 0.0, {10, 0});
  s.add_agent(p, {0, 5}, 0.0, {10, 5});
  std::vector<Action> a{Action::unicycle(3.0, -9.0), Action::unicycle(NAN, NAN)};
  s.step(a);
  EXPECT_DOUBLE_EQ(s.v()[0], 0.5);
  EXPECT_DOUBLE_EQ(s.w()[0], -0.2);
  EXPECT_DOUBLE_EQ(s.px()[1], 0.0);
  // Backward commands are clipped to v = 0 for differential robots.
  std::vector<Action> back{Action::unicycle(-1.0, 0.0), Action::unicycle(-1.0, 0.0)};
  s.step(back);
  EXPECT_DOUBLE_EQ(s.v()[0], 0.0);
}

TEST(Scene, HolonomicSpeedLimitIsANorm) {
  Scene s;
  AgentParams p;
  p.kinematics = Kinematics::Holonomic;
  p.max_speed = 1.0;
  s.add_agent(p, {0, 0}, 0.0, {10, 10});
  std::vector<Action> a{Action::velocity({3.0, 4.0})};
  s.step(a);
  EXPECT_NEAR(s.px()[0], 0.06, 1e-15);
  EXPECT_NEAR(s.py()[0], 0.08, 1e-15);
  EXPECT_NEAR(s.theta()[0], std::atan2(4.0, 3.0), 1e-15);
  // A huge command is still a direction at the speed limit (the
  // squared norm overflowed and the agent did not move).
  std::vector<Action> huge{Action::velocity({1e300, 1e300})};
  s.step(huge);
  const double d = 0.1 * std::sqrt(0.5);  // dt 0.1 at 1 m/s along the diagonal
  EXPECT_NEAR(s.px()[0], 0.06 + d, 1e-12);
  EXPECT_NEAR(s.py()[0], 0.08 + d, 1e-12);
}

TEST(Scene, ArrivalStopsTheAgent) {
  Scene s;
  s.add_agent({}, {0, 0}, 0.0, {0.25, 0});
  std::vector<Action> a{Action::unicycle(1.0, 0.0)};
  s.step(a);  // 0.1: distance 0.15
  EXPECT_EQ(s.status(0), AgentStatus::Active);
  s.step(a);  // 0.2: distance 0.05 < 0.1
  EXPECT_EQ(s.status(0), AgentStatus::Arrived);
  EXPECT_NEAR(s.end_time(0), 0.2, 1e-12);
  s.step(a);
  EXPECT_NEAR(s.px()[0], 0.2, 1e-12);
  EXPECT_TRUE(s.done());
}

TEST(Scene, HeadOnCollisionMarksBoth) {
  Scene s;
  s.add_agent({}, {0, 0}, 0.0, {5, 0});
  s.add_agent({}, {0.5, 0}, 3.14159265358979, {-5, 0});
  std::vector<Action> a{Action::unicycle(1.0, 0.0), Action::unicycle(1.0, 0.0)};
  s.step(a);  // gap 0.5 - 0.2 = 0.3 > 0.24
  EXPECT_EQ(s.status(0), AgentStatus::Active);
  s.step(a);  // gap 0.1 < 0.24
  EXPECT_EQ(s.status(0), AgentStatus::Collided);
  EXPECT_EQ(s.status(1), AgentStatus::Collided);
}

TEST(Scene, HittingAStoppedAgentOnlyCollidesTheMover) {
  Scene s;
  s.add_agent({}, {0, 0}, 0.0, {0.05, 0});  // arrives in the first step
  s.add_agent({}, {0.6, 0}, 3.14159265358979, {-5, 0});
  std::vector<Action> a{Action::unicycle(0.5, 0.0), Action::unicycle(1.0, 0.0)};
  s.step(a);
  ASSERT_EQ(s.status(0), AgentStatus::Arrived);
  for (int k = 0; k < 5; ++k) s.step(a);
  EXPECT_EQ(s.status(0), AgentStatus::Arrived);
  EXPECT_EQ(s.status(1), AgentStatus::Collided);
}

TEST(Scene, TimeLimitMakesStuck) {
  SceneConfig c;
  c.time_limit = 1.0;
  Scene s(c);
  s.add_agent({}, {0, 0}, 0.0, {5, 0});
  std::vector<Action> a{Action::unicycle(0.0, 0.0)};
  int n = 0;
  while (!s.done()) s.step(a), ++n;
  EXPECT_EQ(n, 10);
  EXPECT_EQ(s.status(0), AgentStatus::Stuck);
}

TEST(Scene, ObstacleCollision) {
  Scene s;
  s.add_obstacle(normalize_polygon({{1, -1}, {2, -1}, {2, 1}, {1, 1}}, "o"));
  s.add_agent({}, {0.5, 0}, 0.0, {5, 0});
  std::vector<Action> a{Action::unicycle(1.0, 0.0)};
  s.step(a);  // centre 0.6, edge at 1: gap 0.4 > 0.12
  s.step(a);
  s.step(a);
  EXPECT_EQ(s.status(0), AgentStatus::Active);  // 0.8: gap 0.2
  s.step(a);                                     // 0.9: gap 0.1 < 0.12
  EXPECT_EQ(s.status(0), AgentStatus::Collided);
}

// Brute force: every pair, exact distance tests in double arithmetic.
TEST(Scene, ContactsMatchBruteForceOnRandomScenes) {
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    Rng rng(seed, 99);
    Scene s;
    std::vector<Polygon> obs;
    for (int k = 0; k < 6; ++k) {
      const Vec2 c{rng.uniform(-8, 8), rng.uniform(-8, 8)};
      Polygon p;
      // Random star-shaped polygon (non-convex in general).
      const int nv = 3 + static_cast<int>(rng.below(6));
      for (int v = 0; v < nv; ++v) {
        const double a = 2 * 3.14159265358979 * (v + rng.uniform(0.1, 0.9)) / nv;
        const double r = rng.uniform(0.3, 1.5);
        p.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a)});
      }
      obs.push_back(normalize_polygon(p, "o"));
      s.add_obstacle(obs.back());
    }
    const int n = 300;
    std::vector<Vec2> pos;
    std::vector<double> rad;
    for (int i = 0; i < n; ++i) {
      AgentParams p;
      p.radius = rng.uniform(0.05, 0.4);
      pos.push_back({rng.uniform(-10, 10), rng.uniform(-10, 10)});
      rad.push_back(p.radius);
      s.add_agent(p, pos.back(), 0.0, {0, 0});
    }
    const auto c = s.contacts();
    std::vector<std::pair<AgentId, AgentId>> aa;
    std::vector<std::pair<AgentId, std::uint32_t>> ao;
    for (AgentId i = 0; i < n; ++i) {
      for (AgentId j = i + 1; j < n; ++j) {
        const double d = norm(pos[i] - pos[j]);
        if (d <= rad[i] + rad[j]) aa.emplace_back(i, j);
      }
      for (std::uint32_t k = 0; k < obs.size(); ++k)
        if (disc_meets_polygon(pos[i], rad[i], obs[k])) ao.emplace_back(i, k);
    }
    EXPECT_EQ(c.agent_agent, aa) << "seed " << seed;
    EXPECT_EQ(c.agent_obstacle, ao) << "seed " << seed;
    EXPECT_GT(aa.size() + ao.size(), 0u);  // the scenes are dense enough to exercise both
  }
}

// The collision check of a large scene on several threads: the agents that
// collide, and what each hit first (the lowest-index agent it overlaps,
// else the lowest-index obstacle), by brute force over every pair; and the
// same state as the check on one thread.
TEST(Scene, ParallelCollisionCheckMatchesBruteForce) {
  Rng rng(7, 3);
  std::vector<Polygon> obs;
  for (int k = 0; k < 8; ++k) {
    const Vec2 c{rng.uniform(-40, 40), rng.uniform(-40, 40)};
    obs.push_back(normalize_polygon({c + Vec2{-2, -1}, c + Vec2{2, -1}, c + Vec2{0, 2}}, "o"));
  }
  const int n = 6000;  // above the threshold for a parallel check, several blocks
  std::vector<Vec2> pos;
  std::vector<double> rad;
  for (int i = 0; i < n; ++i) {
    pos.push_back({rng.uniform(-45, 45), rng.uniform(-45, 45)});
    rad.push_back(rng.uniform(0.05, 0.3));
  }
  auto make = [&] {
    Scene s;
    for (const auto& o : obs) s.add_obstacle(o);
    for (int i = 0; i < n; ++i) {
      AgentParams p;
      p.radius = rad[i];
      p.kinematics = Kinematics::Holonomic;
      s.add_agent(p, pos[i], 0.0, pos[i] + Vec2{5, 0});
    }
    s.remove_agent(11);  // touches nothing, whatever overlaps it
    return s;
  };
  std::vector<CollisionPartner> want(n);
  for (int i = 0; i < n; ++i) {
    if (i == 11) continue;
    for (int j = 0; j < n && want[i].kind == CollisionPartner::Kind::None; ++j)
      if (j != i && j != 11 && norm(pos[i] - pos[j]) <= rad[i] + rad[j]) want[i] = {CollisionPartner::Kind::Agent, static_cast<std::uint32_t>(j)};
    for (std::uint32_t k = 0; k < obs.size() && want[i].kind == CollisionPartner::Kind::None; ++k)
      if (disc_meets_polygon(pos[i], rad[i], obs[k])) want[i] = {CollisionPartner::Kind::Obstacle, k};
  }
  const std::vector<Action> still(n, Action::velocity({0.0, 0.0}));
  Scene one = make(), three = make();
  ThreadPool pool(3);
  one.step(still);
  three.step(still, pool);
  EXPECT_EQ(one.state_hash(), three.state_hash());
  int agents = 0, obstacles = 0;
  for (AgentId i = 0; i < static_cast<AgentId>(n); ++i) {
    const CollisionPartner got = three.collision_partner(i);
    EXPECT_EQ(static_cast<int>(got.kind), static_cast<int>(want[i].kind)) << "agent " << i;
    EXPECT_EQ(got.index, want[i].index) << "agent " << i;
    EXPECT_EQ(three.status(i) == AgentStatus::Collided, want[i].kind != CollisionPartner::Kind::None);
    agents += want[i].kind == CollisionPartner::Kind::Agent;
    obstacles += want[i].kind == CollisionPartner::Kind::Obstacle;
  }
  EXPECT_GT(agents, 100);  // dense enough for both kinds, sparse enough for free agents
  EXPECT_GT(obstacles, 10);
  EXPECT_LT(agents + obstacles, n / 2);
}

// Exactly touching discs are in contact (the distance equals the sum of the
// radii); a little apart they are not.
TEST(Scene, TouchingDiscsAreAContact) {
  Scene s;
  s.add_agent({}, {0.0, 0.0}, 0.0, {1, 0});
  s.add_agent({}, {0.24, 0.0}, 0.0, {1, 0});
  s.add_agent({}, {0.0, 1.0}, 0.0, {1, 0});
  s.add_agent({}, {0.0, 1.2400001}, 0.0, {1, 0});
  const auto c = s.contacts();
  EXPECT_EQ(c.agent_agent, (std::vector<std::pair<AgentId, AgentId>>{{0, 1}}));
}

// The contact search reaches as far as the largest radius of the agents
// present: radii grown by set_params, one of the two large agents removed.
// Agent 3 drives into the large agent 2 (0.9 m) and both collide when the
// centres are 1.02 m apart, after 5 steps of 0.1 m; agent 0 drives where
// the removed large agent 1 stands and touches nothing.
TEST(Scene, ContactsFollowTheLargestRadius) {
  Scene s;
  s.add_agent({}, {0.0, 0.0}, 0.0, {9, 0});       // 0
  s.add_agent({}, {1.5, 0.0}, 0.0, {9, 0});       // 1
  s.add_agent({}, {0.0, 5.0}, 0.0, {9, 5});       // 2
  s.add_agent({}, {1.5, 5.0}, 3.14159265358979, {-9, 5});  // 3, facing 2
  AgentParams big;
  big.radius = 0.9;
  s.set_params(1, big);
  s.remove_agent(1);
  s.set_params(2, big);
  const std::vector<Action> a{Action::unicycle(1, 0), Action::unicycle(0, 0), Action::unicycle(0, 0),
                              Action::unicycle(1, 0)};
  for (int k = 0; k < 4; ++k) s.step(a);
  EXPECT_EQ(s.status(3), AgentStatus::Active);  // 1.1 m apart
  s.step(a);
  EXPECT_EQ(s.status(2), AgentStatus::Collided);
  EXPECT_EQ(s.status(3), AgentStatus::Collided);
  EXPECT_EQ(s.status(0), AgentStatus::Active);
}

TEST(Scene, StateHashSeesEveryBit) {
  Scene a, b;
  a.add_agent({}, {0, 0}, 0.0, {1, 0});
  b.add_agent({}, {std::nextafter(0.0, 1.0), 0}, 0.0, {1, 0});
  EXPECT_NE(a.state_hash(), b.state_hash());
}

TEST(Scene, CollisionToleranceIgnoresShallowContacts) {
  for (double tol : {0.0, 0.01}) {
    SceneConfig c;
    c.collision_tolerance = tol;
    // Agents 0 and 1 start 0.2445 apart (touching at 0.24); agent 1 then
    // closes 0.01: overlap 0.0055. Agent 2 ends 0.005 deep in the wall.
    Scene s2(c);
    s2.add_agent({}, {0, 0}, 0.0, {-5, 0});
    s2.add_agent({}, {0.2445, 0}, 3.14159265358979, {5, 0});
    s2.add_obstacle(normalize_polygon({{-1, 1.0}, {1, 1.0}, {1, 2}, {-1, 2}}, "o"));
    s2.add_agent({}, {0, 0.875}, 1.5707963267948966, {0, -5});
    std::vector<Action> a{Action::unicycle(0.0, 0.0), Action::unicycle(0.0, 0.0), Action::unicycle(0.1, 0.0)};
    s2.step(a);  // agent 1 does not move; agent 2 moves 0.01 up: 0.885 + 0.12 = 1.005 > 1.0
    std::vector<Action> b{Action::unicycle(0.0, 0.0), Action::unicycle(0.1, 0.0), Action::unicycle(0.0, 0.0)};
    s2.step(b);  // agent 1 moves 0.01 toward agent 0: gap -0.0055
    const AgentStatus want = tol > 0 ? AgentStatus::Active : AgentStatus::Collided;
    EXPECT_EQ(s2.status(0), want) << tol;
    EXPECT_EQ(s2.status(1), want) << tol;
    EXPECT_EQ(s2.status(2), want) << tol;  // overlaps the wall by 0.005
  }
}

// ---- spatial queries ---------------------------------------------

namespace {
Scene random_scene(std::uint64_t seed, int agents) {
  Rng rng(seed, 3);
  Scene s;
  for (int i = 0; i < agents; ++i) {
    AgentParams p;
    p.radius = 0.1 + 0.3 * rng.uniform();
    // Coarse coordinates so that equal distances (ties) happen.
    s.add_agent(p, {std::round(20 * rng.uniform() - 10), std::round(20 * rng.uniform() - 10)}, 0.0, {0, 0});
  }
  s.add_obstacle(normalize_polygon({{2, 2}, {4, 2}, {4, 3}, {2, 3}}, "t"));
  s.add_obstacle(normalize_polygon({{-5, -1}, {-3, -4}, {-2, 0}}, "t"));
  return s;
}
}  // namespace

// The properties that define the answers, checked against every agent.
TEST(SceneQueries, NeighboursAreExactAndOrdered) {
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const Scene s = random_scene(seed, 40);
    Rng rng(seed, 4);
    const Vec2 p{20 * rng.uniform() - 10, 20 * rng.uniform() - 10};
    const double r = 8 * rng.uniform();
    const AgentId ex = static_cast<AgentId>(seed % 40);
    auto d = [&](AgentId j) { return std::hypot(s.px()[j] - p.x, s.py()[j] - p.y); };
    const auto in = s.agents_within(p, r, ex);
    std::size_t expect = 0;
    for (AgentId j = 0; j < s.num_agents(); ++j) expect += j != ex && d(j) <= r;
    EXPECT_EQ(in.size(), expect);
    for (std::size_t q = 0; q < in.size(); ++q) {
      EXPECT_NE(in[q], ex);
      EXPECT_LE(d(in[q]), r);
      if (q) {
        EXPECT_TRUE(d(in[q - 1]) < d(in[q]) || (d(in[q - 1]) == d(in[q]) && in[q - 1] < in[q]));
      }
    }
    const std::size_t k = seed % 7;
    const auto near = s.nearest_agents(p, k, ex);
    ASSERT_EQ(near.size(), k);
    for (std::size_t q = 1; q < near.size(); ++q)
      EXPECT_TRUE(d(near[q - 1]) < d(near[q]) || (d(near[q - 1]) == d(near[q]) && near[q - 1] < near[q]));
    // Nobody left out is nearer than the farthest kept (ties: lower index kept).
    for (AgentId j = 0; j < s.num_agents() && k; ++j) {
      if (j == ex || std::find(near.begin(), near.end(), j) != near.end()) continue;
      EXPECT_TRUE(d(j) > d(near.back()) || (d(j) == d(near.back()) && j > near.back())) << "agent " << j;
    }
  }
  EXPECT_EQ(random_scene(0, 5).nearest_agents({0, 0}, 99).size(), 5u);
}

// By hand: a disc and a box on the x axis, the origin inside either.
TEST(SceneQueries, RayCastByHand) {
  Scene s;
  AgentParams p;
  p.radius = 0.5;
  s.add_agent(p, {3, 0}, 0.0, {9, 9});
  s.add_obstacle(normalize_polygon({{5, -1}, {6, -1}, {6, 1}, {5, 1}}, "t"));
  auto h = s.ray_cast({0, 0}, {2, 0}, 10);
  EXPECT_EQ(h.kind, Scene::RayHit::Kind::Agent);
  EXPECT_DOUBLE_EQ(h.distance, 2.5);
  h = s.ray_cast({0, 0}, {1, 0}, 10, AgentId{0});
  EXPECT_EQ(h.kind, Scene::RayHit::Kind::Obstacle);
  EXPECT_DOUBLE_EQ(h.distance, 5.0);
  h = s.ray_cast({0, 0.3}, {1, 0}, 10);  // 0.3 off the disc's centre line: 3 - sqrt(0.25 - 0.09) = 2.6
  EXPECT_NEAR(h.distance, 2.6, 1e-12);
  EXPECT_EQ(s.ray_cast({3.1, 0}, {-1, 0}, 10).distance, 0.0);
  EXPECT_EQ(s.ray_cast({5.5, 0}, {0, 1}, 10).kind, Scene::RayHit::Kind::Obstacle);
  EXPECT_EQ(s.ray_cast({5.5, 0}, {0, 1}, 10).distance, 0.0);
  h = s.ray_cast({0, 0}, {-1, 0}, 4);  // nothing behind
  EXPECT_EQ(h.kind, Scene::RayHit::Kind::None);
  EXPECT_EQ(h.distance, 4.0);
  EXPECT_THROW(s.ray_cast({0, 0}, {0, 0}, 4), Error);
}

// Against marching: the first sample along the ray inside a disc or an
// obstacle, 2e-4 m apart, is where the hit is.
TEST(SceneQueries, RayCastMatchesMarching) {
  for (std::uint64_t seed = 0; seed < 6; ++seed) {
    const Scene s = random_scene(seed, 25);
    Rng rng(seed, 5);
    for (int r = 0; r < 12; ++r) {
      const Vec2 o{20 * rng.uniform() - 10, 20 * rng.uniform() - 10};
      const double a = 2 * M_PI * rng.uniform();
      const Vec2 u{std::cos(a), std::sin(a)};
      const auto h = s.ray_cast(o, u, 15.0);
      const double step = 2e-4;
      double first = 15.0;
      for (double t = 0; t <= 15.0 && first == 15.0; t += step) {
        const Vec2 q{o.x + t * u.x, o.y + t * u.y};
        for (AgentId j = 0; j < s.num_agents(); ++j)
          if (std::hypot(q.x - s.px()[j], q.y - s.py()[j]) <= s.radius(j)) first = t;
        for (const auto& poly : s.obstacles())
          if (point_in_polygon(q, poly)) first = t;
      }
      EXPECT_NEAR(h.distance, first, 2 * step) << "seed " << seed << " ray " << r;
      EXPECT_EQ(h.kind == Scene::RayHit::Kind::None, first == 15.0);
    }
  }
}

// What a collided agent hit, by hand: two discs meeting head-on name each
// other; a disc driven into the second of two walls names that wall; the
// others name nothing.
TEST(Scene, CollisionPartnerByHand) {
  Scene s;
  AgentParams p;
  p.kinematics = Kinematics::Holonomic;
  s.add_obstacle(normalize_polygon({{-9, 5}, {-8, 5}, {-8, 6}, {-9, 6}}, "t"));
  s.add_obstacle(normalize_polygon({{10, -1}, {11, -1}, {11, 1}, {10, 1}}, "t"));
  s.add_agent(p, {-0.2, 0}, 0.0, {-5, 0});
  s.add_agent(p, {0.2, 0}, 0.0, {5, 0});
  s.add_agent(p, {9.8, 0}, 0.0, {12, 0});
  s.add_agent(p, {0, -5}, 0.0, {0, -6});
  const std::vector<Action> a{Action::velocity({1, 0}), Action::velocity({-1, 0}), Action::velocity({1, 0}),
                              Action::velocity({0, 0})};
  s.step(a);
  ASSERT_EQ(s.status(0), AgentStatus::Collided);
  EXPECT_EQ(s.collision_partner(0).kind, CollisionPartner::Kind::Agent);
  EXPECT_EQ(s.collision_partner(0).index, 1u);
  EXPECT_EQ(s.collision_partner(1).index, 0u);
  ASSERT_EQ(s.status(2), AgentStatus::Collided);
  EXPECT_EQ(s.collision_partner(2).kind, CollisionPartner::Kind::Obstacle);
  EXPECT_EQ(s.collision_partner(2).index, 1u);
  EXPECT_EQ(s.status(3), AgentStatus::Active);
  EXPECT_EQ(s.collision_partner(3).kind, CollisionPartner::Kind::None);
}
