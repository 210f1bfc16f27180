// Training families for tight spaces: hallway, junction, doorway, clutter.
// Geometry and its reasons are in docs/scenarios.md ("Training families");
// keep the two in step. Each is drawn in a local frame whose free space is a
// union of axis-aligned boxes, then turned by a random angle, so no fixed
// scene (a benchmark or a test scene in scenarios/tight/) is reproduced.
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "mnav/core/geometry.hpp"
#include "mnav/core/rng.hpp"
#include "mnav/core/scenario.hpp"

namespace mnav::gen {

// Helpers defined in generators.cpp (a signature that differs there fails
// to link).
Polygon rect(double x0, double y0, double x1, double y1);
Polygon box(Vec2 c, double w, double h, double a);
void add_agent(Scenario& s, Vec2 start, double theta, Vec2 goal);
using PairDraw = std::function<std::pair<Vec2, Vec2>(int)>;
using PairOk = std::function<bool(Vec2, Vec2)>;
void place_pairs(Scenario& s, Rng& rng, int n, const std::string& family, const PairDraw& draw,
                 const PairOk& ok);
void check_count(const std::string& family, int n, int lo, int hi);
Scenario base(const std::string& family, int n, std::uint64_t seed);

namespace {

constexpr double kPi = 3.14159265358979323846;
// Sampled points keep this much from the edges of their box (robot radius
// plus 6 cm), so start and goal discs stay clear of the walls.
constexpr double kEdge = 0.12 + 0.06;
// Room a robot needs when starts are drawn by rejection (0.54 m apart,
// centre to centre): 0.75 m^2 in open space, 1.1 m of length in a corridor
// too narrow for two abreast. About half the jamming density of random
// sequential placement, so the sampler never stalls.
constexpr double kAreaPerRobot = 0.75;
constexpr double kLengthPerRobot = 1.1;

// Axis-aligned box [x0, x1] x [y0, y1].
struct Box {
  double x0, y0, x1, y1;
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
  Box shrunk(double m) const { return {x0 + m, y0 + m, x1 - m, y1 - m}; }
  double area() const { return std::max(0.0, width()) * std::max(0.0, height()); }
  Vec2 centre() const { return {0.5 * (x0 + x1), 0.5 * (y0 + y1)}; }
};

Box bounds(Vec2 a, Vec2 b) {
  return {std::min(a.x, b.x), std::min(a.y, b.y), std::max(a.x, b.x), std::max(a.y, b.y)};
}

// Appends the pieces of a outside b (up to four).
void subtract(const Box& a, const Box& b, std::vector<Box>& out) {
  if (b.x1 <= a.x0 || b.x0 >= a.x1 || b.y1 <= a.y0 || b.y0 >= a.y1) {
    out.push_back(a);
    return;
  }
  if (b.x0 > a.x0) out.push_back({a.x0, a.y0, b.x0, a.y1});
  if (b.x1 < a.x1) out.push_back({b.x1, a.y0, a.x1, a.y1});
  const double lo = std::max(a.x0, b.x0), hi = std::min(a.x1, b.x1);
  if (b.y0 > a.y0) out.push_back({lo, a.y0, hi, b.y0});
  if (b.y1 < a.y1) out.push_back({lo, b.y1, hi, a.y1});
}

// The four wall strips just outside b, of thickness l, r, d, u on its left,
// right, bottom and top; the bottom and top strips cover the corners.
void rim(std::vector<Box>& strips, const Box& b, double l, double r, double d, double u) {
  strips.push_back({b.x0 - l, b.y0 - d, b.x1 + r, b.y0});
  strips.push_back({b.x0 - l, b.y1, b.x1 + r, b.y1 + u});
  strips.push_back({b.x0 - l, b.y0, b.x0, b.y1});
  strips.push_back({b.x1, b.y0, b.x1 + r, b.y1});
}

// Walls: the strips minus the free space (a union of boxes that overlap
// where they connect). Pieces thinner than 1 mm are dropped: such a slit in
// a wall is far too narrow for a robot.
void build_walls(Scenario& s, const std::vector<Box>& strips, const std::vector<Box>& open) {
  for (const Box& strip : strips) {
    std::vector<Box> pieces{strip};
    for (const Box& o : open) {
      std::vector<Box> next;
      for (const Box& p : pieces) subtract(p, o, next);
      pieces.swap(next);
    }
    for (const Box& p : pieces)
      if (p.width() > 1e-3 && p.height() > 1e-3) s.obstacles.push_back(rect(p.x0, p.y0, p.x1, p.y1));
  }
}

// A box of depth `depth` and width `width` beyond the point `end` in the
// axis direction `out`, its middle shifted sideways by `offset`.
Box room_beyond(Vec2 end, Vec2 out, double depth, double width, double offset) {
  const Vec2 side{-out.y, out.x};
  return bounds(end + side * (offset - width / 2), end + out * depth + side * (offset + width / 2));
}

bool off_obstacles(const Scenario& s, Vec2 p, double margin) {
  for (const auto& o : s.obstacles)
    if (disc_meets_polygon(p, s.robot.radius + margin, o)) return false;
  return true;
}

// Moves the local frame: p -> R(phi) (p - shift) for obstacles, starts,
// goals, and turns headings by phi.
void place_frame(Scenario& s, Vec2 shift, double phi) {
  const double c = std::cos(phi), sn = std::sin(phi);
  auto tf = [&](Vec2 p) {
    const Vec2 q = p - shift;
    return Vec2{c * q.x - sn * q.y, sn * q.x + c * q.y};
  };
  for (auto& o : s.obstacles)
    for (auto& v : o) v = tf(v);
  for (auto& a : s.agents) {
    a.start = tf(a.start);
    a.goal = tf(a.goal);
    a.theta = wrap_angle(a.theta + phi);
  }
}

// A straight corridor piece: centre line from `from` along the unit axis
// direction `dir` for `length` m, `width` wide. Points are addressed by the
// distance along it and a signed sideways offset.
struct Leg {
  Vec2 from, dir;
  double length, width;
  Vec2 at(double u, double y) const { return from + dir * u + Vec2{-dir.y, dir.x} * y; }
  // Free-space box from `back` m before the start to `ahead` m past the end.
  Box open(double back, double ahead) const {
    return bounds(at(-back, -width / 2), at(length + ahead, width / 2));
  }
  // Robots that fit between distances u0 and u1 (see kAreaPerRobot).
  double capacity(double u0, double u1) const {
    const double len = std::max(0.0, u1 - u0), band = width - 2 * kEdge;
    return std::max(len / kLengthPerRobot, len * band / kAreaPerRobot);
  }
};

// Where starts (or goals) of one group are drawn: stretches of corridor and
// rooms, each chosen in proportion to the robots it holds.
struct Region {
  struct Stretch {
    Leg leg;
    double u0, u1;
  };
  std::vector<Stretch> stretches;
  std::vector<Box> rooms;
  double capacity() const {
    double c = 0;
    for (const auto& st : stretches) c += st.leg.capacity(st.u0, st.u1);
    for (const auto& b : rooms) c += b.shrunk(kEdge).area() / kAreaPerRobot;
    return c;
  }
  Vec2 sample(Rng& rng) const {
    double pick = rng.uniform(0.0, capacity());
    for (const auto& st : stretches) {
      pick -= st.leg.capacity(st.u0, st.u1);
      if (pick < 0) {
        const double half = st.leg.width / 2 - kEdge;
        return st.leg.at(rng.uniform(st.u0, st.u1), rng.uniform(-half, half));
      }
    }
    for (const auto& b : rooms) {
      pick -= b.shrunk(kEdge).area() / kAreaPerRobot;
      if (pick < 0 || &b == &rooms.back()) {
        const Box in = b.shrunk(kEdge);
        return {rng.uniform(in.x0, in.x1), rng.uniform(in.y0, in.y1)};
      }
    }
    const auto& st = stretches.back();  // only reached through round-off
    return st.leg.at(st.u1, 0.0);
  }
};

// A room at the end of a corridor (or arm): absent unless the robots need it
// or the draw asks for it.
struct EndRoom {
  bool present = false;
  double depth = 0, width = 0, offset = 0;
  // Draws a room at least `corridor_width` + 0.6 m wide.
  void draw(Rng& rng, double corridor_width) {
    present = true;
    depth = rng.uniform(1.2, 2.5);
    width = rng.uniform(corridor_width + 0.6, corridor_width + 3.0);
    offset = rng.uniform(-0.5, 0.5) * (width - corridor_width);
  }
  // Makes the room (drawing it first if absent) hold `robots` more robots.
  void fit(Rng& rng, double corridor_width, double robots) {
    if (robots <= 0) return;
    if (!present) draw(rng, corridor_width);
    const double need = robots * kAreaPerRobot;
    for (int i = 0; i < 100 && (depth - 2 * kEdge) * (width - 2 * kEdge) < need; ++i) {
      depth *= 1.1;
      width *= 1.1;
      offset *= 1.1;
    }
  }
  Box box(Vec2 end, Vec2 out) const { return room_beyond(end, out, depth, width, offset); }
};

// A random max_speed below the default for a share of the agents (drawn per
// scene), so that robots catch up with slower ones ahead; returns the
// lowest max_speed in the scene.
double slow_some(Scenario& s, Rng& rng, std::size_t first) {
  const double share = rng.uniform() < 0.4 ? 0.0 : rng.uniform(0.1, 0.4);
  double lowest = s.robot.max_speed;
  for (std::size_t k = first; k < s.agents.size(); ++k) {
    if (rng.uniform() >= share) continue;
    s.agents[k].params.max_speed = rng.uniform(0.3, 0.8) * s.robot.max_speed;
    lowest = std::min(lowest, s.agents[k].params.max_speed);
  }
  return lowest;
}

// Training: a long closed corridor (6-14 m, 0.7-2.0 m wide, maybe one bend)
// with two-way traffic: robots start spread along the first part of the
// corridor at either end (or in a room there) and go to the far end or the
// room beyond it, so the corridor holds oncoming robots and robots following
// each other, some of them slower; sometimes a robot parks against a wall
// mid-way.
Scenario hallway(int n, std::uint64_t seed) {
  check_count("hallway", n, 2, 40);
  Scenario s = base("hallway", n, seed);
  Rng rng(seed, 10);
  const double len = rng.uniform(6.0, 14.0), w = rng.uniform(0.7, 2.0), t = rng.uniform(0.1, 0.3);
  const double phi = rng.uniform(-kPi, kPi);
  const bool bend = rng.uniform() < 0.4;
  const double len1 = bend ? len * rng.uniform(0.3, 0.7) : len;
  const double turn = rng.uniform() < 0.5 ? -1.0 : 1.0;
  // Two legs; without a bend the second has length 0 and is not built.
  const Leg leg1{{0, 0}, {1, 0}, len1, w};
  const Leg leg2{{len1, 0}, bend ? Vec2{0, turn} : Vec2{1, 0}, len - len1, w};
  auto at = [&](double u, double y) { return u <= len1 ? leg1.at(u, y) : leg2.at(u - len1, y); };
  const Vec2 end_a{0, 0}, end_b = leg2.at(leg2.length, 0), out_a{-1, 0}, out_b = leg2.dir;

  // Who goes where: parked robots first (only in corridors >= 1 m wide,
  // where the others can pass them), then A->B or B->A; sometimes all one way.
  const int parked = (w >= 1.0 && n >= 4 && rng.uniform() < 0.3) ? 1 + (rng.uniform() < 0.3) : 0;
  const bool one_way = rng.uniform() < 0.15;
  const double share_ab = rng.uniform(0.3, 0.7);
  std::vector<bool> a_to_b(n, true);
  int n_ab = 0, n_ba = 0;
  for (int k = parked; k < n; ++k) {
    const int m = k - parked;
    a_to_b[k] = one_way || m == 0 || (m != 1 && rng.uniform() < share_ab);
    (a_to_b[k] ? n_ab : n_ba) += 1;
  }

  // Starts spread over the first 10-50 % of the corridor from their end;
  // goals within the last 5-30 % or in the room beyond.
  const double spread_a = rng.uniform(0.1, 0.5), spread_b = rng.uniform(0.1, 0.5);
  const double reach_a = rng.uniform(0.05, 0.3), reach_b = rng.uniform(0.05, 0.3);
  EndRoom room_a, room_b;
  if (rng.uniform() < 0.5) room_a.draw(rng, w);
  if (rng.uniform() < 0.5) room_b.draw(rng, w);
  auto stretch = [&](double u0, double u1) {
    // Distances from end A; a stretch across the bend is split at it.
    std::vector<Region::Stretch> out;
    if (u0 < len1) out.push_back({leg1, u0, std::min(u1, len1)});
    if (u1 > len1) out.push_back({leg2, std::max(u0, len1) - len1, u1 - len1});
    return out;
  };
  const auto starts_a = stretch(kEdge, spread_a * len), goals_a = stretch(kEdge, reach_a * len);
  const auto starts_b = stretch(len - spread_b * len, len - kEdge), goals_b = stretch(len - reach_b * len, len - kEdge);
  auto cap = [](const std::vector<Region::Stretch>& v) {
    Region r{v, {}};
    return r.capacity();
  };
  // Each end holds the starts of one group and the goals of the other.
  room_a.fit(rng, w, std::max(n_ab - cap(starts_a), n_ba - cap(goals_a)));
  room_b.fit(rng, w, std::max(n_ba - cap(starts_b), n_ab - cap(goals_b)));

  std::vector<Box> open{leg1.open(room_a.present ? 0.3 : 0.0, bend ? w / 2 : (room_b.present ? 0.3 : 0.0))};
  if (bend) open.push_back(leg2.open(0.0, room_b.present ? 0.3 : 0.0));
  if (room_a.present) open.push_back(room_a.box(end_a, out_a));
  if (room_b.present) open.push_back(room_b.box(end_b, out_b));
  std::vector<Box> strips;
  for (const Box& b : open) rim(strips, b, t, t, t, t);
  build_walls(s, strips, open);

  Region from_a{starts_a, {}}, to_b{goals_b, {}}, from_b{starts_b, {}}, to_a{goals_a, {}};
  if (room_a.present) from_a.rooms.push_back(room_a.box(end_a, out_a)), to_a.rooms = from_a.rooms;
  if (room_b.present) from_b.rooms.push_back(room_b.box(end_b, out_b)), to_b.rooms = from_b.rooms;
  place_pairs(
      s, rng, n, "hallway",
      [&](int k) {
        if (k < parked) {
          // Against a side wall in the middle 40 % of the corridor; the goal
          // 0.35 m further on: it arrives at once and stays there.
          const double u = rng.uniform(0.3, 0.7) * len, y = (rng.uniform() < 0.5 ? -1 : 1) * (w / 2 - kEdge);
          return std::pair{at(u, y), at(u + 0.35, y)};
        }
        return a_to_b[k] ? std::pair{from_a.sample(rng), to_b.sample(rng)}
                         : std::pair{from_b.sample(rng), to_a.sample(rng)};
      },
      [&](Vec2 st, Vec2 g) {
        return off_obstacles(s, st, 0.05) && off_obstacles(s, g, 0.05) && norm(g - st) >= 0.3;
      });
  const double slowest = slow_some(s, rng, static_cast<std::size_t>(parked));
  const double path = len + (room_a.present ? room_a.depth : 0.0) + (room_b.present ? room_b.depth : 0.0);
  s.config.time_limit = std::ceil(20.0 + 2.0 * path / slowest);
  place_frame(s, (end_a + end_b) * 0.5, phi);
  return s;
}

// Training: corridors 0.8-2.0 m wide meeting in a T or a cross; robots start
// in one arm and go to another, so flows cross or merge at the junction.
Scenario junction(int n, std::uint64_t seed) {
  check_count("junction", n, 2, 40);
  Scenario s = base("junction", n, seed);
  Rng rng(seed, 11);
  const bool cross = rng.uniform() < 0.5;
  const double w_h = rng.uniform(0.8, 2.0), w_v = rng.uniform(0.8, 2.0), t = rng.uniform(0.1, 0.3);
  const double phi = rng.uniform(-kPi, kPi);
  // Arms 0..3 point east, north, west, south; a T lacks one.
  const int missing = cross ? -1 : static_cast<int>(rng.below(4));
  const Vec2 dirs[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  std::vector<int> arms;
  for (int a = 0; a < 4; ++a)
    if (a != missing) arms.push_back(a);
  const int na = static_cast<int>(arms.size());

  // Every robot goes from one arm to another; the first few start in
  // different arms, so at least two flows meet.
  std::vector<int> src(n), dst(n), starts(4, 0), goals(4, 0);
  const auto first = rng.below(static_cast<std::uint64_t>(na));
  for (int k = 0; k < n; ++k) {
    const auto i = k < na ? (first + static_cast<std::uint64_t>(k)) % na : rng.below(static_cast<std::uint64_t>(na));
    const auto j = (i + 1 + rng.below(static_cast<std::uint64_t>(na - 1))) % na;
    src[k] = arms[i];
    dst[k] = arms[j];
    ++starts[src[k]];
    ++goals[dst[k]];
  }

  // Arm a: width of its corridor, the half-width of the crossing one (where
  // starts and goals begin, 0.4 m further out), length 2.5-6 m from the
  // centre, made longer (up to 8 m) or given an end room to hold its robots.
  std::vector<Leg> legs(4);
  std::vector<EndRoom> ends(4);
  std::vector<double> inner(4, 0.0);
  for (int a : arms) {
    const double width = a % 2 == 0 ? w_h : w_v, cross_half = a % 2 == 0 ? w_v / 2 : w_h / 2;
    inner[a] = cross_half + 0.4;
    Leg leg{{0, 0}, dirs[a], rng.uniform(2.5, 6.0), width};
    const double need = std::max(starts[a], goals[a]);
    while (leg.length < 8.0 && leg.capacity(inner[a], leg.length - kEdge) < need) leg.length += 0.5;
    if (rng.uniform() < 0.25) ends[a].draw(rng, width);
    ends[a].fit(rng, width, need - leg.capacity(inner[a], leg.length - kEdge));
    legs[a] = leg;
  }
  std::vector<Box> open;
  for (int a : arms) {
    // Each arm's box reaches back across the centre to the far side of the
    // crossing corridor (0.3 m into an end room at the outer end).
    open.push_back(legs[a].open(inner[a] - 0.4, ends[a].present ? 0.3 : 0.0));
    if (ends[a].present) open.push_back(ends[a].box(legs[a].at(legs[a].length, 0), dirs[a]));
  }
  std::vector<Box> strips;
  for (const Box& b : open) rim(strips, b, t, t, t, t);
  build_walls(s, strips, open);

  auto region = [&](int a) {
    Region r{{{legs[a], inner[a], legs[a].length - kEdge}}, {}};
    if (ends[a].present) r.rooms.push_back(ends[a].box(legs[a].at(legs[a].length, 0), dirs[a]));
    return r;
  };
  std::vector<Region> regions;
  for (int a = 0; a < 4; ++a) regions.push_back(a == missing ? Region{} : region(a));
  place_pairs(
      s, rng, n, "junction",
      [&](int k) { return std::pair{regions[src[k]].sample(rng), regions[dst[k]].sample(rng)}; },
      [&](Vec2 st, Vec2 g) {
        return off_obstacles(s, st, 0.05) && off_obstacles(s, g, 0.05) && norm(g - st) >= 1.0;
      });
  double longest = 0;
  for (int a : arms) longest = std::max(longest, legs[a].length + (ends[a].present ? ends[a].depth : 0.0));
  s.config.time_limit = std::ceil(30.0 + 6.0 * longest);
  place_frame(s, {0, 0}, phi);
  return s;
}

// Training: two or three rooms in a row joined by one door (0.5-1.2 m wide)
// in each dividing wall (0.1-0.4 m thick); robots start in every room and go
// to another, so they meet in the doors from both sides; sometimes a few
// small boxes stand in the rooms.
Scenario doorway(int n, std::uint64_t seed) {
  check_count("doorway", n, 2, 40);
  Scenario s = base("doorway", n, seed);
  Rng rng(seed, 12);
  const int nr = rng.uniform() < 0.5 ? 2 : 3;
  const double t = rng.uniform(0.1, 0.3), phi = rng.uniform(-kPi, kPi);
  const auto nru = static_cast<std::uint64_t>(nr);
  // The first robot goes right from the first room, the second left from
  // the last: traffic in both directions.
  std::vector<int> src(n), dst(n), need(nr, 0);
  for (int k = 0; k < n; ++k) {
    if (k == 0) src[k] = 0, dst[k] = 1 + static_cast<int>(rng.below(nru - 1));
    else if (k == 1) src[k] = nr - 1, dst[k] = static_cast<int>(rng.below(nru - 1));
    else {
      src[k] = static_cast<int>(rng.below(nru));
      dst[k] = static_cast<int>((static_cast<std::uint64_t>(src[k]) + 1 + rng.below(nru - 1)) % nru);
    }
  }
  for (int i = 0; i < nr; ++i) {
    int a = 0, b = 0;
    for (int k = 0; k < n; ++k) a += src[k] == i, b += dst[k] == i;
    need[i] = std::max(a, b);
  }

  // Rooms 2.5-5 m deep, 2.5-6 m wide (grown to hold their robots and a few
  // boxes), each shifted up or down against the last so that they share at
  // least 1.6 m of wall.
  std::vector<Box> rooms;
  std::vector<double> wall(nr, 0.0);  // thickness of the wall right of room i
  double x = 0, mid = 0;
  for (int i = 0; i < nr; ++i) {
    double dx = rng.uniform(2.5, 5.0), dy = rng.uniform(2.5, 6.0);
    const double area = (need[i] + 3) * kAreaPerRobot;
    while ((dx - 2 * kEdge) * (dy - 2 * kEdge) < area) dx *= 1.05, dy *= 1.05;
    if (i > 0) {
      const double room = (rooms.back().height() + dy) / 2 - 1.6;
      mid = rooms.back().centre().y + rng.uniform(-1.0, 1.0) * std::min(room, 1.5);
    }
    rooms.push_back({x, mid - dy / 2, x + dx, mid + dy / 2});
    wall[i] = rng.uniform(0.1, 0.4);
    x += dx + wall[i];
  }
  std::vector<Box> open = rooms, strips;
  std::vector<Vec2> doors;
  for (int i = 0; i + 1 < nr; ++i) {
    const double lo = std::max(rooms[i].y0, rooms[i + 1].y0), hi = std::min(rooms[i].y1, rooms[i + 1].y1);
    const double wd = std::min(rng.uniform(0.5, 1.2), hi - lo - 0.3);
    const double yd = rng.uniform(lo + wd / 2 + 0.15, hi - wd / 2 - 0.15);
    open.push_back({rooms[i].x1 - 0.05, yd - wd / 2, rooms[i + 1].x0 + 0.05, yd + wd / 2});
    doors.push_back({rooms[i].x1, yd});
    doors.push_back({rooms[i + 1].x0, yd});
  }
  for (int i = 0; i < nr; ++i) rim(strips, rooms[i], i == 0 ? t : wall[i - 1], i + 1 == nr ? t : wall[i], t, t);
  build_walls(s, strips, open);

  // Boxes 0.2-0.6 m a side, 1.2 m from doors and each other, 0.7 m from walls.
  if (rng.uniform() < 0.5) {
    std::vector<Vec2> placed;
    for (int i = 0; i < nr; ++i) {
      const Box in = rooms[i].shrunk(0.7);
      const auto count = rng.below(4);
      std::uint64_t here = 0;
      for (int tries = 0; tries < 50 && here < count; ++tries) {
        const Vec2 c{rng.uniform(in.x0, in.x1), rng.uniform(in.y0, in.y1)};
        bool ok = true;
        for (const Vec2& d : doors) ok = ok && norm(c - d) >= 1.2;
        for (const Vec2& q : placed) ok = ok && norm(c - q) >= 1.2;
        if (!ok) continue;
        const double bw = rng.uniform(0.2, 0.6), bh = rng.uniform(0.2, 0.6), ba = rng.uniform(0.0, kPi);
        placed.push_back(c);
        s.obstacles.push_back(box(c, bw, bh, ba));
        ++here;
      }
    }
  }

  place_pairs(
      s, rng, n, "doorway",
      [&](int k) {
        const Box a = rooms[src[k]].shrunk(kEdge), b = rooms[dst[k]].shrunk(kEdge);
        return std::pair{Vec2{rng.uniform(a.x0, a.x1), rng.uniform(a.y0, a.y1)},
                         Vec2{rng.uniform(b.x0, b.x1), rng.uniform(b.y0, b.y1)}};
      },
      [&](Vec2 st, Vec2 g) { return off_obstacles(s, st, 0.05) && off_obstacles(s, g, 0.05); });
  s.config.time_limit = std::ceil(40.0 + 4.0 * x);
  place_frame(s, {x / 2, 0}, phi);
  return s;
}

// Training: 4-14 mixed obstacles (boxes, thin walls, convex polygons) with
// random gaps in a region of random size and shape, maybe walled; random
// starts and goals. Replaces the `random` benchmark family in training.
Scenario clutter(int n, std::uint64_t seed) {
  check_count("clutter", n, 1, 60);
  Scenario s = base("clutter", n, seed);
  Rng rng(seed, 13);
  const int count = 4 + static_cast<int>(rng.below(11));
  double sx = rng.uniform(4.0, 12.0), sy = rng.uniform(4.0, 12.0);
  // Enough floor for the robots and the obstacles.
  const double need = 1.0 * n + 1.5 * count;
  if (sx * sy < need) {
    const double f = std::sqrt(need / (sx * sy));
    sx *= f, sy *= f;
  }
  const bool hall = rng.uniform() < 0.5;
  const double t = rng.uniform(0.1, 0.3), gap = rng.uniform(0.35, 0.8), phi = rng.uniform(-kPi, kPi);
  const double hx = sx / 2, hy = sy / 2;
  if (hall) {
    std::vector<Box> strips;
    rim(strips, {-hx, -hy, hx, hy}, t, t, t, t);
    build_walls(s, strips, {});
  }
  // Obstacles whose circumscribed circles are `gap` apart (and from the hall's
  // walls), so every gap lets a robot through.
  std::vector<std::pair<Vec2, double>> circles;
  const double longest_wall = std::min(3.0, 0.6 * std::min(sx, sy));
  for (int tries = 0; static_cast<int>(circles.size()) < count && tries < 20000; ++tries) {
    const Vec2 c{rng.uniform(-hx, hx), rng.uniform(-hy, hy)};
    const double a = rng.uniform(0.0, kPi), kind = rng.uniform();
    Polygon p;
    double cr = 0;
    if (kind < 0.4) {
      const double w = rng.uniform(0.3, 1.5), h = rng.uniform(0.3, 1.5);
      p = box(c, w, h, a), cr = 0.5 * std::hypot(w, h);
    } else if (kind < 0.7) {
      const double l = rng.uniform(1.0, longest_wall), th = rng.uniform(0.1, 0.2);
      p = box(c, l, th, a), cr = 0.5 * std::hypot(l, th);
    } else {
      // 3-7 points on an ellipse, in angular order: a convex polygon.
      const int k = 3 + static_cast<int>(rng.below(5));
      const double ea = rng.uniform(0.25, 0.8), eb = rng.uniform(0.25, 0.8);
      const double ca = std::cos(a), sa = std::sin(a);
      for (int i = 0; i < k; ++i) {
        const double th = 2 * kPi * (i + rng.uniform(-0.25, 0.25)) / k;
        const double u = ea * std::cos(th), v = eb * std::sin(th);
        p.push_back({c.x + ca * u - sa * v, c.y + sa * u + ca * v});
      }
      cr = std::max(ea, eb);
    }
    bool ok = !hall || (std::abs(c.x) + cr + gap <= hx && std::abs(c.y) + cr + gap <= hy);
    for (const auto& [c2, r2] : circles) ok = ok && norm(c - c2) >= cr + r2 + gap;
    if (!ok) continue;
    circles.emplace_back(c, cr);
    s.obstacles.push_back(p);
  }
  // Starts and goals anywhere in the region (inside the walls), 0.1 m clear
  // of obstacles, each goal at least min(3, half the diagonal) m away.
  const double mx = hall ? hx - kEdge : hx, my = hall ? hy - kEdge : hy;
  const double far = std::min(3.0, 0.5 * std::hypot(sx, sy));
  place_pairs(
      s, rng, n, "clutter",
      [&](int) {
        return std::pair{Vec2{rng.uniform(-mx, mx), rng.uniform(-my, my)},
                         Vec2{rng.uniform(-mx, mx), rng.uniform(-my, my)}};
      },
      [&](Vec2 st, Vec2 g) {
        return norm(g - st) >= far && off_obstacles(s, st, 0.1) && off_obstacles(s, g, 0.1);
      });
  s.config.time_limit = std::ceil(std::max(40.0, 30.0 + 4.0 * std::max(sx, sy)));
  place_frame(s, {0, 0}, phi);
  return s;
}

}  // namespace

bool training_scene(const std::string& family, int n, std::uint64_t seed, Scenario& out) {
  if (family == "hallway") out = hallway(n, seed);
  else if (family == "junction") out = junction(n, seed);
  else if (family == "doorway") out = doorway(n, seed);
  else if (family == "clutter") out = clutter(n, seed);
  else return false;
  return true;
}

}  // namespace mnav::gen
