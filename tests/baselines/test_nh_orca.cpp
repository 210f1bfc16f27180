// NH-ORCA's trackable set and controller against a numerical integration of
// the unicycle (fine Euler steps), sharing no code with the closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "mnav/baselines/orca.hpp"
#include "mnav/core/rng.hpp"

using namespace mnav;
using namespace mnav::baselines;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Largest distance between the robot and the holonomic point p = u t when
// the robot holds the controller's (v, w) until its heading matches u, then
// drives straight at |u|, over [0, horizon].
double simulated_error(Vec2 u, double v_max, double w_max, double T, double horizon) {
  const Action a = nh_tracking_control(u, 0.0, v_max, w_max, T);
  const double target = std::atan2(u.y, u.x);
  const double h = 1e-4;
  double x = 0, y = 0, th = 0, worst = 0;
  bool turning = std::abs(target) > 1e-12;
  for (double t = 0; t < horizon; t += h) {
    double v = a.a, w = a.b;
    if (!turning) {
      v = norm(u);
      w = 0.0;
    }
    x += v * std::cos(th) * h;
    y += v * std::sin(th) * h;
    th += w * h;
    if (turning && std::abs(th) >= std::abs(target)) {
      th = target;
      turning = false;
    }
    worst = std::max(worst, std::hypot(x - u.x * (t + h), y - u.y * (t + h)));
  }
  return worst;
}

}  // namespace

TEST(NhOrca, PolygonIsConvexAndContainsOrigin) {
  const auto poly = nh_trackable_polygon(1.0, 1.0, 0.06, 0.35, 32);
  ASSERT_GE(poly.size(), 3u);
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Vec2 a = poly[k], b = poly[(k + 1) % poly.size()], c = poly[(k + 2) % poly.size()];
    EXPECT_GT(cross(b - a, c - b), -1e-12);  // CCW, convex
    EXPECT_GT(cross(b - a, Vec2{} - a), 0.0);  // origin strictly inside
  }
  // Straight ahead the robot tracks at (nearly) full speed.
  double fwd = 0;
  for (Vec2 p : poly) if (std::abs(p.y) < 1e-9) fwd = std::max(fwd, p.x);
  EXPECT_GT(fwd, 0.9);
}

TEST(NhOrca, VelocitiesInThePolygonAreTrackedWithinEpsilon) {
  const double v_max = 1.0, w_max = 1.0, eps = 0.02, T = 0.35;
  const auto poly = nh_trackable_polygon(v_max, w_max, eps, T, 32);
  Rng rng(21, 5);
  int tested = 0;
  for (int k = 0; k < 400; ++k) {
    const Vec2 u{rng.uniform(-0.1, 1), rng.uniform(-0.3, 0.3)};
    bool inside = true;
    for (std::size_t m = 0; m < poly.size(); ++m)
      inside = inside && cross(poly[(m + 1) % poly.size()] - poly[m], u - poly[m]) >= 0.0;
    if (!inside) continue;
    ++tested;
    // 1e-4 s Euler steps: allow 1e-3 m of integration error.
    EXPECT_LE(simulated_error(u, v_max, w_max, T, 8.0), eps + 1e-3) << u.x << "," << u.y;
  }
  EXPECT_GT(tested, 20);
}

TEST(NhOrca, BoundIsTightAtTheBoundary) {
  // Just beyond the speed bound the error exceeds epsilon (the bound is not
  // merely conservative), checked where the error limit binds.
  const double v_max = 1.0, w_max = 1.0, eps = 0.02, T = 0.35;
  for (double phi : {0.4, 0.8, 1.5, 2.5}) {
    const double V = nh_max_tracking_speed(phi, v_max, w_max, eps, T);
    ASSERT_LT(V, v_max);
    const Vec2 u{1.1 * V * std::cos(phi), 1.1 * V * std::sin(phi)};
    EXPECT_GT(simulated_error(u, v_max, w_max, T, 8.0), eps) << phi;
    const Vec2 in{0.95 * V * std::cos(phi), 0.95 * V * std::sin(phi)};
    EXPECT_LT(simulated_error(in, v_max, w_max, T, 8.0), eps + 1e-4) << phi;
  }
}
