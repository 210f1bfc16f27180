// ORCA half-planes against their geometric definition: the truncated
// velocity obstacle is the set of relative velocities that bring the discs
// within `r` of each other before `tau`, computed here by the closest
// approach of straight-line motion (no code shared with the constructor).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mnav/baselines/orca_geometry.hpp"
#include "mnav/core/rng.hpp"

using namespace mnav;
using namespace mnav::baselines;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Closest distance between the origin-moving point w t and p over t in [0, tau].
double closest_approach(Vec2 p, Vec2 w, double tau) {
  const double w2 = norm2(w);
  double t = w2 > 0.0 ? dot(p, w) / w2 : 0.0;
  t = std::clamp(t, 0.0, tau);
  return norm(p - w * t);
}

bool in_vo(Vec2 p, Vec2 w, double r, double tau) { return closest_approach(p, w, tau) < r; }

// Distance from point q to the polygon boundary (edges), and inside test.
double dist_to_polygon(Vec2 q, const Polygon& poly) {
  double d2 = 1e300;
  for (std::size_t k = 0; k < poly.size(); ++k) d2 = std::min(d2, dist2_point_segment(q, poly[k], poly[(k + 1) % poly.size()]));
  return std::sqrt(d2);
}
bool inside_polygon(Vec2 q, const Polygon& poly) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 a = poly[i], b = poly[j];
    if ((a.y > q.y) != (b.y > q.y) && q.x < (b.x - a.x) * (q.y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}

}  // namespace

TEST(OrcaHalfPlane, ClosestPointIsOnTheVoBoundaryAndSeparates) {
  Rng rng(3, 4);
  int checked = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const double r = rng.uniform(0.2, 1.0), tau = rng.uniform(0.5, 5.0);
    const double dist = rng.uniform(1.05 * r, 6.0), ang = rng.uniform(-kPi, kPi);
    const Vec2 pb{dist * std::cos(ang), dist * std::sin(ang)};
    const Vec2 va{rng.uniform(-2, 2), rng.uniform(-2, 2)};
    const Vec2 vb{rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const OrcaLine L = agent_half_plane({0, 0}, va, pb, vb, r, tau, 0.1, 1.0);
    EXPECT_NEAR(norm(L.direction), 1.0, 1e-12);
    // With the full share, point - vb is the closest VO boundary point to va - vb.
    const Vec2 b = L.point - vb;
    EXPECT_NEAR(closest_approach(pb, b, tau), r, 1e-9) << "trial " << trial;
    const Vec2 rel = va - vb;
    const double u = norm(b - rel);
    // Every VO point is on the forbidden side, and none is nearer to rel than |u|
    // when rel is outside the VO.
    for (int k = 0; k < 200; ++k) {
      const double t = rng.uniform(1e-3, 1.0) * tau;
      const double a = rng.uniform(-kPi, kPi), s = r * std::sqrt(rng.uniform());
      const Vec2 w = (pb + Vec2{s * std::cos(a), s * std::sin(a)}) / t;  // in VO
      ASSERT_TRUE(in_vo(pb, w, r * (1 + 1e-9), tau));
      EXPECT_LE(slack(L, w + vb), 1e-9) << "trial " << trial;
      if (!in_vo(pb, rel, r, tau)) {
        EXPECT_GE(norm(w - rel), u - 1e-9) << "trial " << trial;
      }
    }
    ++checked;
  }
  EXPECT_EQ(checked, 400);
}

TEST(OrcaHalfPlane, ReciprocalHalvesAreCollisionFree) {
  // The ORCA theorem: any pair of velocities chosen from the two reciprocal
  // half-planes is collision-free within tau.
  Rng rng(5, 6);
  for (int trial = 0; trial < 200; ++trial) {
    const double r = rng.uniform(0.2, 1.0), tau = rng.uniform(0.5, 5.0);
    const double dist = rng.uniform(1.05 * r, 5.0), ang = rng.uniform(-kPi, kPi);
    const Vec2 pa{rng.uniform(-3, 3), rng.uniform(-3, 3)};
    const Vec2 pb = pa + Vec2{dist * std::cos(ang), dist * std::sin(ang)};
    const Vec2 va{rng.uniform(-2, 2), rng.uniform(-2, 2)}, vb{rng.uniform(-2, 2), rng.uniform(-2, 2)};
    const OrcaLine la = agent_half_plane(pa, va, pb, vb, r, tau, 0.1, 0.5);
    const OrcaLine lb = agent_half_plane(pb, vb, pa, va, r, tau, 0.1, 0.5);
    for (int k = 0; k < 300; ++k) {
      const Vec2 xa{rng.uniform(-4, 4), rng.uniform(-4, 4)}, xb{rng.uniform(-4, 4), rng.uniform(-4, 4)};
      if (slack(la, xa) < 1e-9 || slack(lb, xb) < 1e-9) continue;
      EXPECT_GE(closest_approach(pb - pa, xa - xb, tau), r - 1e-9) << "trial " << trial;
    }
  }
}

TEST(OrcaHalfPlane, CollisionInProgressUsesTheStep) {
  const double r = 1.0, dt = 0.25;
  const Vec2 pb{0.5, 0.0};  // overlapping by 0.5
  const OrcaLine L = agent_half_plane({0, 0}, {0.2, 0.1}, pb, {0, 0}, r, 10.0, dt, 1.0);
  // The closest point lies on the circle of the one-step cut-off, D(p/dt, r/dt).
  EXPECT_NEAR(norm(L.point - pb / dt), r / dt, 1e-9);
  // Every permitted velocity separates the discs within one step.
  Rng rng(9, 9);
  for (int k = 0; k < 2000; ++k) {
    const Vec2 v{rng.uniform(-10, 10), rng.uniform(-10, 10)};
    if (slack(L, v) <= 1e-9) continue;
    EXPECT_GE(norm(pb - v * dt), r - 1e-9);
  }
}

TEST(OrcaObstacles, PermittedVelocitiesMissTheObstacleWithinHorizon) {
  // A non-convex L-shaped polygon (CCW) and a convex box; a static agent
  // anywhere outside; every velocity that all obstacle lines permit keeps the
  // disc off the polygons for tau_obst.
  const std::vector<Polygon> polys = {
      {{0, 0}, {4, 0}, {4, 1}, {1, 1}, {1, 4}, {0, 4}},
      {{6, 2}, {8, 2}, {8, 3}, {6, 3}},
  };
  const auto verts = obstacle_vertices(polys);
  EXPECT_FALSE(verts[3].convex);  // the reflex corner (1, 1)
  EXPECT_TRUE(verts[0].convex);
  Rng rng(13, 1);
  const double r = 0.3, tau = 2.0;
  int tested = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Vec2 p{rng.uniform(-2, 10), rng.uniform(-2, 6)};
    bool ok = true;
    for (const auto& poly : polys) ok = ok && !inside_polygon(p, poly) && dist_to_polygon(p, poly) > r + 1e-3;
    if (!ok) continue;
    // Edges nearest first, only those facing the agent, as the policy does.
    std::vector<std::pair<double, std::uint32_t>> near;
    for (std::uint32_t e = 0; e < verts.size(); ++e) {
      const Vec2 a = verts[e].point, b = verts[verts[e].next].point;
      if (cross(b - a, p - a) < 0.0) near.push_back({dist2_point_segment(p, a, b), e});
    }
    std::sort(near.begin(), near.end());
    std::vector<std::uint32_t> edges;
    for (auto& n : near) edges.push_back(n.second);
    std::vector<OrcaLine> lines;
    add_obstacle_half_planes(verts, edges, p, {0, 0}, r, tau, lines);
    for (int k = 0; k < 400; ++k) {
      const Vec2 v{rng.uniform(-3, 3), rng.uniform(-3, 3)};
      bool permitted = true;
      for (const auto& L : lines) permitted = permitted && slack(L, v) > 1e-9;
      if (!permitted) continue;
      ++tested;
      // Sampled path: the disc stays clear of every polygon.
      for (int s = 0; s <= 200; ++s) {
        const Vec2 q = p + v * (tau * s / 200.0);
        for (const auto& poly : polys) {
          ASSERT_FALSE(inside_polygon(q, poly)) << "trial " << trial << " v " << v.x << "," << v.y;
          ASSERT_GE(dist_to_polygon(q, poly), r - 1e-6) << "trial " << trial << " p " << p.x << "," << p.y
                                                        << " v " << v.x << "," << v.y;
        }
      }
    }
  }
  EXPECT_GT(tested, 1000);
}
