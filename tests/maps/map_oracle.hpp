// Test helpers shared by the map tests: random scenes and the brute-force
// reference, written independently of the production code (see
// test_motion_map.cpp for the definitions).
#pragma once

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

namespace mnav_test_maps {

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

inline bool in_square(Vec2 p, const Sq& s) { return p.x >= s.x0 && p.x <= s.x1 && p.y >= s.y0 && p.y <= s.y1; }

inline double seg_dist2(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 d = b - a;
  double t = mnav::dot(p - a, d) / mnav::dot(d, d);
  if (t < 0) t = 0;
  if (t > 1) t = 1;
  const Vec2 q{a.x + t * d.x, a.y + t * d.y};
  return mnav::dot(p - q, p - q);
}

inline bool disc_meets(Vec2 c, double r, const Sq& s) {
  if (in_square(c, s)) return true;
  const Vec2 k[4] = {{s.x0, s.y0}, {s.x1, s.y0}, {s.x1, s.y1}, {s.x0, s.y1}};
  for (int e = 0; e < 4; ++e)
    if (seg_dist2(c, k[e], k[(e + 1) % 4]) <= r * r) return true;
  return false;
}

inline int orient(Vec2 a, Vec2 b, Vec2 c) {
  const long double v = (static_cast<long double>(b.x) - a.x) * (static_cast<long double>(c.y) - a.y) -
                        (static_cast<long double>(b.y) - a.y) * (static_cast<long double>(c.x) - a.x);
  return v > 0 ? 1 : (v < 0 ? -1 : 0);
}
inline bool on_seg(Vec2 a, Vec2 b, Vec2 p) {
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}
inline bool segs_meet(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  return (o1 == 0 && on_seg(a, b, c)) || (o2 == 0 && on_seg(a, b, d)) || (o3 == 0 && on_seg(c, d, a)) ||
         (o4 == 0 && on_seg(c, d, b));
}
// Closed polygon contains p: on an edge, or odd crossing number.
inline bool in_polygon(Vec2 p, const std::vector<Vec2>& poly) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 a = poly[i], b = poly[j];
    if (orient(a, b, p) == 0 && on_seg(a, b, p)) return true;
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}
inline bool polygon_meets(const std::vector<Vec2>& poly, const Sq& s) {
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

// A world point in agent i's map frame: unchanged for the global map; for
// the local map, relative to the agent, rotated into its heading.
inline Vec2 to_map_frame(const Scene& sc, AgentId i, bool local, Vec2 q) {
  if (!local) return q;
  const double c = std::cos(sc.theta()[i]), s = std::sin(sc.theta()[i]);
  const double dx = q.x - sc.px()[i], dy = q.y - sc.py()[i];
  return {c * dx + s * dy, -s * dx + c * dy};
}

// Dense reference map (row-major, h x w) of agent i, per the documented
// layout and frames.
inline std::vector<int> reference(const Scene& sc, AgentId i, const MapConfig& cfg) {
  const std::uint32_t n = cfg.cells;
  const double E = cfg.extent;
  const bool local = cfg.frame == MapFrame::Local;
  auto tf = [&](Vec2 q) { return to_map_frame(sc, i, local, q); };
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

inline std::vector<int> dense(const SparseMap& m) {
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

inline SparseMap encode_one(MotionMapEncoder& enc, const Scene& sc, AgentId i) {
  SparseMap m;
  const AgentId ids[] = {i};
  enc.encode(sc, ids, std::span<SparseMap>(&m, 1));
  return m;
}

inline mnav::Polygon box(Vec2 c, double w, double h, double a) {
  std::vector<Vec2> v;
  for (auto [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
    const double x = sx * w / 2, y = sy * h / 2;
    v.push_back({c.x + x * std::cos(a) - y * std::sin(a), c.y + x * std::sin(a) + y * std::cos(a)});
  }
  return mnav::normalize_polygon(v, "box");
}

inline Scene random_scene(std::uint64_t seed, int agents, double half) {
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

}  // namespace mnav_test_maps
