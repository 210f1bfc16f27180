// ORCA's linear programs (van den Berg et al. 2011, section 5): an
// incremental 2-D program over half-planes inside a speed disc, and the 3-D
// program that minimises the largest violation when the 2-D one is empty.
//
// The 2-D program adds constraints one at a time (Seidel / de Berg et al.,
// "Computational Geometry", ch. 4.3, without the random permutation: the
// constraints arrive nearest neighbour first, and a fixed order keeps the
// result independent of any random stream). When the optimum so far violates
// a new half-plane, the new optimum lies on that half-plane's boundary, so it
// is found by a 1-D program along the line.
#include <cmath>
#include <limits>

#include "mnav/baselines/orca_geometry.hpp"

namespace mnav::baselines {

namespace {

// Lines closer to parallel than this (|sin| of the angle) are treated as
// parallel; velocities are O(1) m/s, so this is far below any meaningful gap.
constexpr double kParallel = 1e-9;

// 1-D program on the boundary of lines[k], with lines[0, k) and the speed
// disc as constraints. Points on the line are q(t) = point + t * direction.
// Returns false when the feasible interval is empty.
bool solve_on_line(std::span<const OrcaLine> lines, std::size_t k, double speed, Vec2 target,
                   bool maximise_direction, Vec2& result) {
  const OrcaLine& L = lines[k];
  // |q(t)|^2 <= speed^2 is a quadratic in t: t^2 + 2 b t + (|p|^2 - speed^2) <= 0.
  const double b = dot(L.point, L.direction);
  const double disc = b * b + speed * speed - norm2(L.point);
  if (disc < 0.0) return false;  // the line misses the speed disc
  const double root = std::sqrt(disc);
  double lo = -b - root;
  double hi = -b + root;

  for (std::size_t j = 0; j < k; ++j) {
    const OrcaLine& M = lines[j];
    // slack_j(q(t)) = cross(dM, pL - pM) + t * cross(dM, dL) >= 0.
    const double c0 = cross(M.direction, L.point - M.point);
    const double c1 = cross(M.direction, L.direction);
    if (std::abs(c1) <= kParallel) {
      if (c0 < 0.0) return false;  // parallel and entirely outside line j
      continue;                    // parallel and entirely inside: no bound
    }
    const double t = -c0 / c1;
    if (c1 > 0.0) lo = std::max(lo, t);
    else hi = std::min(hi, t);
    if (lo > hi) return false;
  }

  if (maximise_direction) {
    result = L.point + L.direction * (dot(target, L.direction) > 0.0 ? hi : lo);
  } else {
    // Closest point to target on the line, clamped to the interval.
    double t = dot(L.direction, target - L.point);
    t = t < lo ? lo : (t > hi ? hi : t);
    result = L.point + L.direction * t;
  }
  return true;
}

}  // namespace

std::size_t solve_lp2(std::span<const OrcaLine> lines, double speed, Vec2 target,
                      bool maximise_direction, Vec2& result) {
  // Optimum of the speed disc alone.
  if (maximise_direction) {
    result = target * speed;  // target is a unit vector
  } else if (norm2(target) > speed * speed) {
    result = target * (speed / norm(target));
  } else {
    result = target;
  }
  for (std::size_t k = 0; k < lines.size(); ++k) {
    if (slack(lines[k], result) >= 0.0) continue;  // still optimal
    const Vec2 kept = result;
    if (!solve_on_line(lines, k, speed, target, maximise_direction, result)) {
      result = kept;
      return k;
    }
  }
  return lines.size();
}

void solve_lp3(std::span<const OrcaLine> lines, std::size_t num_hard, std::size_t first_failed,
               double speed, Vec2& result) {
  // The 3-D program in (v, d): minimise d subject to -slack_i(v) <= d for the
  // soft lines, slack >= 0 for the hard ones, |v| <= speed. It is solved
  // incrementally like the 2-D one: when soft line i is violated by more
  // than the current d, the new optimum has violation_i = d, and on that
  // set "violation_j <= violation_i" is a half-plane for each earlier j (its
  // boundary bisects lines i and j). Maximising slack_i over those
  // half-planes is a 2-D program in direction mode.
  double worst = 0.0;
  std::vector<OrcaLine> projected;
  for (std::size_t i = first_failed; i < lines.size(); ++i) {
    const OrcaLine& Li = lines[i];
    if (-slack(Li, result) <= worst) continue;  // already within the current bound

    projected.assign(lines.begin(), lines.begin() + static_cast<std::ptrdiff_t>(num_hard));
    for (std::size_t j = num_hard; j < i; ++j) {
      const OrcaLine& Lj = lines[j];
      OrcaLine bis;
      const double det = cross(Li.direction, Lj.direction);
      if (std::abs(det) <= kParallel) {
        // Parallel, same orientation: violation_j - violation_i is constant
        // and line j was handled before with a bound at least as large.
        if (dot(Li.direction, Lj.direction) > 0.0) continue;
        // Opposite orientation: equal violation on the middle line.
        bis.point = (Li.point + Lj.point) * 0.5;
      } else {
        // Both violations are zero where the lines cross.
        bis.point = Li.point + Li.direction * (cross(Lj.direction, Li.point - Lj.point) / det);
      }
      // slack_j - slack_i = cross(dj - di, v - X): permitted on its left.
      const Vec2 d = Lj.direction - Li.direction;
      bis.direction = d / norm(d);
      projected.push_back(bis);
    }

    const Vec2 kept = result;
    // Direction of steepest slack increase for line i: its left normal.
    const Vec2 inward{-Li.direction.y, Li.direction.x};
    if (solve_lp2(projected, speed, inward, true, result) < projected.size()) {
      // The program contains `kept` by construction, so failure can only be
      // round-off; keep the previous result.
      result = kept;
    }
    worst = -slack(Li, result);
  }
}

LpResult solve_velocity(std::span<const OrcaLine> lines, std::size_t num_hard, double speed,
                        Vec2 preferred) {
  LpResult r;
  const std::size_t failed = solve_lp2(lines, speed, preferred, false, r.velocity);
  if (failed < lines.size()) {
    r.feasible = false;
    solve_lp3(lines, num_hard, failed, speed, r.velocity);
    double worst = 0.0;
    for (std::size_t k = num_hard; k < lines.size(); ++k) worst = std::max(worst, -slack(lines[k], r.velocity));
    r.max_violation = worst;
  }
  return r;
}

}  // namespace mnav::baselines
