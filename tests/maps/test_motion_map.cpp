// Map encoders against a brute-force reference written independently of the
// production code: every cell tested against every object with
//   disc meets square   iff the centre is inside the square or the distance
//                           to one of its four edges is <= r;
//   polygon meets square iff a polygon vertex is in the square, a square
//                           corner is in the polygon, or two edges intersect.
// Plus hand-computed cells on boundaries, rotated local maps, agents partly
// outside the map and the dense batch. The extra (motion) channels are
// checked against a dense reference built the same way: per cell the owning
// disc (observer first, then the smallest id) found by the brute-force test,
// and its values from the documented formulas.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"
#include "mnav/core/registry.hpp"
#include "mnav/core/rng.hpp"
#include "mnav/core/scene.hpp"
#include "mnav/maps/maps.hpp"
#include "mnav/maps/motion_map.hpp"

namespace {

using mnav::AgentId;
using mnav::Scene;
using mnav::SparseMap;
using mnav::Vec2;
using mnav::maps::MapConfig;
using mnav::maps::MapExtra;
using mnav::maps::MapFrame;
using mnav::maps::MotionMapEncoder;

constexpr double kPi = 3.14159265358979323846;

// ---- reference geometry -------------------------------------------------------

struct Sq { double x0, y0, x1, y1; };

bool in_square(Vec2 p, const Sq& s) { return p.x >= s.x0 && p.x <= s.x1 && p.y >= s.y0 && p.y <= s.y1; }

double seg_dist2(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 d = b - a;
  double t = mnav::dot(p - a, d) / mnav::dot(d, d);
  if (t < 0) t = 0;
  if (t > 1) t = 1;
  const Vec2 q{a.x + t * d.x, a.y + t * d.y};
  return mnav::dot(p - q, p - q);
}

bool disc_meets(Vec2 c, double r, const Sq& s) {
  if (in_square(c, s)) return true;
  const Vec2 k[4] = {{s.x0, s.y0}, {s.x1, s.y0}, {s.x1, s.y1}, {s.x0, s.y1}};
  for (int e = 0; e < 4; ++e)
    if (seg_dist2(c, k[e], k[(e + 1) % 4]) <= r * r) return true;
  return false;
}

int orient(Vec2 a, Vec2 b, Vec2 c) {
  const long double v = (static_cast<long double>(b.x) - a.x) * (static_cast<long double>(c.y) - a.y) -
                        (static_cast<long double>(b.y) - a.y) * (static_cast<long double>(c.x) - a.x);
  return v > 0 ? 1 : (v < 0 ? -1 : 0);
}
bool on_seg(Vec2 a, Vec2 b, Vec2 p) {
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}
bool segs_meet(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  return (o1 == 0 && on_seg(a, b, c)) || (o2 == 0 && on_seg(a, b, d)) || (o3 == 0 && on_seg(c, d, a)) ||
         (o4 == 0 && on_seg(c, d, b));
}
// Closed polygon contains p: on an edge, or odd crossing number.
bool in_polygon(Vec2 p, const std::vector<Vec2>& poly) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 a = poly[i], b = poly[j];
    if (orient(a, b, p) == 0 && on_seg(a, b, p)) return true;
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}
bool polygon_meets(const std::vector<Vec2>& poly, const Sq& s) {
  for (const Vec2& v : poly)
    if (in_square(v, s)) return true;
  const Vec2 k[4] = {{s.x0, s.y0}, {s.x1, s.y0}, {s.x1, s.y1}, {s.x0, s.y1}};
  for (const Vec2& c : k)
    if (in_polygon(c, poly)) return true;
  for (std::size_t i = 0; i < poly.size(); ++i)
    for (int e = 0; e < 4; ++e)
      if (segs_meet(poly[i], poly[(i + 1) % poly.size()], k[e], k[(e + 1) % 4])) return true;
  return false;
}

// Dense reference map (row-major, h x w) of agent i, per the documented
// layout and frames.
std::vector<int> reference(const Scene& sc, AgentId i, const MapConfig& cfg) {
  const std::uint32_t n = cfg.cells;
  const double E = cfg.extent;
  const bool local = cfg.frame == MapFrame::Local;
  const double c = std::cos(sc.theta()[i]), s = std::sin(sc.theta()[i]);
  auto tf = [&](Vec2 q) -> Vec2 {
    if (!local) return q;
    const double dx = q.x - sc.px()[i], dy = q.y - sc.py()[i];
    return {c * dx + s * dy, -s * dx + c * dy};
  };
  std::vector<std::vector<Vec2>> polys;
  for (const auto& p : sc.obstacles()) {
    std::vector<Vec2> q;
    for (const Vec2& v : p) q.push_back(tf(v));
    polys.push_back(q);
  }
  std::vector<int> out(std::size_t{n} * n, 0);
  for (std::uint32_t r = 0; r < n; ++r)
    for (std::uint32_t col = 0; col < n; ++col) {
      const Sq sq{-E / 2 + (col * E) / n, E / 2 - ((r + 1) * E) / n, -E / 2 + ((col + 1) * E) / n, E / 2 - (r * E) / n};
      int v = 0;
      if (disc_meets(local ? Vec2{0, 0} : sc.position(i), sc.radius(i), sq)) v = 1;
      for (AgentId j = 0; v == 0 && j < sc.num_agents(); ++j)
        if (j != i && disc_meets(tf(sc.position(j)), sc.radius(j), sq)) v = 2;
      if (v == 0 && disc_meets(tf(sc.goal(i)), sc.radius(i), sq)) v = 3;
      for (std::size_t k = 0; v == 0 && k < polys.size(); ++k)
        if (polygon_meets(polys[k], sq)) v = 4;
      out[r * n + col] = v;
    }
  return out;
}

std::vector<int> dense(const SparseMap& m) {
  std::vector<int> out(std::size_t{m.cells} * m.cells, 0);
  std::uint32_t last = 0;
  bool first = true;
  for (auto [idx, val] : m.entries) {
    EXPECT_LT(idx, out.size());
    EXPECT_TRUE(first || idx > last) << "entries not strictly ascending";
    EXPECT_NE(val, 0.0f);
    first = false;
    last = idx;
    if (idx < out.size()) out[idx] = static_cast<int>(val);
  }
  return out;
}

SparseMap encode_one(MotionMapEncoder& enc, const Scene& sc, AgentId i) {
  SparseMap m;
  const AgentId ids[] = {i};
  enc.encode(sc, ids, std::span<SparseMap>(&m, 1));
  return m;
}

mnav::Polygon box(Vec2 c, double w, double h, double a) {
  std::vector<Vec2> v;
  for (auto [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
    const double x = sx * w / 2, y = sy * h / 2;
    v.push_back({c.x + x * std::cos(a) - y * std::sin(a), c.y + x * std::sin(a) + y * std::cos(a)});
  }
  return mnav::normalize_polygon(v, "box");
}

Scene random_scene(std::uint64_t seed, int agents, double half) {
  mnav::Rng rng(seed, 11);
  Scene sc;
  for (int b = 0; b < 6; ++b)
    sc.add_obstacle(box({rng.uniform(-half, half), rng.uniform(-half, half)}, rng.uniform(0.2, 2.5),
                        rng.uniform(0.1, 1.5), rng.uniform(0.0, kPi)));
  sc.add_obstacle(mnav::normalize_polygon({{0, 0}, {2, 0}, {2, 2}, {1.2, 0.6}, {0, 2}}, "l"));
  for (int k = 0; k < agents; ++k) {
    mnav::AgentParams p;
    p.radius = rng.uniform(0.05, 0.6);
    const Vec2 pos{rng.uniform(-half, half), rng.uniform(-half, half)};
    const Vec2 goal{rng.uniform(-half, half), rng.uniform(-half, half)};
    sc.add_agent(p, pos, rng.uniform(-kPi, kPi), goal);
  }
  return sc;
}

// ---- tests ----------------------------------------------------------------------

TEST(MotionMap, GlobalMatchesBruteForce) {
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    const Scene sc = random_scene(seed, 25, 7.0);
    for (MapConfig cfg : {MapConfig{MapFrame::Global, 40, 16.0}, MapConfig{MapFrame::Global, 33, 12.3}}) {
      MotionMapEncoder enc(cfg);
      for (AgentId i = 0; i < sc.num_agents(); i += 3)
        ASSERT_EQ(dense(encode_one(enc, sc, i)), reference(sc, i, cfg)) << "seed " << seed << " agent " << i;
    }
  }
}

TEST(MotionMap, LocalMatchesBruteForce) {
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    const Scene sc = random_scene(seed + 10, 25, 7.0);
    for (MapConfig cfg : {MapConfig{MapFrame::Local, 40, 8.0}, MapConfig{MapFrame::Local, 31, 20.0}}) {
      MotionMapEncoder enc(cfg);
      for (AgentId i = 0; i < sc.num_agents(); i += 2)
        ASSERT_EQ(dense(encode_one(enc, sc, i)), reference(sc, i, cfg)) << "seed " << seed << " agent " << i;
    }
  }
}

TEST(MotionMap, BatchEqualsSingle) {
  const Scene sc = random_scene(3, 20, 6.0);
  for (MapFrame f : {MapFrame::Global, MapFrame::Local}) {
    MotionMapEncoder enc({f, 32, 12.0});
    std::vector<AgentId> ids;
    for (AgentId i = 0; i < sc.num_agents(); ++i) ids.push_back(i);
    std::vector<SparseMap> batch(ids.size());
    enc.encode(sc, ids, batch);
    for (AgentId i = 0; i < sc.num_agents(); ++i) EXPECT_EQ(dense(batch[i]), dense(encode_one(enc, sc, i)));
  }
}

// 4 x 4 cells over 4 m: boundaries at -2, -1, 0, 1, 2. Row r covers
// y in [1 - r, 2 - r], column c covers x in [c - 2, c - 1].
std::map<std::pair<int, int>, int> cells_of(const SparseMap& m) {
  std::map<std::pair<int, int>, int> out;
  for (auto [idx, v] : m.entries) out[{static_cast<int>(idx / m.cells), static_cast<int>(idx % m.cells)}] = static_cast<int>(v);
  return out;
}

TEST(MotionMap, DiscTouchingCellBoundariesMarksBothCells) {
  Scene sc;
  mnav::AgentParams p;
  p.radius = 0.5;
  sc.add_agent(p, {0.5, 0.5}, 0.0, {-1.5, -1.5});  // own disc touches x = 0, x = 1, y = 0, y = 1
  MotionMapEncoder enc({MapFrame::Global, 4, 4.0});
  const auto got = cells_of(encode_one(enc, sc, 0));
  // Own disc: its cell (row 1, col 2) and the four edge neighbours touched
  // at one point each; diagonal neighbours are 0.707 m > 0.5 m away.
  // Goal disc (-1.5, -1.5), r 0.5: touches x = -1 and y = -1.
  const std::map<std::pair<int, int>, int> want{
      {{1, 2}, 1}, {{0, 2}, 1}, {{2, 2}, 1}, {{1, 1}, 1}, {{1, 3}, 1},
      {{3, 0}, 3}, {{2, 0}, 3}, {{3, 1}, 3}};
  EXPECT_EQ(got, want);
}

TEST(MotionMap, PolygonTouchingACornerOrEdgeMarksEveryCellItTouches) {
  Scene sc;
  // Triangle with one vertex on the grid corner (0, 0), inside cell (1, 2).
  sc.add_obstacle(mnav::normalize_polygon({{0, 0}, {0.5, 0.25}, {0.25, 0.5}}, "tri"));
  // A box whose left side lies on x = -1 (columns 0 and 1), y in [-1.75, -1.25].
  sc.add_obstacle(mnav::normalize_polygon({{-1, -1.75}, {-0.5, -1.75}, {-0.5, -1.25}, {-1, -1.25}}, "box"));
  mnav::AgentParams p;
  p.radius = 0.1;
  sc.add_agent(p, {1.5, 1.5}, 0.0, {1.5, 1.5});  // own disc and goal in cell (0, 3): 1 wins
  MotionMapEncoder enc({MapFrame::Global, 4, 4.0});
  const std::map<std::pair<int, int>, int> want{
      {{1, 2}, 4}, {{1, 1}, 4}, {{2, 1}, 4}, {{2, 2}, 4},  // the four cells around (0, 0)
      {{3, 0}, 4}, {{3, 1}, 4},                          // box on x = -1
      {{0, 3}, 1}};
  EXPECT_EQ(cells_of(encode_one(enc, sc, 0)), want);
}

TEST(MotionMap, PriorityOwnOtherGoalObstacle) {
  Scene sc;
  sc.add_obstacle(mnav::normalize_polygon({{-2, -2}, {2, -2}, {2, 2}, {-2, 2}}, "floor"));  // covers the map
  mnav::AgentParams p;
  p.radius = 0.25;
  sc.add_agent(p, {-1.5, 1.5}, 0.0, {0.5, 0.5});   // agent 0, goal in cell (1, 2)
  sc.add_agent(p, {0.5, 0.5}, 0.0, {-1.5, -1.5});  // agent 1 sits on agent 0's goal
  MotionMapEncoder enc({MapFrame::Global, 4, 4.0});
  const auto m0 = cells_of(encode_one(enc, sc, 0));
  EXPECT_EQ(m0.at({0, 0}), 1);
  EXPECT_EQ(m0.at({1, 2}), 2);  // other agent beats own goal
  EXPECT_EQ(m0.at({3, 3}), 4);
  EXPECT_EQ(m0.size(), 16u);
  const auto m1 = cells_of(encode_one(enc, sc, 1));
  EXPECT_EQ(m1.at({1, 2}), 1);
  EXPECT_EQ(m1.at({0, 0}), 2);
  EXPECT_EQ(m1.at({3, 0}), 3);  // own goal beats the obstacle
}

TEST(MotionMap, LocalMapIsInTheAgentFrame) {
  // Agent at the origin heading +y (pi/2). Another agent 2.5 m ahead appears
  // right of the centre (local +x); one 2.5 m to the agent's left appears above.
  Scene sc;
  sc.add_agent({}, {0, 0}, kPi / 2, {-2.5, 0.3});   // goal to the left (local +y)
  sc.add_agent({}, {0.3, 2.5}, 0.0, {9, 9});         // ahead, slightly right
  MotionMapEncoder enc({MapFrame::Local, 16, 8.0});  // 0.5 m cells
  const auto got = cells_of(encode_one(enc, sc, 0));
  // Local (2.5, -0.3): column (2.5 + 4) / 0.5 = 13, row (4 + 0.3) / 0.5 = 8.
  EXPECT_EQ(got.at({8, 13}), 2);
  EXPECT_EQ(got.count({8, 2}), 0u);  // not mirrored to the left
  // Goal local (0.3, 2.5): row (4 - 2.5) / 0.5 = 3, column (0.3 + 4) / 0.5 = 8.
  EXPECT_EQ(got.at({3, 8}), 3);
  // Own disc at the centre: touches the four centre cells.
  for (auto rc : {std::pair{7, 7}, {7, 8}, {8, 7}, {8, 8}}) EXPECT_EQ(got.at(rc), 1);
  MapConfig cfg{MapFrame::Local, 16, 8.0};
  EXPECT_EQ(dense(encode_one(enc, sc, 0)), reference(sc, 0, cfg));
}

TEST(MotionMap, AgentsPartlyOrWhollyOutsideTheMap) {
  Scene sc;
  mnav::AgentParams p;
  p.radius = 0.5;
  sc.add_agent(p, {2.25, 0.5}, 0.0, {100, 100});  // straddles the right border x = 2
  sc.add_agent(p, {-9, -9}, 0.0, {0, 0});        // far outside
  sc.add_obstacle(mnav::normalize_polygon({{-3, 1.5}, {-1.5, 1.5}, {-1.5, 3}, {-3, 3}}, "corner"));
  for (MapConfig cfg : {MapConfig{MapFrame::Global, 8, 4.0}, MapConfig{MapFrame::Local, 8, 4.0}}) {
    MotionMapEncoder enc(cfg);
    for (AgentId i = 0; i < 2; ++i) EXPECT_EQ(dense(encode_one(enc, sc, i)), reference(sc, i, cfg));
  }
  MotionMapEncoder enc({MapFrame::Global, 8, 4.0});
  const auto m1 = cells_of(encode_one(enc, sc, 1));
  for (auto& [rc, v] : m1) EXPECT_NE(v, 1);  // agent 1 itself is off the map
}

TEST(MotionMap, ObstaclesChangeWithTheScene) {
  MotionMapEncoder enc({MapFrame::Global, 8, 8.0});
  Scene a;
  a.add_agent({}, {3, 3}, 0.0, {3, 3});
  a.add_obstacle(box({-2, -2}, 1, 1, 0));
  Scene b;
  b.add_agent({}, {3, 3}, 0.0, {3, 3});
  b.add_obstacle(box({2, -2}, 1, 1, 0.3));
  EXPECT_EQ(dense(encode_one(enc, a, 0)), reference(a, 0, enc.config()));
  EXPECT_EQ(dense(encode_one(enc, b, 0)), reference(b, 0, enc.config()));
}

TEST(MotionMap, PresetsAndRegistry) {
  EXPECT_EQ(mnav::maps::map_preset(MapFrame::Global, "paper").extent, 500.0);
  EXPECT_EQ(mnav::maps::map_preset(MapFrame::Local, "paper").extent, 250.0);
  EXPECT_EQ(mnav::maps::map_preset(MapFrame::Local, "paper").cells, 250u);
  EXPECT_EQ(mnav::maps::map_preset(MapFrame::Local, "compact").cells, 64u);
  EXPECT_THROW(mnav::maps::map_preset(MapFrame::Local, "huge"), mnav::Error);
  mnav::Registries r;
  mnav::maps::register_maps(r);
  EXPECT_EQ(r.maps.create("global-map", {})->cells(), 250u);
  EXPECT_EQ(r.maps.create("local-map", {{"preset", "compact"}})->cells(), 64u);
  EXPECT_EQ(r.maps.create("local-map", {{"cells", "10"}})->cells(), 10u);
  EXPECT_THROW(r.maps.create("local-map", {{"cells", "5000"}}), mnav::Error);
  EXPECT_THROW(r.maps.create("local-map", {{"extent", "-1"}}), mnav::Error);
  EXPECT_THROW(r.maps.create("local-map", {{"preset", "x"}}), mnav::Error);
  EXPECT_THROW(MotionMapEncoder(MapConfig{MapFrame::Global, 0, 1.0}), mnav::Error);
  EXPECT_THROW(MotionMapEncoder(MapConfig{MapFrame::Global, 8, std::nan("")}), mnav::Error);
}

TEST(MotionMap, DenseBatch) {
  std::vector<SparseMap> maps(2);
  maps[0] = {3, 1, {{0, 1.0f}, {4, 2.0f}}};
  maps[1] = {3, 1, {{8, 4.0f}}};
  std::vector<float> out(18, 7.0f);
  mnav::maps::materialize(maps, out);
  const std::vector<float> want{1, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 4};
  EXPECT_EQ(out, want);
  std::vector<float> small(17);
  EXPECT_THROW(mnav::maps::materialize(maps, small), mnav::Error);
  maps[1].cells = 4;
  EXPECT_THROW(mnav::maps::materialize(maps, out), mnav::Error);
  // A real batch: same as the per-map dense grids.
  const Scene sc = random_scene(1, 10, 5.0);
  MotionMapEncoder enc({MapFrame::Local, 20, 10.0});
  std::vector<AgentId> ids{0, 3, 7};
  std::vector<SparseMap> batch(3);
  enc.encode(sc, ids, batch);
  std::vector<float> t(3 * 400);
  mnav::maps::materialize(batch, t);
  for (std::size_t k = 0; k < 3; ++k) {
    const auto d = dense(batch[k]);
    for (std::size_t q = 0; q < 400; ++q) ASSERT_EQ(t[k * 400 + q], static_cast<float>(d[q]));
  }
}

// ---- extra channels (extra = motion) -----------------------------------------

// Dense reference of channels 1..3 (3 x h x w): on every cell some agent's
// disc meets (brute-force test), the owner's cos, sin of its heading in the
// map frame and v / v_max clamped to [0, 1]; owner = the observer if its disc
// meets the cell, else the smallest id.
std::vector<float> reference_motion(const Scene& sc, AgentId i, const MapConfig& cfg) {
  const std::uint32_t n = cfg.cells;
  const double E = cfg.extent;
  const bool local = cfg.frame == MapFrame::Local;
  const double c = std::cos(sc.theta()[i]), s = std::sin(sc.theta()[i]);
  auto tf = [&](Vec2 q) -> Vec2 {
    if (!local) return q;
    const double dx = q.x - sc.px()[i], dy = q.y - sc.py()[i];
    return {c * dx + s * dy, -s * dx + c * dy};
  };
  const std::size_t plane = std::size_t{n} * n;
  std::vector<float> out(3 * plane, 0.0f);
  for (std::uint32_t r = 0; r < n; ++r)
    for (std::uint32_t col = 0; col < n; ++col) {
      const Sq sq{-E / 2 + (col * E) / n, E / 2 - ((r + 1) * E) / n, -E / 2 + ((col + 1) * E) / n, E / 2 - (r * E) / n};
      long owner = -1;
      if (disc_meets(local ? Vec2{0, 0} : sc.position(i), sc.radius(i), sq)) owner = i;
      for (AgentId j = 0; owner < 0 && j < sc.num_agents(); ++j)
        if (j != i && disc_meets(tf(sc.position(j)), sc.radius(j), sq)) owner = j;
      if (owner < 0) continue;
      const auto j = static_cast<AgentId>(owner);
      const double rel = sc.theta()[j] - (local ? sc.theta()[i] : 0.0);
      double sp = sc.v()[j] / sc.params(j).max_speed;
      sp = sp < 0 ? 0 : (sp > 1 ? 1 : sp);
      const std::size_t q = std::size_t{r} * n + col;
      out[q] = static_cast<float>(std::cos(rel));
      out[plane + q] = static_cast<float>(std::sin(rel));
      out[2 * plane + q] = static_cast<float>(sp);
    }
  return out;
}

// All channels of a map, dense (C x h x w), checking the entry contract.
std::vector<float> dense_all(const SparseMap& m) {
  std::vector<float> out(std::size_t{m.channels} * m.cells * m.cells, 0.0f);
  std::uint32_t last = 0;
  bool first = true;
  for (auto [idx, val] : m.entries) {
    EXPECT_LT(idx, out.size());
    EXPECT_TRUE(first || idx > last) << "entries not strictly ascending";
    EXPECT_NE(val, 0.0f) << "stored zero at " << idx;
    first = false;
    last = idx;
    if (idx < out.size()) out[idx] = val;
  }
  return out;
}

// Channel 0 as codes, channels 1..3 as floats.
void split(const std::vector<float>& all, std::size_t plane, std::vector<int>& codes, std::vector<float>& motion) {
  codes.assign(plane, 0);
  for (std::size_t q = 0; q < plane; ++q) codes[q] = static_cast<int>(all[q]);
  motion.assign(all.begin() + static_cast<std::ptrdiff_t>(plane), all.end());
}

// A random scene whose agents have moved: random max speeds, a few steps of
// random unicycle commands (some below 0 or above v_max, clipped; some
// agents stopped), so headings and speeds vary. Collisions disabled (huge
// tolerance) so agents are rarely stopped by contact (a stopped agent has
// speed 0, also fine); a few holonomic agents.
Scene moving_scene(std::uint64_t seed, int agents, double half, int steps) {
  mnav::Rng rng(seed, 23);
  mnav::SceneConfig cfg;
  cfg.collision_tolerance = 1e9;
  cfg.goal_tolerance = 1e-9;
  Scene sc(cfg);
  for (int b = 0; b < 5; ++b)
    sc.add_obstacle(box({rng.uniform(-half, half), rng.uniform(-half, half)}, rng.uniform(0.2, 2.5),
                        rng.uniform(0.1, 1.5), rng.uniform(0.0, kPi)));
  for (int k = 0; k < agents; ++k) {
    mnav::AgentParams p;
    p.radius = rng.uniform(0.05, 0.6);
    p.max_speed = rng.uniform(0.3, 2.0);
    p.max_angular = rng.uniform(0.5, 3.0);
    if (k % 7 == 3) p.kinematics = mnav::Kinematics::Holonomic;
    const Vec2 pos{rng.uniform(-half, half), rng.uniform(-half, half)};
    const Vec2 goal{rng.uniform(-half, half), rng.uniform(-half, half)};
    sc.add_agent(p, pos, k % 5 == 0 ? 0.0 : rng.uniform(-kPi, kPi), goal);
  }
  std::vector<mnav::Action> act(sc.num_agents());
  for (int t = 0; t < steps; ++t) {
    for (AgentId j = 0; j < sc.num_agents(); ++j) {
      const double vmax = sc.params(j).max_speed;
      if (j % 5 == 0) act[j] = mnav::Action::unicycle(0.0, 0.0);  // stays still, heading 0
      else if (sc.params(j).kinematics == mnav::Kinematics::Holonomic)
        act[j] = mnav::Action::velocity({rng.uniform(-1.5, 1.5) * vmax, rng.uniform(-1.5, 1.5) * vmax});
      else
        act[j] = mnav::Action::unicycle(rng.uniform(-0.2, 1.3) * vmax, rng.uniform(-3.0, 3.0));
    }
    sc.step(act);
  }
  return sc;
}

TEST(MotionMap, ExtraChannelsMatchBruteForce) {
  std::size_t zero_speed = 0, nonzero_speed = 0, full_speed = 0;
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    const Scene sc = moving_scene(seed + 100, 25, 6.0, 4);
    for (MapConfig cfg : {MapConfig{MapFrame::Global, 40, 14.0, MapExtra::Motion},
                          MapConfig{MapFrame::Global, 33, 12.3, MapExtra::Motion},
                          MapConfig{MapFrame::Local, 40, 8.0, MapExtra::Motion},
                          MapConfig{MapFrame::Local, 31, 20.0, MapExtra::Motion}}) {
      MotionMapEncoder enc(cfg);
      MapConfig plain = cfg;
      plain.extra = MapExtra::None;
      MotionMapEncoder enc1(plain);
      ASSERT_EQ(enc.channels(), 4u);
      ASSERT_EQ(enc1.channels(), 1u);
      const std::size_t plane = std::size_t{cfg.cells} * cfg.cells;
      for (AgentId i = 0; i < sc.num_agents(); i += 2) {
        const SparseMap m = encode_one(enc, sc, i);
        ASSERT_EQ(m.channels, 4u);
        ASSERT_EQ(m.cells, cfg.cells);
        std::vector<int> codes;
        std::vector<float> motion;
        split(dense_all(m), plane, codes, motion);
        ASSERT_EQ(codes, reference(sc, i, cfg)) << "seed " << seed << " agent " << i;
        const std::vector<float> want = reference_motion(sc, i, cfg);
        for (std::size_t q = 0; q < want.size(); ++q)
          ASSERT_EQ(motion[q], want[q]) << "seed " << seed << " agent " << i << " channel " << 1 + q / plane
                                        << " cell " << q % plane;
        // Channel 0 is exactly the one-channel map; motion values sit
        // exactly on the agent cells (codes 1 and 2), nothing elsewhere.
        const SparseMap m1 = encode_one(enc1, sc, i);
        ASSERT_EQ(m1.channels, 1u);
        ASSERT_EQ(std::vector(m.entries.begin(), m.entries.begin() + static_cast<std::ptrdiff_t>(m1.entries.size())),
                  m1.entries);
        for (std::size_t q = 0; q < plane; ++q) {
          const bool agent_cell = codes[q] == 1 || codes[q] == 2;
          const float co = motion[q], si = motion[plane + q], sp = motion[2 * plane + q];
          if (!agent_cell) {
            ASSERT_TRUE(co == 0 && si == 0 && sp == 0);
            continue;
          }
          // An independent check of the heading: a unit vector (to float precision).
          ASSERT_NEAR(double{co} * co + double{si} * si, 1.0, 1e-6);
          ASSERT_GE(sp, 0.0f);
          ASSERT_LE(sp, 1.0f);
          (sp == 0.0f ? zero_speed : (sp == 1.0f ? full_speed : nonzero_speed))++;
        }
      }
    }
  }
  // The scenes exercise stopped, partial and full-speed agents.
  EXPECT_GT(zero_speed, 0u);
  EXPECT_GT(nonzero_speed, 0u);
  EXPECT_GT(full_speed, 0u);
}

TEST(MotionMap, ExtraChannelsBatchEqualsSingle) {
  const Scene sc = moving_scene(7, 20, 5.0, 3);
  for (MapFrame f : {MapFrame::Global, MapFrame::Local}) {
    MotionMapEncoder enc({f, 32, 12.0, MapExtra::Motion});
    std::vector<AgentId> ids;
    for (AgentId i = 0; i < sc.num_agents(); ++i) ids.push_back(i);
    std::vector<SparseMap> batch(ids.size());
    enc.encode(sc, ids, batch);
    for (AgentId i = 0; i < sc.num_agents(); ++i) {
      EXPECT_EQ(batch[i].channels, 4u);
      EXPECT_EQ(batch[i].entries, encode_one(enc, sc, i).entries);
    }
  }
}

// Observer heading pi/2 at the origin; another agent ahead of it (world +y)
// heading 0 at half its maximum speed. In the local map it is at local
// (2.5, -0.35) with relative heading -pi/2: cos ~ 6e-17 (cos of the double
// nearest -pi/2, not exactly 0), sin -1, speed 0.5. The observer's own cells
// hold cos 1; its sin (0) and speed (0, it stands still) are not stored.
TEST(MotionMap, ExtraChannelsLocalHandComputed) {
  Scene sc;
  sc.add_agent({}, {0, 0}, kPi / 2, {-2.5, 0.3});
  sc.add_agent({}, {0.3, 2.5}, 0.0, {9, 2.5});
  const mnav::Action act[] = {mnav::Action::unicycle(0.0, 0.0), mnav::Action::unicycle(0.5, 0.0)};
  sc.step(act);  // agent 1 moves 0.05 m along +x to (0.35, 2.5), v = 0.5
  ASSERT_DOUBLE_EQ(sc.px()[1], 0.35);
  ASSERT_EQ(sc.theta()[1], 0.0);
  ASSERT_EQ(sc.v()[1], 0.5);
  ASSERT_EQ(sc.v()[0], 0.0);
  const std::uint32_t n = 16;
  MotionMapEncoder enc({MapFrame::Local, n, 8.0, MapExtra::Motion});  // 0.5 m cells
  const SparseMap m = encode_one(enc, sc, 0);
  ASSERT_EQ(m.channels, 4u);
  std::map<std::pair<std::uint32_t, std::pair<int, int>>, float> got;  // (channel, (row, col)) -> value
  for (auto [idx, v] : m.entries) got[{idx / (n * n), {static_cast<int>(idx % (n * n) / n), static_cast<int>(idx % n)}}] = v;
  // Agent 1, r = 0.12 at local (2.5, -0.35): x in [2.38, 2.62] -> columns 12, 13;
  // y in [-0.47, -0.23] -> row 8.
  for (auto rc : {std::pair{8, 12}, {8, 13}}) {
    EXPECT_EQ(got.at({0, rc}), 2.0f);
    EXPECT_EQ(got.at({2, rc}), -1.0f);  // sin(-pi/2)
    EXPECT_EQ(got.at({3, rc}), 0.5f);   // v / v_max
    const auto it = got.find({1, rc});  // cos(-pi/2): not exactly 0 in double
    if (it != got.end()) {
      EXPECT_LT(std::abs(it->second), 1e-15f);
    }
  }
  // Own cells: the four centre cells.
  for (auto rc : {std::pair{7, 7}, {7, 8}, {8, 7}, {8, 8}}) {
    EXPECT_EQ(got.at({0, rc}), 1.0f);
    EXPECT_EQ(got.at({1, rc}), 1.0f);
    EXPECT_EQ(got.count({2, rc}), 0u);  // sin 0: skipped
    EXPECT_EQ(got.count({3, rc}), 0u);  // speed 0: skipped
  }
  // Nothing else in channels 1..3: 4 own cos, 2 sin, 2 speed, and the two
  // tiny cos values of agent 1 if they did not round to 0.
  std::size_t extra = 0;
  for (auto& [k, v] : got) extra += k.first > 0;
  EXPECT_EQ(extra, 8u + got.count({1, {8, 12}}) + got.count({1, {8, 13}}));
  // Same as the brute-force reference on every cell.
  std::vector<int> codes;
  std::vector<float> motion;
  split(dense_all(m), std::size_t{n} * n, codes, motion);
  EXPECT_EQ(motion, reference_motion(sc, 0, enc.config()));
}

// Overlapping discs: the observer's values win, then the smallest id.
// 4 x 4 cells over 4 m (boundaries at -2, -1, 0, 1, 2).
TEST(MotionMap, ExtraChannelsOverlapPriority) {
  Scene sc;
  mnav::AgentParams p;
  p.radius = 0.5;
  sc.add_agent(p, {0.5, 0.5}, 0.0, {9, 9});       // 0: cells (1,2) (0,2) (2,2) (1,1) (1,3); cos 1
  sc.add_agent(p, {1.5, 0.5}, kPi, {9, 9});       // 1: cells (1,3) (0,3) (2,3) (1,2); cos -1
  sc.add_agent(p, {0.5, -0.5}, kPi / 3, {9, 9});  // 2: cells (2,2) (1,2) (3,2) (2,1) (2,3); cos 0.5
  MotionMapEncoder enc({MapFrame::Global, 4, 4.0, MapExtra::Motion});
  auto cos_at = [&](AgentId obs, int r, int c) {
    const SparseMap m = encode_one(enc, sc, obs);
    const std::uint32_t want = 16u + static_cast<std::uint32_t>(r * 4 + c);
    for (auto [idx, v] : m.entries)
      if (idx == want) return v;
    return 0.0f;
  };
  const float c2 = static_cast<float>(std::cos(sc.theta()[2]));
  EXPECT_EQ(cos_at(2, 1, 2), c2);     // 0, 1, 2 meet: the observer
  EXPECT_EQ(cos_at(2, 1, 3), 1.0f);   // 0 and 1: smallest id
  EXPECT_EQ(cos_at(2, 2, 2), c2);     // 0 and 2: the observer
  EXPECT_EQ(cos_at(2, 0, 3), -1.0f);  // 1 alone
  EXPECT_EQ(cos_at(1, 1, 2), -1.0f);  // observer 1
  EXPECT_EQ(cos_at(1, 2, 2), 1.0f);   // 0 and 2: smallest id
  EXPECT_EQ(cos_at(1, 2, 3), -1.0f);  // 1 and 2: the observer
  EXPECT_EQ(cos_at(0, 2, 3), -1.0f);  // 1 and 2: smallest id
  EXPECT_EQ(cos_at(0, 2, 2), 1.0f);   // 0 and 2: the observer
}

TEST(MotionMap, ExtraChannelsRegistryAndDenseBatch) {
  mnav::Registries r;
  mnav::maps::register_maps(r);
  EXPECT_EQ(r.maps.create("global-map", {})->channels(), 1u);
  EXPECT_EQ(r.maps.create("local-map", {{"extra", "none"}})->channels(), 1u);
  EXPECT_EQ(r.maps.create("global-map", {{"extra", "motion"}})->channels(), 4u);
  EXPECT_EQ(r.maps.create("local-map", {{"extra", "motion"}, {"preset", "compact"}})->channels(), 4u);
  EXPECT_THROW(r.maps.create("local-map", {{"extra", "velocity"}}), mnav::Error);
  EXPECT_EQ(MotionMapEncoder(MapConfig{}).channels(), 1u);
  // materialize: [N, 4, h, w], each map its dense channels.
  const Scene sc = moving_scene(3, 12, 4.0, 3);
  MotionMapEncoder enc({MapFrame::Local, 20, 10.0, MapExtra::Motion});
  std::vector<AgentId> ids{0, 4, 9};
  std::vector<SparseMap> batch(3);
  enc.encode(sc, ids, batch);
  const std::size_t per = 4 * 400;
  std::vector<float> t(3 * per, 5.0f);
  mnav::maps::materialize(batch, t);
  for (std::size_t k = 0; k < 3; ++k) {
    const auto d = dense_all(batch[k]);
    ASSERT_EQ(d.size(), per);
    for (std::size_t q = 0; q < per; ++q) ASSERT_EQ(t[k * per + q], d[q]);
  }
  std::vector<float> wrong(3 * 400);
  EXPECT_THROW(mnav::maps::materialize(batch, wrong), mnav::Error);
  // Mixing channel counts in one batch is refused.
  MotionMapEncoder enc1({MapFrame::Local, 20, 10.0});
  enc1.encode(sc, std::span<const AgentId>(ids.data(), 1), std::span<SparseMap>(batch.data(), 1));
  EXPECT_THROW(mnav::maps::materialize(batch, t), mnav::Error);
}

}  // namespace
