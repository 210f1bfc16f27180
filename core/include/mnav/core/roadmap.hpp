// A global guide (used by the ORCA policies and the learned policies'
// `guide`): a visibility graph over
// the static obstacles whose paths keep a clearance c from every polygon,
// shortest distances to each goal, and the per-step waypoint query.
//
// Nodes: each convex vertex of each polygon pushed outward. When the
// interior angle is at least 60 degrees, one node on the outer bisector at
// c / sin(angle / 2) (the vertex of the polygon offset by c with mitred
// corners, so the segment between the nodes of an edge's two ends runs
// parallel to it at exactly c); sharper vertices get two nodes, c beyond the
// tip along each edge and c outward (a square cap, so the miter stays
// bounded). Nodes closer than c to any polygon (inside another obstacle,
// in a joint of two walls) are dropped.
//
// Edges: node pairs whose segment keeps distance >= c from every polygon,
// decided exactly (segment-to-edge distances, no sampling). Agent positions
// and goals connect to nodes with the clearance min(c, their own), so a
// robot already closer than c to a wall may still move along or away
// from it, never closer.
//
// Distances to a goal come from Dijkstra over the graph, computed once per
// distinct goal. A query from p then needs at most one visibility test per
// node, tried in increasing order of |p - n| + dist(n), stopping at the
// first visible one.
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <utility>
#include <vector>

#include "mnav/core/export.hpp"
#include "mnav/core/scene.hpp"
#include "mnav/core/types.hpp"

namespace mnav {

class MNAV_CORE_API Roadmap {
 public:
  /// Largest number of nodes accepted; build() throws mnav::Error beyond it
  /// (the graph costs O(nodes^2 * obstacles) to build).
  static constexpr std::size_t kMaxNodes = 3000;

  /// Builds nodes and edges for clearance c > 0 (m) around `obstacles`
  /// (simple CCW polygons, as the Scene stores them). Clears the goal cache.
  void build(const std::vector<Polygon>& obstacles, double clearance);

  /// Index of the distance field for `goal`, computed on first use
  /// (not thread-safe: call before the parallel part of a step).
  std::uint32_t field_for(Vec2 goal);

  /// Scratch for waypoint(): (cost, node) candidates.
  using Scratch = std::vector<std::pair<double, std::uint32_t>>;

  /// Where an agent at `p` (radius `radius`) should head to reach the goal
  /// of field `f`: the goal when it is visible, else the visible node with
  /// the least |p - n| + dist(n, goal) ("visible": the segment keeps
  /// min(c, clearance(p)) from every polygon; if none is, then the agent's
  /// radius). When nothing is visible, or p is inside or touching an
  /// obstacle, the goal (the caller's straight-line fallback). Sets
  /// `*found` (if given) to whether a path was found and `*length` (if
  /// given) to the length of the path through the waypoint, |p - n| +
  /// dist(n, goal) (|p - goal| when the goal is the waypoint or none was
  /// found). Thread-safe.
  Vec2 waypoint(std::uint32_t f, Vec2 p, double radius, Scratch& w, bool* found = nullptr,
                double* length = nullptr) const;

  /// A disc a path must keep clear of (centre, radius).
  struct Disc {
    Vec2 c;
    double r;
  };
  /// waypoint() on the graph without what comes closer than disc.r + radius
  /// to a blocker: edges, the goal's links and p's own first leg. A private
  /// Dijkstra from the goal of field f (not cached; O(E log V + E x
  /// blockers)). When no path avoids the blockers, the same as waypoint().
  /// Thread-safe.
  Vec2 waypoint_avoiding(std::uint32_t f, std::span<const Disc> blockers, Vec2 p, double radius, Scratch& w,
                         bool* found = nullptr, double* length = nullptr) const;

  /// waypoint_avoiding() (waypoint() when `blockers` is empty) with a look-
  /// ahead: when the chosen waypoint lies nearer than `ahead` to p, the
  /// point where the route on from it (toward the goal) leaves the circle of
  /// radius `ahead` round p, or the goal if the route ends inside it. A
  /// robot that stands on or beside a node of its route is then guided
  /// along the route's next leg instead of toward the node itself, which
  /// may lie beside or behind it. As the point lies on a leg that keeps c
  /// from every polygon and p is within `ahead` of that leg's start, the
  /// segment from p to it keeps c - ahead. `*length` is waypoint()'s (the
  /// path through the chosen waypoint). ahead <= 0: the waypoint itself.
  /// Thread-safe.
  Vec2 waypoint_ahead(std::uint32_t f, std::span<const Disc> blockers, Vec2 p, double radius, double ahead,
                      Scratch& w, bool* found = nullptr, double* length = nullptr) const;

  /// Distance from p along the unit direction d to the first obstacle
  /// boundary (0 inside an obstacle), capped at `cap`.
  double ray_distance(Vec2 p, Vec2 d, double cap) const;

  /// The whole route from p: p, the waypoints, the goal; empty when there
  /// is no path. Follows waypoint()'s first choice, then the graph.
  std::vector<Vec2> route(std::uint32_t f, Vec2 p, double radius) const;

  /// Distance from p to the nearest polygon (0 inside one), capped at `cap`.
  double clearance(Vec2 p, double cap) const;
  /// Whether segment [a, b] keeps distance >= need from every polygon. The
  /// end points must be outside every polygon.
  bool segment_clear(Vec2 a, Vec2 b, double need) const;

  double clearance_m() const { return c_; }
  std::size_t num_nodes() const { return nodes_.size(); }
  Vec2 node(std::size_t k) const { return nodes_[k]; }
  bool empty() const { return polys_.empty(); }

 private:
  struct Poly {
    std::vector<Vec2> v;
    double x0, y0, x1, y1;  // bounding box
  };
  struct Field {
    Vec2 goal;
    double goal_clearance;      // min(c, clearance(goal))
    std::vector<double> dist;   // (nnode) path length to the goal, inf if unreachable
    std::vector<std::int32_t> next;  // (nnode) next node toward the goal, -1 = the goal itself
    std::vector<std::uint32_t> direct;  // nodes joined to the goal by a clear segment
  };

  static constexpr std::int32_t kGoal = -1, kNone = -2;
  // waypoint()'s choice: a node index, kGoal or kNone.
  std::int32_t choose(const Field& fd, Vec2 p, double radius, Scratch& w,
                      std::span<const Disc> blockers = {}) const;
  Vec2 answer(const Field& fd, std::int32_t k, Vec2 p, bool* found, double* length) const;
  // The look-ahead point of waypoint_ahead() from choice k of field fd.
  Vec2 ahead_of(const Field& fd, std::int32_t k, Vec2 p, double ahead) const;
  // Dijkstra from fd.goal through fd.direct over the edges that keep
  // disc.r + radius from every blocker; fills fd.dist and fd.next.
  void search(Field& fd, std::span<const Disc> blockers, double radius) const;

  double c_ = 0.0;
  std::vector<Poly> polys_;
  std::vector<Vec2> nodes_;                       // (nnode)
  std::vector<std::uint32_t> adj_start_;          // (nnode + 1) CSR offsets
  std::vector<std::pair<std::uint32_t, double>> adj_;  // (node, length)
  std::vector<Field> fields_;
  std::map<std::pair<double, double>, std::uint32_t> field_index_;  // goal -> fields_ index
};

}  // namespace mnav
