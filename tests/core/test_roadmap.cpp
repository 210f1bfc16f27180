// The roadmap (baselines/src/roadmap.hpp) against oracles that share no code
// with it: a shortest path computed by hand around a square, point-to-polygon
// distances sampled densely along every route, and Dijkstra on a fine grid
// of cells far from the obstacles (an upper bound on the route's length and
// a witness that a route must exist).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <queue>
#include <vector>

#include "mnav/core/parallel.hpp"
#include "mnav/core/rng.hpp"
#include "mnav/core/roadmap.hpp"

using namespace mnav;

namespace {

// ---- the independent geometry ------------------------------------------------

// Distance from p to the closed polygon: 0 inside (winding by angle sum), else
// the nearest edge, by projection.
double poly_dist(const Polygon& v, Vec2 p) {
  double winding = 0.0, best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Vec2 a = v[k] - p, b = v[(k + 1) % v.size()] - p;
    winding += std::atan2(a.x * b.y - a.y * b.x, a.x * b.x + a.y * b.y);
    const Vec2 e = b - a;
    double t = -(a.x * e.x + a.y * e.y) / (e.x * e.x + e.y * e.y);
    t = std::fmax(0.0, std::fmin(1.0, t));
    best = std::fmin(best, std::hypot(a.x + t * e.x, a.y + t * e.y));
  }
  return std::fabs(winding) > 3.0 ? 0.0 : best;
}

double scene_dist(const std::vector<Polygon>& obs, Vec2 p) {
  double d = std::numeric_limits<double>::infinity();
  for (const Polygon& o : obs) d = std::fmin(d, poly_dist(o, p));
  return d;
}

double length(const std::vector<Vec2>& r) {
  double l = 0.0;
  for (std::size_t k = 1; k < r.size(); ++k) l += std::hypot(r[k].x - r[k - 1].x, r[k].y - r[k - 1].y);
  return l;
}

// The smallest sampled clearance along the route, every 2 mm.
double sampled_clearance(const std::vector<Polygon>& obs, const std::vector<Vec2>& r) {
  double m = std::numeric_limits<double>::infinity();
  for (std::size_t k = 1; k < r.size(); ++k) {
    const Vec2 a = r[k - 1], b = r[k];
    const int n = 1 + static_cast<int>(std::hypot(b.x - a.x, b.y - a.y) / 0.002);
    for (int j = 0; j <= n; ++j) m = std::fmin(m, scene_dist(obs, a + (b - a) * (double(j) / n)));
  }
  return m;
}

Polygon box(Vec2 c, double w, double h, double a) {
  Polygon p;
  const double ca = std::cos(a), sa = std::sin(a);
  for (const Vec2 q : {Vec2{-w, -h}, Vec2{w, -h}, Vec2{w, h}, Vec2{-w, h}})
    p.push_back({c.x + 0.5 * (ca * q.x - sa * q.y), c.y + 0.5 * (sa * q.x + ca * q.y)});
  return p;  // CCW for any a
}

// Grid over [-L, L]^2, cell h; a cell is free when its centre is more than
// `clear` + h from every obstacle, so the segment to an 8-neighbour (at most
// h sqrt 2 long) keeps more than `clear`. dist() is Dijkstra between free cells.
struct Grid {
  double L, h;
  int n;
  std::vector<char> free;
  Grid(const std::vector<Polygon>& obs, double L_, double h_, double clear) : L(L_), h(h_) {
    n = static_cast<int>(2 * L / h);
    free.resize(static_cast<std::size_t>(n) * n);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) free[j * n + i] = scene_dist(obs, centre(i, j)) > clear + h;
  }
  Vec2 centre(int i, int j) const { return {-L + (i + 0.5) * h, -L + (j + 0.5) * h}; }
  double dist(int a, int b) const {
    std::vector<double> d(free.size(), std::numeric_limits<double>::infinity());
    using It = std::pair<double, int>;
    std::priority_queue<It, std::vector<It>, std::greater<It>> q;
    d[a] = 0.0;
    q.push({0.0, a});
    while (!q.empty()) {
      const auto [dk, k] = q.top();
      q.pop();
      if (k == b) return dk;
      if (dk > d[k]) continue;
      const int i = k % n, j = k / n;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int ii = i + di, jj = j + dj;
          if ((!di && !dj) || ii < 0 || jj < 0 || ii >= n || jj >= n || !free[jj * n + ii]) continue;
          const double nd = dk + h * ((di && dj) ? std::sqrt(2.0) : 1.0);
          if (nd < d[jj * n + ii]) d[jj * n + ii] = nd, q.push({nd, jj * n + ii});
        }
    }
    return std::numeric_limits<double>::infinity();
  }
};

}  // namespace

// One square [-1, 1]^2 between start (-3, 0) and goal (3, 0). With mitred
// nodes the path runs start -> (-1-c, 1+c) -> (1+c, 1+c) -> goal (or the
// mirror image below); the true shortest path with clearance c (tangent,
// arc of radius c round the corner, the top side, arc, tangent) is a lower
// bound a little below it.
TEST(Roadmap, SquareByHand) {
  const double c = 0.22;
  Roadmap rm;
  rm.build({{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}}, c);
  ASSERT_EQ(rm.num_nodes(), 4u);
  const auto f = rm.field_for({3, 0});
  const std::vector<Vec2> r = rm.route(f, {-3, 0}, 0.12);
  ASSERT_EQ(r.size(), 4u);
  const double by_hand = 2.0 * std::hypot(2.0 - c, 1.0 + c) + 2.0 * (1.0 + c);
  EXPECT_NEAR(length(r), by_hand, 1e-9);
  EXPECT_NEAR(std::fabs(r[1].x), 1.0 + c, 1e-6);
  EXPECT_NEAR(std::fabs(r[1].y), 1.0 + c, 1e-6);
  // Exact continuous optimum: tangent from (-3, 0) to the circle of radius c
  // round (-1, 1) (centre distance sqrt 5), then the arc down to the top
  // side (turning from the tangent's heading beta to 0), the side, mirrored.
  const double beta = std::atan2(1.0, 2.0) + std::asin(c / std::sqrt(5.0));
  const double exact = 2.0 * (std::sqrt(5.0 - c * c) + c * beta) + 2.0;
  EXPECT_LT(exact, length(r));
  // The mitre corners cost 0.058 m here (two corners, c = 0.22).
  EXPECT_LT(length(r), exact + 0.07);
  // The first waypoint from the start is that corner node.
  Roadmap::Scratch w;
  bool found = false;
  const Vec2 wp = rm.waypoint(f, {-3, 0}, 0.12, w, &found);
  EXPECT_TRUE(found);
  EXPECT_NEAR(std::hypot(wp.x - r[1].x, wp.y - r[1].y), 0.0, 1e-12);
  // The length through the waypoint is the whole route's.
  double len = 0.0;
  rm.waypoint(f, {-3, 0}, 0.12, w, nullptr, &len);
  EXPECT_NEAR(len, by_hand, 1e-9);
  rm.waypoint(f, {2, 0.5}, 0.12, w, nullptr, &len);  // goal in sight
  EXPECT_NEAR(len, std::hypot(1.0, 0.5), 1e-12);
  // Standing exactly on the node, the next one is chosen (not the node itself).
  const Vec2 wp2 = rm.waypoint(f, wp, 0.12, w, &found);
  EXPECT_TRUE(found);
  EXPECT_NEAR(wp2.x, 1.0 + c, 1e-6);
  EXPECT_NEAR(wp2.y, wp.y, 1e-6);
}

TEST(Roadmap, GoalInViewIsStraightAndNoObstaclesIsFine) {
  Roadmap rm;
  rm.build({{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}}, 0.2);
  const auto f = rm.field_for({3, 3});
  EXPECT_EQ(rm.route(f, {-3, 3}, 0.1).size(), 2u);
  Roadmap empty;
  empty.build({}, 0.2);
  EXPECT_EQ(empty.num_nodes(), 0u);
  EXPECT_EQ(empty.route(empty.field_for({1, 1}), {0, 0}, 0.1).size(), 2u);
}

// A closed hall (four touching walls) with a dividing wall and one gap:
// nodes in wall joints and outside the hall are dropped or unreachable, the
// route goes through the gap; with the gap narrower than 2c there is none.
TEST(Roadmap, HallWithGap) {
  const double c = 0.22;
  std::vector<Polygon> obs = {
      {{-6.2, -4.2}, {6.2, -4.2}, {6.2, -4}, {-6.2, -4}}, {{-6.2, 4}, {6.2, 4}, {6.2, 4.2}, {-6.2, 4.2}},
      {{-6.2, -4}, {-6, -4}, {-6, 4}, {-6.2, 4}},         {{6, -4}, {6.2, -4}, {6.2, 4}, {6, 4}},
      {{-0.2, -4}, {0.2, -4}, {0.2, 2}, {-0.2, 2}},       {{-0.2, 2.6}, {0.2, 2.6}, {0.2, 4}, {-0.2, 4}},
  };
  Roadmap rm;
  rm.build(obs, c);
  for (std::size_t k = 0; k < rm.num_nodes(); ++k) EXPECT_GE(scene_dist(obs, rm.node(k)), c * (1 - 1e-6));
  const std::vector<Vec2> r = rm.route(rm.field_for({4, -3}), {-4, -3}, 0.12);
  ASSERT_GE(r.size(), 3u);
  bool through_gap = false;
  for (const Vec2 q : r) through_gap = through_gap || (q.y > 2.0 && q.y < 2.6);
  EXPECT_TRUE(through_gap);
  EXPECT_GE(sampled_clearance(obs, r), c * (1 - 1e-6));
  // The gap narrower than 2c: no route, and the waypoint falls back to the goal.
  obs[5] = {{-0.2, 2.4}, {0.2, 2.4}, {0.2, 4}, {-0.2, 4}};
  rm.build(obs, c);
  const auto f = rm.field_for({4, -3});
  EXPECT_TRUE(rm.route(f, {-4, -3}, 0.12).empty());
  Roadmap::Scratch w;
  bool found = true;
  const Vec2 wp = rm.waypoint(f, {-4, -3}, 0.12, w, &found);
  EXPECT_FALSE(found);
  EXPECT_EQ(wp.x, 4.0);
  EXPECT_EQ(wp.y, -3.0);
}

// A hall split by a wall with two gaps (y in [2, 2.6] and [-2.6, -2]): a
// blocker standing in the upper gap sends the route through the lower one;
// a blocker that closes both changes nothing (no path avoids it).
TEST(Roadmap, WaypointAvoidingRoutesRoundBlockers) {
  const double c = 0.22;
  const std::vector<Polygon> obs = {
      {{-6.2, -4.2}, {6.2, -4.2}, {6.2, -4}, {-6.2, -4}}, {{-6.2, 4}, {6.2, 4}, {6.2, 4.2}, {-6.2, 4.2}},
      {{-6.2, -4}, {-6, -4}, {-6, 4}, {-6.2, 4}},         {{6, -4}, {6.2, -4}, {6.2, 4}, {6, 4}},
      {{-0.2, -2}, {0.2, -2}, {0.2, 2}, {-0.2, 2}},       {{-0.2, 2.6}, {0.2, 2.6}, {0.2, 4}, {-0.2, 4}},
      {{-0.2, -4}, {0.2, -4}, {0.2, -2.6}, {-0.2, -2.6}},
  };
  Roadmap rm;
  rm.build(obs, c);
  const auto f = rm.field_for({4, 2.3});
  const Vec2 p{-4, 2.3};
  Roadmap::Scratch w;
  double plain_len = 0.0, len = 0.0;
  const Vec2 plain = rm.waypoint(f, p, 0.12, w, nullptr, &plain_len);
  EXPECT_GT(plain.y, 2.0);  // the upper gap's node
  EXPECT_NEAR(plain_len, 8.0, 0.1);
  // No blockers: the same query.
  const Vec2 same = rm.waypoint_avoiding(f, {}, p, 0.12, w, nullptr, &len);
  EXPECT_EQ(same.x, plain.x);
  EXPECT_EQ(same.y, plain.y);
  EXPECT_EQ(len, plain_len);
  // A robot in the upper gap: the route goes by the lower gap, and its
  // length is at least the detour's lower bound (down to y = -2 and back).
  const std::vector<Roadmap::Disc> in_gap = {{{0.0, 2.3}, 0.14}};
  bool found = false;
  const Vec2 round = rm.waypoint_avoiding(f, in_gap, p, 0.12, w, &found, &len);
  EXPECT_TRUE(found);
  EXPECT_LT(round.y, plain.y);
  EXPECT_GT(len, std::hypot(4.0, 2.3 + 2.0) * 2.0 - 1e-9);
  const std::vector<Vec2> low = {p, round};
  EXPECT_GE(sampled_clearance(obs, low), c * (1 - 1e-6));
  // Blockers in both gaps: nothing avoids them, so the plain answer.
  const std::vector<Roadmap::Disc> both = {{{0.0, 2.3}, 0.14}, {{0.0, -2.3}, 0.14}};
  const Vec2 fallback = rm.waypoint_avoiding(f, both, p, 0.12, w, &found, &len);
  EXPECT_EQ(fallback.x, plain.x);
  EXPECT_EQ(fallback.y, plain.y);
  // A blocker off the way changes nothing.
  const std::vector<Roadmap::Disc> aside = {{{-5.0, -3.0}, 0.14}};
  const Vec2 a = rm.waypoint_avoiding(f, aside, p, 0.12, w, &found, &len);
  EXPECT_EQ(a.x, plain.x);
  EXPECT_EQ(a.y, plain.y);
}

// Ray distances to the square [-1, 1]^2 by hand.
TEST(Roadmap, RayDistanceByHand) {
  Roadmap rm;
  rm.build({{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}}, 0.2);
  EXPECT_NEAR(rm.ray_distance({-3, 0}, {1, 0}, 10.0), 2.0, 1e-12);
  EXPECT_NEAR(rm.ray_distance({-3, 0.5}, {1, 0}, 10.0), 2.0, 1e-12);
  EXPECT_EQ(rm.ray_distance({-3, 0}, {-1, 0}, 10.0), 10.0);  // away from it
  EXPECT_EQ(rm.ray_distance({-3, 0}, {1, 0}, 1.5), 1.5);      // capped
  EXPECT_EQ(rm.ray_distance({0, 0}, {1, 0}, 10.0), 0.0);      // inside
  const double s = std::sqrt(0.5);
  EXPECT_NEAR(rm.ray_distance({-3, -2}, {s, s}, 10.0), 2.0 * std::sqrt(2.0), 1e-12);  // meets the left side at (-1, 0)
}

// Random boxes (overlapping allowed). For random start/goal pairs clear of
// them: |p - g| <= route length <= grid Dijkstra length (through cells
// > 2.2 c + h from the obstacles, where every mitred node offset, at most
// 2c, leaves room), every route sample keeps min(c, clearance(p),
// clearance(g)), and a route exists whenever the grid connects p and g.
TEST(Roadmap, RandomScenesAgainstSamplingAndGrid) {
  int routes = 0, detours = 0;
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    Rng rng(seed, 5);
    const double c = rng.uniform(0.15, 0.35);
    std::vector<Polygon> obs;
    const int nb = 3 + static_cast<int>(rng.uniform() * 8);
    for (int k = 0; k < nb; ++k)
      obs.push_back(box({rng.uniform(-3.5, 3.5), rng.uniform(-3.5, 3.5)}, rng.uniform(0.2, 2.5),
                        rng.uniform(0.2, 1.2), rng.uniform(0.0, 3.14159)));
    Roadmap rm;
    rm.build(obs, c);
    for (std::size_t k = 0; k < rm.num_nodes(); ++k) ASSERT_GE(scene_dist(obs, rm.node(k)), c * (1 - 1e-6));
    const Grid grid(obs, 5.0, 0.05, 2.2 * c);
    for (int pair = 0; pair < 6; ++pair) {
      // Start and goal on free grid cell centres.
      int cell[2];
      for (int& cl : cell) {
        do cl = static_cast<int>(rng.uniform() * grid.free.size());
        while (!grid.free[cl]);
      }
      const Vec2 p = grid.centre(cell[0] % grid.n, cell[0] / grid.n);
      const Vec2 g = grid.centre(cell[1] % grid.n, cell[1] / grid.n);
      const std::vector<Vec2> r = rm.route(rm.field_for(g), p, 0.1);
      const double gd = grid.dist(cell[0], cell[1]);
      SCOPED_TRACE(testing::Message() << "seed " << seed << " pair " << pair);
      if (std::isfinite(gd)) {
        ASSERT_FALSE(r.empty());
      }
      if (r.empty()) continue;
      ++routes;
      detours += r.size() > 2;
      const double straight = std::hypot(g.x - p.x, g.y - p.y);
      EXPECT_GE(length(r), straight - 1e-9);
      EXPECT_LE(length(r), gd + 1e-9);
      const double need = std::fmin(c, std::fmin(scene_dist(obs, p), scene_dist(obs, g)));
      EXPECT_GE(sampled_clearance(obs, r), need * (1 - 1e-6));
    }
  }
  EXPECT_GE(routes, 40);
  EXPECT_GE(detours, 10);  // the scenes do make the routes bend
}

// Start and goal closer than c to a wall: the route leaves and reaches them
// without going closer than they are.
TEST(Roadmap, EndsCloserThanClearance) {
  const double c = 0.3;
  const std::vector<Polygon> obs = {{{-2, 0}, {2, 0}, {2, 0.4}, {-2, 0.4}}};
  Roadmap rm;
  rm.build(obs, c);
  const Vec2 p{-1, 0.55}, g{1, -0.12};
  const std::vector<Vec2> r = rm.route(rm.field_for(g), p, 0.1);
  ASSERT_GE(r.size(), 3u);
  EXPECT_GE(sampled_clearance(obs, r), 0.12 * (1 - 1e-6));
}

// The look-ahead by hand: square [-1, 1]^2, c = 0.22, goal (3, 0). From
// p = (-1.3, 1.1), beside the corner node (-1.22, 1.22) (0.144 m away), the
// top corner (-1, 1) hides the next node (1.22, 1.22), so waypoint() is the
// corner node, at a bearing of 124 degrees across p's way along the top.
// With ahead = 0.2 the answer is where the top leg y = 1.22 leaves the
// circle of radius 0.2 round p: (x + 1.3)^2 + 0.12^2 = 0.2^2, x = -1.14.
TEST(Roadmap, WaypointAheadByHand) {
  const double c = 0.22;
  Roadmap rm;
  rm.build({{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}}, c);
  const auto f = rm.field_for({3, 0});
  Roadmap::Scratch w;
  const Vec2 p{-1.3, 1.1};
  double len0 = 0.0, len = 0.0;
  bool found = false;
  const Vec2 wp = rm.waypoint(f, p, 0.12, w, nullptr, &len0);
  EXPECT_NEAR(wp.x, -1.22, 1e-6);
  EXPECT_NEAR(wp.y, 1.22, 1e-6);
  const Vec2 q = rm.waypoint_ahead(f, {}, p, 0.12, 0.2, w, &found, &len);
  EXPECT_TRUE(found);
  EXPECT_NEAR(q.x, -1.14, 1e-6);
  EXPECT_NEAR(q.y, 1.22, 1e-6);
  EXPECT_EQ(len, len0);  // the length is the path's through the waypoint
  // ahead 0, or the waypoint farther than ahead: the waypoint itself.
  const Vec2 q0 = rm.waypoint_ahead(f, {}, p, 0.12, 0.0, w);
  EXPECT_EQ(q0.x, wp.x);
  EXPECT_EQ(q0.y, wp.y);
  const Vec2 far = rm.waypoint_ahead(f, {}, {-3, 0}, 0.12, 0.2, w);
  EXPECT_NEAR(far.x, -1.22, 1e-6);
  EXPECT_NEAR(std::fabs(far.y), 1.22, 1e-6);  // either side is as short
  // ahead 3: past the node (1.22, 1.22) (2.523 m from p) to the last leg,
  // toward the goal (3, 0): the point of it 3 m from p, checked against the
  // leg's line and the circle.
  const Vec2 q3 = rm.waypoint_ahead(f, {}, p, 0.12, 3.0, w);
  EXPECT_NEAR(std::hypot(q3.x - p.x, q3.y - p.y), 3.0, 1e-9);
  const Vec2 a{1.22, 1.22}, b{3, 0};
  EXPECT_NEAR((q3.x - a.x) * (b.y - a.y) - (q3.y - a.y) * (b.x - a.x), 0.0, 1e-5);
  EXPECT_GT(q3.x, a.x);
  EXPECT_LT(q3.x, b.x);
  // ahead 10: the whole route is inside the circle, so the goal.
  const Vec2 q10 = rm.waypoint_ahead(f, {}, p, 0.12, 10.0, w);
  EXPECT_EQ(q10.x, 3.0);
  EXPECT_EQ(q10.y, 0.0);
  // A goal in sight is the answer, however near.
  const Vec2 g = rm.waypoint_ahead(f, {}, {2.9, 0.05}, 0.12, 0.2, w);
  EXPECT_EQ(g.x, 3.0);
  EXPECT_EQ(g.y, 0.0);
  // With blockers, the same as waypoint_avoiding() where it is far.
  const std::vector<Roadmap::Disc> top = {{{0.0, 1.22}, 0.14}};
  const Vec2 av = rm.waypoint_avoiding(f, top, {-3, 0}, 0.12, w);
  const Vec2 aa = rm.waypoint_ahead(f, top, {-3, 0}, 0.12, 0.2, w);
  EXPECT_EQ(av.x, aa.x);
  EXPECT_EQ(av.y, aa.y);
  EXPECT_LT(aa.y, 0.0);  // round the bottom
}

// A property over random scenes: for p within `ahead` of a node of its own
// route, waypoint_ahead() lies on the route from p (within 1e-7 of one of
// its legs after the first), exactly `ahead` from p (or is the goal, when
// the route ends nearer), and the straight segment to it keeps, sampled
// every 2 mm, at least c - ahead from every obstacle (the guarantee that
// ahead <= c - radius keeps the robot off the walls).
TEST(Roadmap, WaypointAheadOnTheRouteAndClear) {
  auto seg_dist = [](Vec2 q, Vec2 a, Vec2 b) {
    const Vec2 e = b - a;
    double t = dot(q - a, e) / std::fmax(dot(e, e), 1e-300);
    t = std::fmax(0.0, std::fmin(1.0, t));
    return norm(q - (a + t * e));
  };
  int checked = 0, moved = 0;
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    Rng rng(seed, 9);
    const double c = rng.uniform(0.2, 0.35), ahead = rng.uniform(0.05, c - 0.02);
    std::vector<Polygon> obs;
    const int nb = 3 + static_cast<int>(rng.uniform() * 8);
    for (int k = 0; k < nb; ++k)
      obs.push_back(box({rng.uniform(-3.5, 3.5), rng.uniform(-3.5, 3.5)}, rng.uniform(0.2, 2.5),
                        rng.uniform(0.2, 1.2), rng.uniform(0.0, 3.14159)));
    Roadmap rm;
    rm.build(obs, c);
    Roadmap::Scratch w;
    for (int pair = 0; pair < 40; ++pair) {
      const Vec2 s{rng.uniform(-4.5, 4.5), rng.uniform(-4.5, 4.5)}, g{rng.uniform(-4.5, 4.5), rng.uniform(-4.5, 4.5)};
      if (scene_dist(obs, s) < c || scene_dist(obs, g) < c) continue;
      const auto f = rm.field_for(g);
      const std::vector<Vec2> r0 = rm.route(f, s, 0.1);
      if (r0.size() < 3) continue;
      // p: near a random inner node of that route, off it by less than ahead.
      const Vec2 n = r0[1 + static_cast<std::size_t>(rng.uniform() * (r0.size() - 2))];
      const double rad = rng.uniform(0.0, ahead), ang = rng.uniform(-M_PI, M_PI);
      const Vec2 p = n + Vec2{rad * std::cos(ang), rad * std::sin(ang)};
      if (scene_dist(obs, p) < 0.1) continue;
      const std::vector<Vec2> r = rm.route(f, p, 0.1);
      if (r.size() < 2) continue;
      SCOPED_TRACE(testing::Message() << "seed " << seed << " pair " << pair);
      const Vec2 q = rm.waypoint_ahead(f, {}, p, 0.1, ahead, w);
      ++checked;
      if (r.size() == 2 || norm(r[1] - p) >= ahead) {  // the goal in sight, or the waypoint far enough
        EXPECT_EQ(q.x, r[1].x);
        EXPECT_EQ(q.y, r[1].y);
        continue;
      }
      ++moved;
      double on = std::numeric_limits<double>::infinity();
      for (std::size_t k = 2; k < r.size(); ++k) on = std::fmin(on, seg_dist(q, r[k - 1], r[k]));
      EXPECT_LT(on, 1e-7);
      const bool goal = q.x == g.x && q.y == g.y;
      if (goal)
        EXPECT_LE(norm(g - p), ahead + 1e-12);
      else
        EXPECT_NEAR(norm(q - p), ahead, 1e-9);
      EXPECT_GE(sampled_clearance(obs, {p, q}), c - ahead - 1e-9);
    }
  }
  EXPECT_GE(checked, 120);
  EXPECT_GE(moved, 20);  // near a node, p often sees past it anyway (159 and 29 here)
}

// The pattern docs/plugins.md gives for plugins: every goal's field first,
// serially; then waypoints from parallel_for. The same answers as a serial
// loop, at any thread count.
TEST(Roadmap, FieldsFirstThenWaypointsInParallel) {
  std::vector<Polygon> obs = {{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}, {{3, -4}, {4, -4}, {4, 2}, {3, 2}}};
  Roadmap rm;
  rm.build(obs, 0.2);
  Rng rng(21, 1);
  const std::size_t n = 400;
  std::vector<Vec2> from(n), goal(n);
  for (std::size_t i = 0; i < n; ++i) {
    do from[i] = {rng.uniform(-6, 6), rng.uniform(-6, 6)};
    while (scene_dist(obs, from[i]) < 0.3);
    goal[i] = {std::round(rng.uniform(-5, 5)), std::round(rng.uniform(-5, 5))};  // shared goals too
    while (scene_dist(obs, goal[i]) < 0.3) goal[i].x += 2.5;
  }
  std::vector<std::uint32_t> field(n);
  for (std::size_t i = 0; i < n; ++i) field[i] = rm.field_for(goal[i]);
  std::vector<Vec2> serial(n);
  Roadmap::Scratch w;
  for (std::size_t i = 0; i < n; ++i) serial[i] = rm.waypoint(field[i], from[i], 0.12, w);
  for (std::size_t threads : {2u, 4u}) {
    ThreadPool pool(threads);
    std::vector<Vec2> par(n);
    pool.parallel_for(n, [&](std::size_t b, std::size_t e) {
      Roadmap::Scratch ws;
      for (std::size_t i = b; i < e; ++i) par[i] = rm.waypoint(field[i], from[i], 0.12, ws);
    });
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(par[i].x, serial[i].x) << i;
      EXPECT_EQ(par[i].y, serial[i].y) << i;
    }
  }
}
