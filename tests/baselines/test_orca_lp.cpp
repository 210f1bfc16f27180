// ORCA's linear programs against brute force over a fine velocity grid (an
// oracle that shares no code with the incremental solver).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "mnav/baselines/orca_geometry.hpp"
#include "mnav/core/rng.hpp"

using namespace mnav;
using namespace mnav::baselines;

namespace {

constexpr double kPi = 3.14159265358979323846;

OrcaLine random_line(Rng& rng, double spread) {
  const double a = rng.uniform(-kPi, kPi);
  return {{rng.uniform(-spread, spread), rng.uniform(-spread, spread)}, {std::cos(a), std::sin(a)}};
}

// Brute force over a grid of spacing h covering the speed disc.
struct GridOracle {
  double h;
  double speed;
  template <class F>
  void each(F&& f) const {
    const int n = static_cast<int>(std::ceil(speed / h));
    for (int iy = -n; iy <= n; ++iy)
      for (int ix = -n; ix <= n; ++ix) {
        const Vec2 v{ix * h, iy * h};
        if (norm2(v) <= speed * speed) f(v);
      }
  }
};

bool inside_all(std::span<const OrcaLine> lines, std::size_t from, std::size_t to, Vec2 v, double tol) {
  for (std::size_t k = from; k < to; ++k)
    if (slack(lines[k], v) < -tol) return false;
  return true;
}

}  // namespace

TEST(OrcaLp, FeasibleOptimumMatchesGrid) {
  Rng rng(7, 1);
  const double speed = 1.5, h = 0.01;
  const GridOracle grid{h, speed};
  int feasible_cases = 0;
  for (int trial = 0; trial < 80; ++trial) {
    std::vector<OrcaLine> lines;
    const int n = 1 + static_cast<int>(rng.uniform() * 6);
    for (int k = 0; k < n; ++k) lines.push_back(random_line(rng, 1.0));
    const Vec2 pref{rng.uniform(-2.5, 2.5), rng.uniform(-2.5, 2.5)};
    Vec2 v;
    if (solve_lp2(lines, speed, pref, false, v) < lines.size()) continue;
    ++feasible_cases;
    // The optimum is feasible...
    EXPECT_LE(norm(v), speed + 1e-9);
    EXPECT_TRUE(inside_all(lines, 0, lines.size(), v, 1e-9)) << "trial " << trial;
    // ...and no feasible grid point is closer to pref beyond the grid's resolution.
    const double best = norm(v - pref);
    double grid_best = std::numeric_limits<double>::infinity();
    grid.each([&](Vec2 g) {
      if (inside_all(lines, 0, lines.size(), g, 0.0)) grid_best = std::min(grid_best, norm(g - pref));
    });
    EXPECT_LE(best, grid_best + 1e-9) << "trial " << trial;
    // When the grid sees the feasible set, the optimum is not much better
    // than the best grid point (the optimum is not absurdly far away).
    if (std::isfinite(grid_best)) {
      EXPECT_GE(best, grid_best - 2.0 * h) << "trial " << trial;
    }
  }
  EXPECT_GT(feasible_cases, 20);
}

TEST(OrcaLp, InfeasibleMinimaxMatchesGrid) {
  Rng rng(11, 2);
  const double speed = 1.0, h = 0.005;
  const GridOracle grid{h, speed};
  int infeasible_cases = 0;
  for (int trial = 0; trial < 200 && infeasible_cases < 25; ++trial) {
    std::vector<OrcaLine> lines;
    // Half the cases get one hard line that keeps a region around the origin.
    std::size_t hard = 0;
    if (trial % 2 == 1) {
      const double a = rng.uniform(-kPi, kPi);
      const Vec2 d{std::cos(a), std::sin(a)};
      const Vec2 nrm{-d.y, d.x};
      lines.push_back({nrm * -0.3, d});  // origin 0.3 inside
      hard = 1;
    }
    const int n = 3 + static_cast<int>(rng.uniform() * 6);
    for (int k = 0; k < n; ++k) {
      // Lines whose permitted side points away from a common centre rarely
      // intersect: infeasible sets.
      const double a = rng.uniform(-kPi, kPi);
      const Vec2 out{std::cos(a), std::sin(a)};
      const Vec2 p = out * rng.uniform(0.1, 0.8);
      lines.push_back({p, Vec2{out.y, -out.x}});  // permitted side: along out
    }
    const Vec2 pref{rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const LpResult r = solve_velocity(lines, hard, speed, pref);
    if (r.feasible) continue;
    ++infeasible_cases;
    EXPECT_LE(norm(r.velocity), speed + 1e-9);
    EXPECT_TRUE(inside_all(lines, 0, hard, r.velocity, 1e-9)) << "hard line violated, trial " << trial;
    double worst = 0.0;
    for (std::size_t k = hard; k < lines.size(); ++k) worst = std::max(worst, -slack(lines[k], r.velocity));
    EXPECT_NEAR(worst, r.max_violation, 1e-12);
    // Grid minimax of the largest soft violation, among points keeping the hard lines.
    double grid_best = std::numeric_limits<double>::infinity();
    grid.each([&](Vec2 g) {
      if (!inside_all(lines, 0, hard, g, 0.0)) return;
      double m = 0.0;
      for (std::size_t k = hard; k < lines.size(); ++k) m = std::max(m, -slack(lines[k], g));
      grid_best = std::min(grid_best, m);
    });
    // The violation is 1-Lipschitz, so the grid is within h of the true minimax.
    EXPECT_NEAR(worst, grid_best, h) << "trial " << trial;
  }
  EXPECT_GE(infeasible_cases, 10);
}

TEST(OrcaLp, NoConstraintsGivesClippedPreference) {
  const LpResult r = solve_velocity({}, 0, 2.0, {3.0, 4.0});
  EXPECT_NEAR(r.velocity.x, 1.2, 1e-12);
  EXPECT_NEAR(r.velocity.y, 1.6, 1e-12);
  const LpResult q = solve_velocity({}, 0, 2.0, {0.3, -0.4});
  EXPECT_EQ(q.velocity, (Vec2{0.3, -0.4}));
}

TEST(OrcaLp, CrowdConstraintSetsMatchGrid) {
  // Realistic sets: an agent packed among neighbours with random velocities,
  // lines from agent_half_plane; the program's answer against the grid.
  Rng rng(17, 3);
  const double speed = 2.0, h = 0.01, r = 3.0, tau = 10.0;
  const GridOracle grid{h, speed};
  int infeasible = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<OrcaLine> lines;
    const Vec2 va{rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5)};
    for (int k = 0; k < 10; ++k) {
      const double a = rng.uniform(-kPi, kPi), d = rng.uniform(3.05, 6.0);
      const Vec2 pb{d * std::cos(a), d * std::sin(a)};
      const Vec2 vb{rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5)};
      lines.push_back(agent_half_plane({0, 0}, va, pb, vb, r, tau, 0.25, 0.5));
    }
    const Vec2 pref{rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const LpResult res = solve_velocity(lines, 0, speed, pref);
    double grid_minimax = std::numeric_limits<double>::infinity(), grid_best = grid_minimax;
    grid.each([&](Vec2 g) {
      double m = 0.0;
      for (const auto& L : lines) m = std::max(m, -slack(L, g));
      grid_minimax = std::min(grid_minimax, m);
      if (m <= 0.0) grid_best = std::min(grid_best, norm(g - pref));
    });
    if (res.feasible) {
      EXPECT_LE(norm(res.velocity - pref), grid_best + 1e-9) << trial;
    } else {
      ++infeasible;
      EXPECT_NEAR(res.max_violation, grid_minimax, h) << trial;
    }
  }
  EXPECT_GT(infeasible, 3);
}
