#include "mnav/core/roadmap.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <string>

#include "mnav/core/error.hpp"

namespace mnav {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Relative slack on clearances: nodes sit at c (1 + kRel), tests ask for
// c (1 - kRel), so a segment that runs exactly at c (between the nodes of
// one polygon edge) is not lost to round-off.
constexpr double kRel = 1e-9;

// Sign of the orientation of (a, b, c): > 0 when c is left of a -> b.
double orient(Vec2 a, Vec2 b, Vec2 c) { return cross(b - a, c - a); }

// Squared distance between segments [a, b] and [c, d]: 0 when they cross,
// else the smallest end-point-to-segment distance (the minimum of the
// distance between two non-crossing segments is attained at an end point).
// A near-degenerate crossing missed by the signs has an end point within
// round-off of the other segment, so it still reports ~0.
double seg_seg_dist2(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const double o1 = orient(a, b, c), o2 = orient(a, b, d);
  const double o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0)) && ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0)))
    return 0.0;
  return std::min(std::min(dist2_point_segment(a, c, d), dist2_point_segment(b, c, d)),
                  std::min(dist2_point_segment(c, a, b), dist2_point_segment(d, a, b)));
}

// Crossing-number test; points on the boundary may go either way (callers
// also look at the distance to the boundary).
bool inside(const std::vector<Vec2>& v, Vec2 p) {
  bool in = false;
  for (std::size_t k = 0, j = v.size() - 1; k < v.size(); j = k++) {
    const Vec2 a = v[j], b = v[k];
    if ((a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x)) in = !in;
  }
  return in;
}

Vec2 unit(Vec2 d) { return d / norm(d); }

// Whether segment [a, b] keeps disc.r + radius from every disc.
bool clear_of(std::span<const Roadmap::Disc> discs, double radius, Vec2 a, Vec2 b) {
  for (const Roadmap::Disc& d : discs)
    if (dist2_point_segment(d.c, a, b) < (d.r + radius) * (d.r + radius)) return false;
  return true;
}

}  // namespace

void Roadmap::build(const std::vector<Polygon>& obstacles, double clear) {
  c_ = clear;
  polys_.clear();
  nodes_.clear();
  fields_.clear();
  field_index_.clear();
  for (const Polygon& poly : obstacles) {
    if (poly.size() < 3) continue;
    Poly q{poly, kInf, kInf, -kInf, -kInf};
    for (Vec2 v : poly) {
      q.x0 = std::min(q.x0, v.x), q.y0 = std::min(q.y0, v.y);
      q.x1 = std::max(q.x1, v.x), q.y1 = std::max(q.y1, v.y);
    }
    polys_.push_back(std::move(q));
  }

  // Candidate nodes at the convex vertices (see the header for the shape).
  const double push = c_ * (1.0 + kRel);
  const double need = c_ * (1.0 - kRel);
  auto keep = [&](Vec2 n) {
    if (clearance(n, c_) >= need) nodes_.push_back(n);
  };
  for (const Poly& q : polys_) {
    const std::size_t n = q.v.size();
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2 prev = q.v[(k + n - 1) % n], cur = q.v[k], nxt = q.v[(k + 1) % n];
      if (!(norm2(cur - prev) > 0.0) || !(norm2(nxt - cur) > 0.0)) continue;  // repeated vertex
      const Vec2 d1 = unit(cur - prev), d2 = unit(nxt - cur);
      if (cross(d1, d2) <= 0.0) continue;  // reflex (or straight): nothing to go round
      // CCW polygon: the outward normal of an edge is its direction turned right.
      const Vec2 n1{d1.y, -d1.x}, n2{d2.y, -d2.x};
      const Vec2 u = n1 + n2;  // |u| = 2 cos(turn / 2)
      const double u2 = norm2(u);
      if (u2 >= 1.0) {
        keep(cur + u * (2.0 * push / u2));  // miter: at distance c from both edge lines
      } else {
        keep(cur + (n1 + d1) * push);
        keep(cur + (n2 - d2) * push);
      }
      if (nodes_.size() > kMaxNodes)
        throw Error("", "params.roadmap",
                    "the obstacles give more than " + std::to_string(kMaxNodes) +
                        " roadmap nodes; run without roadmap");
    }
  }

  // Visibility edges, i < j, kept in both directions (CSR).
  std::vector<std::vector<std::pair<std::uint32_t, double>>> adj(nodes_.size());
  for (std::uint32_t i = 0; i < nodes_.size(); ++i)
    for (std::uint32_t j = i + 1; j < nodes_.size(); ++j)
      if (segment_clear(nodes_[i], nodes_[j], need)) {
        const double len = norm(nodes_[j] - nodes_[i]);
        adj[i].push_back({j, len});
        adj[j].push_back({i, len});
      }
  adj_start_.assign(1, 0);
  adj_.clear();
  for (const auto& a : adj) {
    adj_.insert(adj_.end(), a.begin(), a.end());
    adj_start_.push_back(static_cast<std::uint32_t>(adj_.size()));
  }
}

double Roadmap::clearance(Vec2 p, double cap) const {
  double best = cap;
  for (const Poly& q : polys_) {
    // Distance to the bounding box bounds the distance to the polygon from below.
    const double bx = std::max({q.x0 - p.x, 0.0, p.x - q.x1});
    const double by = std::max({q.y0 - p.y, 0.0, p.y - q.y1});
    if (bx * bx + by * by >= best * best) continue;
    if (bx == 0.0 && by == 0.0 && inside(q.v, p)) return 0.0;
    for (std::size_t k = 0, j = q.v.size() - 1; k < q.v.size(); j = k++)
      best = std::min(best, std::sqrt(dist2_point_segment(p, q.v[j], q.v[k])));
  }
  return best;
}

bool Roadmap::segment_clear(Vec2 a, Vec2 b, double need) const {
  const double need2 = need * need;
  const double x0 = std::min(a.x, b.x) - need, x1 = std::max(a.x, b.x) + need;
  const double y0 = std::min(a.y, b.y) - need, y1 = std::max(a.y, b.y) + need;
  for (const Poly& q : polys_) {
    if (q.x1 < x0 || q.x0 > x1 || q.y1 < y0 || q.y0 > y1) continue;
    for (std::size_t k = 0, j = q.v.size() - 1; k < q.v.size(); j = k++)
      if (seg_seg_dist2(a, b, q.v[j], q.v[k]) < need2) return false;
  }
  return true;
}

std::uint32_t Roadmap::field_for(Vec2 goal) {
  const auto key = std::make_pair(goal.x, goal.y);
  if (auto it = field_index_.find(key); it != field_index_.end()) return it->second;

  Field fd;
  fd.goal = goal;
  fd.goal_clearance = clearance(goal, c_) * (1.0 - kRel);
  if (fd.goal_clearance > 0.0)
    for (std::uint32_t j = 0; j < nodes_.size(); ++j)
      if (segment_clear(goal, nodes_[j], fd.goal_clearance)) fd.direct.push_back(j);
  search(fd, {}, 0.0);
  fields_.push_back(std::move(fd));
  const auto idx = static_cast<std::uint32_t>(fields_.size() - 1);
  field_index_.emplace(key, idx);
  return idx;
}

void Roadmap::search(Field& fd, std::span<const Disc> blockers, double radius) const {
  auto unblocked = [&](Vec2 a, Vec2 b) { return clear_of(blockers, radius, a, b); };
  fd.dist.assign(nodes_.size(), kInf);
  fd.next.assign(nodes_.size(), -1);
  // Dijkstra from the goal; (distance, node) pairs order ties by index.
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  for (std::uint32_t j : fd.direct)
    if (unblocked(fd.goal, nodes_[j])) {
      fd.dist[j] = norm(nodes_[j] - fd.goal);
      open.push({fd.dist[j], j});
    }
  while (!open.empty()) {
    const auto [d, k] = open.top();
    open.pop();
    if (d > fd.dist[k]) continue;  // stale entry
    for (std::uint32_t e = adj_start_[k]; e < adj_start_[k + 1]; ++e) {
      const auto [j, len] = adj_[e];
      if (d + len < fd.dist[j] && unblocked(nodes_[k], nodes_[j])) {
        fd.dist[j] = d + len;
        fd.next[j] = static_cast<std::int32_t>(k);
        open.push({fd.dist[j], j});
      }
    }
  }
}

std::int32_t Roadmap::choose(const Field& fd, Vec2 p, double radius, Scratch& w,
                             std::span<const Disc> blockers) const {
  auto unblocked = [&](Vec2 a, Vec2 b) { return clear_of(blockers, radius, a, b); };
  const double cp = clearance(p, c_);
  if (cp <= 0.0) return kNone;
  // First with the agent's own clearance (up to c), then, when nothing is
  // visible so, with its radius (collision-free only).
  const double need1 = cp * (1.0 - kRel);
  const double need2 = std::min(need1, radius * (1.0 - kRel));
  auto pick = [&](double need) -> std::int32_t {
    if (fd.goal_clearance > 0.0 && segment_clear(p, fd.goal, std::min(need, fd.goal_clearance)) &&
        unblocked(p, fd.goal))
      return kGoal;
    // Candidates by increasing |p - n| + dist(n); the first visible one is
    // the best visible one. A heap, because usually one of the first few is.
    w.clear();
    for (std::uint32_t j = 0; j < nodes_.size(); ++j) {
      if (fd.dist[j] == kInf) continue;
      const double dd = norm(nodes_[j] - p);
      if (dd <= 1e-9) continue;  // standing on it: its successor is visible and no worse
      w.push_back({dd + fd.dist[j], j});
    }
    std::make_heap(w.begin(), w.end(), std::greater<>());
    while (!w.empty()) {
      std::pop_heap(w.begin(), w.end(), std::greater<>());
      const std::uint32_t j = w.back().second;
      w.pop_back();
      if (segment_clear(p, nodes_[j], need) && unblocked(p, nodes_[j])) return static_cast<std::int32_t>(j);
    }
    return kNone;
  };
  const std::int32_t k = pick(need1);
  if (k != kNone || need2 >= need1) return k;
  return pick(need2);
}

Vec2 Roadmap::waypoint(std::uint32_t f, Vec2 p, double radius, Scratch& w, bool* found, double* length) const {
  const Field& fd = fields_[f];
  return answer(fd, choose(fd, p, radius, w), p, found, length);
}

Vec2 Roadmap::waypoint_avoiding(std::uint32_t f, std::span<const Disc> blockers, Vec2 p, double radius, Scratch& w,
                                bool* found, double* length) const {
  if (blockers.empty()) return waypoint(f, p, radius, w, found, length);
  const Field& base = fields_[f];
  Field fd;  // the same goal and links, searched without the blocked edges
  fd.goal = base.goal;
  fd.goal_clearance = base.goal_clearance;
  fd.direct = base.direct;
  search(fd, blockers, radius);
  const std::int32_t k = choose(fd, p, radius, w, blockers);
  if (k == kNone) return waypoint(f, p, radius, w, found, length);
  return answer(fd, k, p, found, length);
}

Vec2 Roadmap::waypoint_ahead(std::uint32_t f, std::span<const Disc> blockers, Vec2 p, double radius, double ahead,
                             Scratch& w, bool* found, double* length) const {
  const Field& base = fields_[f];
  std::int32_t k = choose(base, p, radius, w);
  const Field* fd = &base;
  Field avoiding;
  if (!blockers.empty()) {
    avoiding.goal = base.goal;
    avoiding.goal_clearance = base.goal_clearance;
    avoiding.direct = base.direct;
    search(avoiding, blockers, radius);
    // As waypoint_avoiding(): when no path avoids the blockers, waypoint()'s.
    if (const std::int32_t kb = choose(avoiding, p, radius, w, blockers); kb != kNone) {
      k = kb;
      fd = &avoiding;
    }
  }
  const Vec2 wp = answer(*fd, k, p, found, length);
  if (k < 0 || !(ahead > 0.0)) return wp;
  return ahead_of(*fd, k, p, ahead);
}

Vec2 Roadmap::ahead_of(const Field& fd, std::int32_t k, Vec2 p, double ahead) const {
  // Walk the route from node k while it stays within `ahead` of p; on the
  // first leg that leaves the circle, the point where it does.
  Vec2 a = nodes_[static_cast<std::size_t>(k)];
  for (std::size_t guard = 0; guard <= nodes_.size(); ++guard) {
    if (norm(a - p) >= ahead || k < 0) return a;  // k < 0: the goal, where the route ends
    const std::int32_t nk = fd.next[static_cast<std::size_t>(k)];
    const Vec2 b = nk >= 0 ? nodes_[static_cast<std::size_t>(nk)] : fd.goal;
    if (norm(b - p) >= ahead) {
      // |a + t (b - a) - p| = ahead for the t in (0, 1]; |a - p| < ahead,
      // so exactly one root is positive.
      const Vec2 e = b - a, q = a - p;
      const double ee = dot(e, e), qe = dot(q, e), qq = dot(q, q) - ahead * ahead;
      const double t = (-qe + std::sqrt(std::max(0.0, qe * qe - ee * qq))) / ee;
      return a + std::clamp(t, 0.0, 1.0) * e;
    }
    a = b;
    k = nk >= 0 ? nk : kGoal;
  }
  return a;
}

double Roadmap::ray_distance(Vec2 p, Vec2 d, double cap) const {
  double best = cap;
  for (const Poly& q : polys_) {
    if (inside(q.v, p)) return 0.0;
    for (std::size_t k = 0, j = q.v.size() - 1; k < q.v.size(); j = k++) {
      const Vec2 a = q.v[j], e = q.v[k] - a;
      const double den = cross(d, e);
      if (den == 0.0) continue;  // parallel: met at an end point by a neighbouring edge, if at all
      const double t = cross(a - p, e) / den, u = cross(a - p, d) / den;
      if (t >= 0.0 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
    }
  }
  return best;
}

Vec2 Roadmap::answer(const Field& fd, std::int32_t k, Vec2 p, bool* found, double* length) const {
  if (found) *found = k != kNone;
  if (k < 0) {
    if (length) *length = norm(fd.goal - p);
    return fd.goal;
  }
  const Vec2 n = nodes_[static_cast<std::size_t>(k)];
  if (length) *length = norm(n - p) + fd.dist[static_cast<std::size_t>(k)];
  return n;
}

std::vector<Vec2> Roadmap::route(std::uint32_t f, Vec2 p, double radius) const {
  const Field& fd = fields_[f];
  Scratch w;
  std::int32_t k = choose(fd, p, radius, w);
  if (k == kNone) return {};
  std::vector<Vec2> out{p};
  for (std::size_t guard = 0; k >= 0 && guard <= nodes_.size(); ++guard) {
    out.push_back(nodes_[static_cast<std::size_t>(k)]);
    k = fd.next[static_cast<std::size_t>(k)];
  }
  out.push_back(fd.goal);
  return out;
}

}  // namespace mnav
