// The paper's five benchmark families and the first training families
// (the tight-space ones are in generators_training.cpp). Geometry and its
// reasons are in docs/scenarios.md; keep the two in step.
#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>

#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"
#include "mnav/core/rng.hpp"
#include "mnav/core/scenario.hpp"

namespace mnav {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

// Helpers shared with generators_training.cpp, which declares them again.
namespace gen {

// Axis-aligned rectangle [x0, x1] x [y0, y1], CCW.
Polygon rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

// Rectangle of size w x h centred at c, rotated by a.
Polygon box(Vec2 c, double w, double h, double a) {
  const double ca = std::cos(a), sa = std::sin(a);
  Polygon p;
  for (auto [u, v] : {std::pair{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}}) {
    const double x = u * w, y = v * h;
    p.push_back({c.x + ca * x - sa * y, c.y + sa * x + ca * y});
  }
  return p;
}

// Four walls of thickness t enclosing the open box [x0, x1] x [y0, y1].
void enclose(Scenario& s, double x0, double y0, double x1, double y1, double t) {
  s.obstacles.push_back(rect(x0 - t, y0 - t, x1 + t, y0));  // bottom
  s.obstacles.push_back(rect(x0 - t, y1, x1 + t, y1 + t));  // top
  s.obstacles.push_back(rect(x0 - t, y0, x0, y1));          // left
  s.obstacles.push_back(rect(x1, y0, x1 + t, y1));          // right
}

void add_agent(Scenario& s, Vec2 start, double theta, Vec2 goal) {
  AgentSpec a;
  a.start = start;
  a.theta = wrap_angle(theta);
  a.goal = goal;
  a.params = s.robot;
  s.agents.push_back(a);
}

// Rejection-samples n (start, goal) pairs: draw(k) proposes one for agent k;
// it is kept when ok(start, goal) holds and start and goal are 0.3 m
// (surface to surface) clear of the starts / goals kept so far; each kept
// agent gets a random heading.
using PairDraw = std::function<std::pair<Vec2, Vec2>(int)>;
using PairOk = std::function<bool(Vec2, Vec2)>;
void place_pairs(Scenario& s, Rng& rng, int n, const std::string& family, const PairDraw& draw,
                 const PairOk& ok) {
  const double gap = 2 * s.robot.radius + 0.3;
  std::vector<Vec2> starts, goals;
  auto clear = [&](Vec2 p, const std::vector<Vec2>& others) {
    for (const auto& q : others)
      if (norm(p - q) < gap) return false;
    return true;
  };
  for (int k = 0; k < n; ++k) {
    for (int tries = 0;; ++tries) {
      if (tries > 100000)
        throw Error("", "--agents", family + ": cannot place " + std::to_string(n) + " agents");
      const auto [st, g] = draw(k);
      if (!ok(st, g) || !clear(st, starts) || !clear(g, goals)) continue;
      starts.push_back(st);
      goals.push_back(g);
      add_agent(s, st, rng.uniform(-kPi, kPi), g);
      break;
    }
  }
}

void check_count(const std::string& family, int n, int lo, int hi) {
  if (n < lo || n > hi)
    throw Error("", "--agents", family + " supports " + std::to_string(lo) + " to " +
                                    std::to_string(hi) + " agents, got " + std::to_string(n));
}

Scenario base(const std::string& family, int n, std::uint64_t seed) {
  Scenario s;
  s.name = family + "-" + std::to_string(n) + "-s" + std::to_string(seed);
  s.seed = seed;
  s.config.dt = 0.1;
  s.config.goal_tolerance = 0.1;
  s.robot = AgentParams{};  // R = 0.12 m, 1 m/s, 1 rad/s, differential
  s.policy.type = "straight";
  return s;
}

/// Builds a member of the families in generators_training.cpp into `out`;
/// false for another name.
bool training_scene(const std::string& family, int n, std::uint64_t seed, Scenario& out);

}  // namespace gen

namespace {

using namespace gen;

Scenario circle(int n, std::uint64_t seed) {
  check_count("circle", n, 2, 1000000);  // the circle grows with n: any count fits
  Scenario s = base("circle", n, seed);
  // The paper: 8 m up to 70 agents, 12 m for 80-90; beyond, keep 0.84 m of
  // arc per agent (the spacing of 90 agents on 12 m).
  const double radius = n <= 70 ? 8.0 : std::max(12.0, n * 0.84 / (2.0 * kPi));
  s.config.time_limit = 10.0 * radius;
  Rng rng(seed, 1);
  const double phase = seed == 0 ? 0.0 : rng.uniform(0.0, 2.0 * kPi / n);
  for (int k = 0; k < n; ++k) {
    const double a = phase + 2.0 * kPi * k / n;
    const Vec2 p{radius * std::cos(a), radius * std::sin(a)};
    add_agent(s, p, a + kPi, -p);
  }
  return s;
}

Scenario corridor(int n, std::uint64_t seed) {
  check_count("corridor", n, 2, 40);
  Scenario s = base("corridor", n, seed);
  s.config.time_limit = 100.0;
  // Hall [-7, 7] x [-3.5, 3.5]; a 2 m thick wall at x in [-1, 1] with two
  // 0.7 m corridors centred at y = +-1.5.
  enclose(s, -7.0, -3.5, 7.0, 3.5, 0.2);
  const double half = 0.35;
  s.obstacles.push_back(rect(-1.0, -3.5, 1.0, -1.5 - half));
  s.obstacles.push_back(rect(-1.0, -1.5 + half, 1.0, 1.5 - half));
  s.obstacles.push_back(rect(-1.0, 1.5 + half, 1.0, 3.5));
  Rng rng(seed, 2);
  const int left = (n + 1) / 2, right = n - left;
  // Slots in 5 rows 0.6 m apart, columns 0.6 m apart from x = -3.5 outward;
  // each group fills the mirror image of the other's slots.
  auto slot = [](int k) { return Vec2{-3.5 - 0.6 * (k / 5), -1.2 + 0.6 * (k % 5)}; };
  auto jitter = [&] { return Vec2{rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1)}; };
  std::vector<Vec2> a_start, b_start;
  for (int k = 0; k < left; ++k) a_start.push_back(slot(k) + jitter());
  for (int k = 0; k < left; ++k) {
    const Vec2 m{-slot(k).x, slot(k).y};
    b_start.push_back(m + jitter());
  }
  // Group A (left) heads for group B's slots and B for A's: they exchange.
  for (int k = 0; k < left; ++k) add_agent(s, a_start[k], 0.0, b_start[k]);
  for (int k = 0; k < right; ++k) add_agent(s, b_start[k], kPi, a_start[k]);
  return s;
}

Scenario room(int n, std::uint64_t seed) {
  check_count("room", n, 1, 40);
  Scenario s = base("room", n, seed);
  s.config.time_limit = 80.0;
  enclose(s, -6.0, -6.0, 6.0, 6.0, 0.2);
  Rng rng(seed, 3);
  // Pillars on a staggered grid (pitch 1.5 m, odd columns shifted 0.75 m),
  // sides 0.4-0.6 m, random rotation, centres jittered +-0.1 m: every gap
  // stays >= 0.45 m, wide enough for one 0.24 m robot.
  for (int c = 0; c < 5; ++c) {
    const double x = -3.0 + 1.5 * c;
    const bool odd = c % 2 == 1;
    const int rows = odd ? 6 : 7;
    for (int r = 0; r < rows; ++r) {
      const double y = (odd ? -3.75 : -4.5) + 1.5 * r;
      const Vec2 ctr{x + rng.uniform(-0.1, 0.1), y + rng.uniform(-0.1, 0.1)};
      s.obstacles.push_back(box(ctr, rng.uniform(0.4, 0.6), rng.uniform(0.4, 0.6), rng.uniform(0.0, kPi)));
    }
  }
  // Starts in one or two columns on the left, goals straight across.
  const int per_col = std::min(n, 20);
  for (int k = 0; k < n; ++k) {
    const int col = k / per_col, row = k % per_col;
    const int in_col = std::min(per_col, n - col * per_col);
    const double y = in_col == 1 ? 0.0 : -4.5 + 9.0 * row / (in_col - 1);
    const Vec2 st{-5.0 - 0.6 * col, y}, g{5.0 + 0.6 * col, y};
    add_agent(s, st, 0.0, g);
  }
  return s;
}

Scenario random_scene(int n, std::uint64_t seed) {
  check_count("random", n, 1, 200);
  Scenario s = base("random", n, seed);
  s.config.time_limit = 80.0;
  Rng rng(seed, 4);
  const double r = s.robot.radius;
  // Six rectangles, 0.4-1.5 m a side, any orientation, 0.6 m clear of each other.
  std::vector<std::pair<Vec2, double>> circles;  // circumcircles of placed obstacles
  for (int tries = 0; s.obstacles.size() < 6 && tries < 10000; ++tries) {
    const double w = rng.uniform(0.4, 1.5), h = rng.uniform(0.4, 1.5);
    const Vec2 c{rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0)};
    const double a = rng.uniform(0.0, kPi);
    const double cr = 0.5 * std::sqrt(w * w + h * h);
    bool ok = true;
    for (const auto& [c2, r2] : circles) ok = ok && norm(c - c2) > cr + r2 + 0.6;
    if (!ok) continue;
    circles.emplace_back(c, cr);
    s.obstacles.push_back(box(c, w, h, a));
  }
  // Starts and goals uniform in [-6, 6]^2, 0.2 m clear of obstacles, 0.3 m
  // clear of each other, each goal at least 3 m from its start.
  const double area = 6.0 + 0.4 * std::max(0, n - 50) / 10.0;
  auto off_obstacles = [&](Vec2 p) {
    for (const auto& o : s.obstacles)
      if (disc_meets_polygon(p, r + 0.2, o)) return false;
    return true;
  };
  place_pairs(
      s, rng, n, "random",
      [&](int) {
        const Vec2 st{rng.uniform(-area, area), rng.uniform(-area, area)};
        const Vec2 g{rng.uniform(-area, area), rng.uniform(-area, area)};
        return std::pair{st, g};
      },
      [&](Vec2 st, Vec2 g) { return norm(g - st) >= 3.0 && off_obstacles(st) && off_obstacles(g); });
  return s;
}

Scenario evacuation(int n, std::uint64_t seed) {
  check_count("evacuation", n, 1, 60);
  Scenario s = base("evacuation", n, seed);
  s.config.time_limit = 100.0;
  // Room [-3, 3]^2 behind 0.2 m walls; one 0.7 m door in the right wall at y = 0.
  const double t = 0.2, half = 0.35;
  s.obstacles.push_back(rect(-3.0 - t, -3.0 - t, 3.0 + t, -3.0));
  s.obstacles.push_back(rect(-3.0 - t, 3.0, 3.0 + t, 3.0 + t));
  s.obstacles.push_back(rect(-3.0 - t, -3.0, -3.0, 3.0));
  s.obstacles.push_back(rect(3.0, -3.0, 3.0 + t, -half));
  s.obstacles.push_back(rect(3.0, half, 3.0 + t, 3.0));
  Rng rng(seed, 5);
  const double r = s.robot.radius;
  std::vector<Vec2> starts;
  for (int k = 0; k < n; ++k) {
    for (int tries = 0;; ++tries) {
      if (tries > 100000) throw Error("", "--agents", "evacuation: cannot place agents");
      const Vec2 p{rng.uniform(-2.6, 2.6), rng.uniform(-2.6, 2.6)};
      bool ok = true;
      for (const auto& q : starts) ok = ok && norm(p - q) >= 2 * r + 0.3;
      if (!ok) continue;
      starts.push_back(p);
      break;
    }
  }
  // Goals outside the door: columns 0.6 m apart from x = 4.5, rows of 7.
  std::vector<Vec2> goals;
  for (int k = 0; k < n; ++k) goals.push_back({4.5 + 0.6 * (k / 7), -1.8 + 0.6 * (k % 7)});
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
  for (int k = 0; k < n; ++k) add_agent(s, starts[k], rng.uniform(-kPi, kPi), goals[order[k]]);
  return s;
}

// Training: random starts and goals in free space (stage 1 of the paper's
// curriculum). The square's side grows with sqrt(N): about 4 m^2 per robot.
Scenario free_space(int n, std::uint64_t seed) {
  check_count("free", n, 1, 500);
  Scenario s = base("free", n, seed);
  const double half = std::max(3.0, std::sqrt(4.0 * n) / 2.0);
  s.config.time_limit = std::max(40.0, 6.0 * half);
  Rng rng(seed, 6);
  place_pairs(
      s, rng, n, "free",
      [&](int) {
        const Vec2 st{rng.uniform(-half, half), rng.uniform(-half, half)};
        const Vec2 g{rng.uniform(-half, half), rng.uniform(-half, half)};
        return std::pair{st, g};
      },
      [&](Vec2 st, Vec2 g) { return norm(g - st) >= std::min(2.0, half); });
  return s;
}

// The training halls: [-6, 6] x [-4, 4] behind walls, split at x = 0 by a
// wall of thickness t with the given gaps (centre height, width), sorted by
// height.
void hall_with_wall(Scenario& s, double t, const std::vector<std::pair<double, double>>& gaps) {
  enclose(s, -6.0, -4.0, 6.0, 4.0, 0.2);
  double y = -4.0;
  for (const auto& [gy, w] : gaps) {
    s.obstacles.push_back(rect(-t / 2, y, t / 2, gy - w / 2));
    y = gy + w / 2;
  }
  s.obstacles.push_back(rect(-t / 2, y, t / 2, 4.0));
}

// Robots alternate sides of the hall's wall; each starts `near` to 5.5 m from
// x = 0 and goes to a random point as far on the other side.
void cross_the_wall(Scenario& s, Rng& rng, int n, const std::string& family, double near) {
  place_pairs(
      s, rng, n, family,
      [&](int k) {
        const double side = k % 2 == 0 ? -1.0 : 1.0;
        const Vec2 st{side * rng.uniform(near, 5.5), rng.uniform(-3.5, 3.5)};
        const Vec2 g{-side * rng.uniform(near, 5.5), rng.uniform(-3.5, 3.5)};
        return std::pair{st, g};
      },
      [](Vec2, Vec2) { return true; });
}

// Training: a wall across the hall with one gap (0.5-1.2 m wide, random
// height); half the robots start on each side and cross to random goals on
// the other side (stage 2: narrow passages).
Scenario passage(int n, std::uint64_t seed) {
  check_count("passage", n, 1, 40);
  Scenario s = base("passage", n, seed);
  s.config.time_limit = 80.0;
  Rng rng(seed, 7);
  const double gap = rng.uniform(0.5, 1.2), gy = rng.uniform(-2.5, 2.5);
  const double t = rng.uniform(0.2, 1.0);  // wall thickness
  hall_with_wall(s, t, {{gy, gap}});
  cross_the_wall(s, rng, n, "passage", 1.5);
  return s;
}

// Training: a wall across the hall with two gaps (0.5-1.0 m wide, centres at
// least 2 m apart, random heights); half the robots start on each side and
// cross to random goals on the other side, so a robot must pick a gap and
// meet the robots coming the other way in it or avoid them.
Scenario passages(int n, std::uint64_t seed) {
  check_count("passages", n, 1, 40);
  Scenario s = base("passages", n, seed);
  s.config.time_limit = 80.0;
  Rng rng(seed, 9);
  const double t = rng.uniform(0.5, 2.0);  // wall thickness: the corridors' length
  double w1 = rng.uniform(0.5, 1.0), w2 = rng.uniform(0.5, 1.0);
  double y1 = rng.uniform(-3.0, 3.0), y2 = 0.0;
  do y2 = rng.uniform(-3.0, 3.0);
  while (std::abs(y2 - y1) < 2.0);
  if (y1 > y2) std::swap(y1, y2), std::swap(w1, w2);
  hall_with_wall(s, t, {{y1, w1}, {y2, w2}});
  cross_the_wall(s, rng, n, "passages", t / 2 + 1.0);
  return s;
}

// Training: position exchange. Robots on a ring of random radius (3-6 m) at
// random angles, each heading for the far side of the ring, its goal turned
// by up to 0.3 rad from the antipode, so all paths meet near the centre
// (the crossing the benchmarks' circle family tests, with neither its radius
// nor its even spacing).
Scenario swap(int n, std::uint64_t seed) {
  check_count("swap", n, 2, 60);
  Scenario s = base("swap", n, seed);
  Rng rng(seed, 8);
  const double radius = std::max(rng.uniform(3.0, 6.0), (2 * s.robot.radius + 0.3) * n / kPi);
  s.config.time_limit = 10.0 * radius;
  place_pairs(
      s, rng, n, "swap",
      [&](int) {
        const double a = rng.uniform(-kPi, kPi), b = a + kPi + rng.uniform(-0.3, 0.3);
        return std::pair{Vec2{radius * std::cos(a), radius * std::sin(a)},
                         Vec2{radius * std::cos(b), radius * std::sin(b)}};
      },
      [](Vec2, Vec2) { return true; });
  return s;
}

// The n points of a hexagonal lattice of spacing a nearest its centre, ties
// broken by position so the order never depends on rounding.
std::vector<Vec2> hex_lattice(int n, double a) {
  const int span = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)))) + 2;
  std::vector<Vec2> lattice;
  for (int j = -span; j <= span; ++j)
    for (int i = -span; i <= span; ++i) lattice.push_back({a * (i + 0.5 * j), a * (std::sqrt(3.0) / 2.0) * j});
  std::stable_sort(lattice.begin(), lattice.end(), [](Vec2 p, Vec2 q) {
    const double dp = p.x * p.x + p.y * p.y, dq = q.x * q.x + q.y * q.y;
    if (std::abs(dp - dq) > 1e-9) return dp < dq;
    return p.y != q.y ? p.y < q.y : p.x < q.x;
  });
  lattice.resize(static_cast<std::size_t>(n));
  return lattice;
}

// A formation of m robots: the first m lattice points turned by a random
// angle, each jittered by up to `jitter` per axis. Grows rho to the
// formation's radius, jitter included.
std::vector<Vec2> formation(Rng& rng, const std::vector<Vec2>& lattice, int m, double jitter, double& rho) {
  const double turn = rng.uniform(-kPi, kPi), c = std::cos(turn), sn = std::sin(turn);
  std::vector<Vec2> out;
  for (int q = 0; q < m; ++q) {
    const Vec2 p = lattice[static_cast<std::size_t>(q)];
    const Vec2 o{c * p.x - sn * p.y + rng.uniform(-jitter, jitter), sn * p.x + c * p.y + rng.uniform(-jitter, jitter)};
    out.push_back(o);
    rho = std::max(rho, norm(o));
  }
  return out;
}

// Packed groups crossing: 2-4 groups, each a hexagonal lattice of robots
// 0.5-0.8 m apart (centre to centre, jittered by up to 6 cm per axis), set
// round the origin at distance D and sent, formation kept, to the point
// opposite their centre, all turned by one angle of up to 0.3 rad. About
// 0.2-0.55 m^2 per robot inside a group, where the families placed by
// rejection leave 0.75 or more, so the crossing is dense the way a crowd
// is: robots abreast must hold their lane while the other groups pass
// through theirs.
Scenario groups(int n, std::uint64_t seed) {
  check_count("groups", n, 2, 80);
  Scenario s = base("groups", n, seed);
  Rng rng(seed, 14);
  const int k = std::min(n, 2 + static_cast<int>(rng.below(3)));
  const double a = rng.uniform(0.5, 0.8), jitter = 0.06;
  const std::vector<Vec2> lattice = hex_lattice((n + k - 1) / k, a);
  std::vector<std::vector<Vec2>> offsets;
  double rho = 0.0;  // the largest group's radius, jitter included
  for (int g = 0; g < k; ++g) offsets.push_back(formation(rng, lattice, n / k + (g < n % k ? 1 : 0), jitter, rho));
  // Centres 2 pi / k apart, each turned by up to 0.2 rad: neighbouring
  // groups keep 0.6 m between their discs at any turn.
  const double spread = 0.2;
  const double dist = std::max(rng.uniform(3.0, 6.0), (rho + 0.3) / std::sin(kPi / k - spread));
  // One turn of the goals for all groups, so the goal regions keep the
  // starts' separation.
  const double phase = rng.uniform(-kPi, kPi), turn = rng.uniform(-0.3, 0.3);
  for (int g = 0; g < k; ++g) {
    const double at = phase + 2.0 * kPi * g / k + rng.uniform(-spread, spread);
    const Vec2 centre{dist * std::cos(at), dist * std::sin(at)};
    const double to = at + kPi + turn;
    const Vec2 target{dist * std::cos(to), dist * std::sin(to)};
    for (const Vec2& o : offsets[static_cast<std::size_t>(g)]) {
      const Vec2 start = centre + o, goal = target + o;
      const Vec2 d = goal - start;
      add_agent(s, start, std::atan2(d.y, d.x) + rng.uniform(-0.3, 0.3), goal);
    }
  }
  s.config.time_limit = std::ceil(10.0 * dist + 10.0);
  return s;
}

// Training: two packed groups meet at a wall. The hall of `passages`, its
// wall 0.5-2 m thick with 1-3 gaps 0.5-1 m wide (centres 2 m apart or
// more); one formation (as in `groups`, 0.5-0.7 m apart) on each side, each
// sent, formation kept, to a random place on the other side. Both flows
// arrive at the gaps at once, as whole groups, so a robot must find the
// gap the other group leaves it, or pass its robots in one, rather than
// meet robots one at a time as in `passages`.
Scenario bottleneck(int n, std::uint64_t seed) {
  check_count("bottleneck", n, 2, 40);
  Scenario s = base("bottleneck", n, seed);
  Rng rng(seed, 15);
  const double t = rng.uniform(0.5, 2.0);
  const int k = 1 + static_cast<int>(rng.below(3));
  // Centres uniform over the placements in [-3, 3] that keep 2 m between
  // neighbours: k sorted draws from a range shortened by 2 (k - 1), each
  // moved up by 2 m per gap below it.
  std::vector<double> ys;
  for (int g = 0; g < k; ++g) ys.push_back(rng.uniform(-3.0, 3.0 - 2.0 * (k - 1)));
  std::sort(ys.begin(), ys.end());
  std::vector<std::pair<double, double>> gaps;
  for (int g = 0; g < k; ++g) gaps.emplace_back(ys[static_cast<std::size_t>(g)] + 2.0 * g, rng.uniform(0.5, 1.0));
  hall_with_wall(s, t, gaps);
  const double a = rng.uniform(0.5, 0.7), jitter = 0.06;
  const std::vector<Vec2> lattice = hex_lattice((n + 1) / 2, a);
  double rho = 0.0;
  const std::vector<Vec2> group[2] = {formation(rng, lattice, (n + 1) / 2, jitter, rho),
                                      formation(rng, lattice, n / 2, jitter, rho)};
  // A formation's centre on one side: its discs 0.6 m clear of the wall and
  // 0.06 m clear of the hall's walls.
  const double edge = s.robot.radius + 0.06;
  const double near = t / 2 + rho + s.robot.radius + 0.6, far = 6.0 - edge - rho, high = 4.0 - edge - rho;
  auto place = [&](double side) { return Vec2{side * rng.uniform(near, far), rng.uniform(-high, high)}; };
  for (int g = 0; g < 2; ++g) {
    const double side = g == 0 ? -1.0 : 1.0;
    const Vec2 centre = place(side), target = place(-side);
    for (const Vec2& o : group[g]) {
      const Vec2 d = target - centre;
      add_agent(s, centre + o, std::atan2(d.y, d.x) + rng.uniform(-0.3, 0.3), target + o);
    }
  }
  s.config.time_limit = std::ceil(40.0 + 4.0 * n / k);
  return s;
}

}  // namespace

const std::vector<std::string>& training_families() {
  static const std::vector<std::string> f{"free",    "passage", "passages", "swap",   "hallway",
                                          "junction", "doorway", "clutter",  "groups", "bottleneck"};
  return f;
}

const std::vector<std::string>& scenario_families() {
  static const std::vector<std::string> f{"circle", "corridor", "room", "random", "evacuation"};
  return f;
}

std::vector<int> paper_agent_counts(const std::string& family) {
  if (family == "circle") return {30, 40, 50, 60, 70, 80, 90};
  if (family == "corridor") return {8, 12, 16, 20};
  if (family == "room") return {5, 10, 15, 20};
  if (family == "random") return {20, 30, 40, 50};
  if (family == "evacuation") return {6};
  if (family == "free") return {20};
  if (family == "passage") return {10};
  if (family == "swap") return {20};
  if (family == "passages") return {10};
  if (family == "hallway") return {12};
  if (family == "junction") return {12};
  if (family == "doorway") return {12};
  if (family == "clutter") return {20};
  if (family == "groups") return {30};
  if (family == "bottleneck") return {20};
  throw Error("", "family", "unknown scenario family '" + family +
                                "' (available: circle, corridor, room, random, evacuation; "
                                "training: free, passage, passages, swap, hallway, junction, "
                                "doorway, clutter, groups, bottleneck)");
}

Scenario generate_scenario(const std::string& family, int agents, std::uint64_t seed) {
  Scenario s;
  if (family == "circle") s = circle(agents, seed);
  else if (family == "corridor") s = corridor(agents, seed);
  else if (family == "room") s = room(agents, seed);
  else if (family == "random") s = random_scene(agents, seed);
  else if (family == "evacuation") s = evacuation(agents, seed);
  else if (family == "free") s = free_space(agents, seed);
  else if (family == "passage") s = passage(agents, seed);
  else if (family == "swap") s = swap(agents, seed);
  else if (family == "groups") s = groups(agents, seed);
  else if (family == "bottleneck") s = bottleneck(agents, seed);
  else if (family == "passages") s = passages(agents, seed);
  else if (gen::training_scene(family, agents, seed, s)) {}
  else paper_agent_counts(family);  // throws the unknown-family error
  for (auto& o : s.obstacles) o = normalize_polygon(o, "obstacles");
  validate_scenario(s);
  return s;
}

}  // namespace mnav
