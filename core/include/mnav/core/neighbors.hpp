// A k-d tree over the agents' centres: exact neighbour queries in
// O(log n + k) per query, built in O(n log n) and refitted in O(n).
//
// Inside Policy::act(), ask the step's context for the shared index of the
// current state (StepContext::neighbors()): it is built at most once per
// step, on first use, whichever policy asks first. The index gives the same
// answers as Scene::agents_within and Scene::nearest_agents, in the same
// order (nearest first, ties by the lower id), so a policy can switch from
// those O(n) scans without changing its results.
#pragma once

#include <atomic>
#include <cstdint>
#include <limits>
#include <mutex>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "mnav/core/export.hpp"
#include "mnav/core/types.hpp"

namespace mnav {

class Scene;
class ThreadPool;

class MNAV_CORE_API NeighborIndex {
 public:
  /// (squared distance, id), ordered by distance then id, so that ties never
  /// depend on the order in which the tree is searched.
  using Hit = std::pair<double, std::uint32_t>;
  /// What `self` is when no agent is to be left out.
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

  /// Builds over the scene's present agents (removed ones left out).
  void build(const Scene& scene);
  /// Builds over points (x[i], y[i]), i = 0..n-1, leaving out those whose
  /// `status` (if given) is Removed.
  /// With a pool (of more than one thread), large sets are built on its
  /// threads, into the same tree. Not from inside the pool's own work.
  void build(std::span<const double> x, std::span<const double> y, std::span<const AgentStatus> status = {},
             ThreadPool* pool = nullptr);
  /// The same tree for moved points: when the points are the ones of the
  /// last build (same n, nobody newly Removed), only the boxes are refitted
  /// to the new positions, in O(n); every 8th call (and otherwise) it builds
  /// afresh. Queries answer the same either way (a box only has to contain
  /// its points); a refitted tree is only a little slower to search while
  /// the boxes have grown.
  void update(std::span<const double> x, std::span<const double> y, std::span<const AgentStatus> status,
              ThreadPool* pool = nullptr);
  /// Points indexed (present agents at the last build).
  std::size_t size() const { return pts_.size(); }
  /// The id of the k-th indexed point in the tree's order (leaf by leaf,
  /// so points near each other in the order are near each other in space),
  /// k < size(). Queries made in this order reuse a NearestCache best.
  std::uint32_t id_at(std::size_t k) const { return pts_[k].id; }

  /// The at most `k` nearest points with squared distance < range2 (strict),
  /// except `self`, nearest first, into `out` (cleared first). O(log n + k).
  void nearest(Vec2 p, double range2, std::size_t k, std::uint32_t self, std::vector<Hit>& out) const;

  /// What nearest() may remember between the queries of one thread, to
  /// answer faster when they come leaf by leaf: for the leaf of the last
  /// `self` asked, the subtrees off its path to the root whose box comes
  /// within `reach2` (squared) of the leaf's box. Set `reach2` to the
  /// largest range2 the queries use (ORCA: its neighbour distance squared);
  /// a query with a larger one, at a point outside its leaf's box, or on a
  /// changed tree searches as without it. One per thread.
  struct NearestCache {
    double reach2 = 0.0;
    const NeighborIndex* index = nullptr;
    std::uint64_t version = 0;
    std::uint32_t leaf = 0;
    double near_reach2 = 0.0;         // the reach2 `near` was found for
    std::vector<std::uint32_t> near;
  };
  /// nearest() with a cache: the same answer, in the same order.
  void nearest(Vec2 p, double range2, std::size_t k, std::uint32_t self, std::vector<Hit>& out,
               NearestCache& cache) const;
  /// Every point with squared distance <= radius2, except `self`, nearest
  /// first, into `out` (cleared first). O(log n + hits).
  void within(Vec2 p, double radius2, std::uint32_t self, std::vector<Hit>& out) const;

  /// The tree's leaves (at most 16 points each), in pre-order: the unit
  /// that close_pairs() splits its work by.
  std::size_t leaves() const { return leaves_.size(); }
  /// Every pair (a, b), a < b, of indexed points whose squared distance is
  /// <= distance2, each found from exactly one leaf: those found from the
  /// leaves [leaf_begin, leaf_end) are appended to `out`, in no particular
  /// order. Calls on disjoint ranges may run at the same time; all leaves
  /// together give every pair once. One tree search per leaf, not per point.
  void close_pairs(double distance2, std::size_t leaf_begin, std::size_t leaf_end,
                   std::vector<std::pair<std::uint32_t, std::uint32_t>>& out) const;

  /// Scene::agents_within's answer: the agents whose centre is within
  /// `radius` of `p` (distance <= radius), nearest first, ties by index.
  std::vector<AgentId> agents_within(Vec2 p, double radius, std::optional<AgentId> exclude = {}) const;
  /// Scene::nearest_agents's answer: the `k` agents nearest to `p`.
  std::vector<AgentId> nearest_agents(Vec2 p, std::size_t k, std::optional<AgentId> exclude = {}) const;

 private:
  struct Node {
    double x0, y0, x1, y1;  // bounding box of the points below
    std::uint32_t begin, end;
    std::uint32_t left, right;  // children; 0 = leaf (the root is never a child)
  };
  // The node over pts_[begin, end) into nodes_[slot]: its box and, when it
  // is split, the partition of its points and its children's slots.
  void split_node(std::uint32_t begin, std::uint32_t end, std::uint32_t slot);
  void nearest_impl(Vec2 p, double range2, std::size_t k, std::uint32_t self, std::vector<Hit>& out,
                    NearestCache* cache) const;
  // The whole subtree (nodes_ is sized for the tree first).
  void build_node(std::uint32_t begin, std::uint32_t end, std::uint32_t slot);

  struct Point {
    double x, y;
    std::uint32_t id;
  };
  std::vector<Point> pts_;      // the centres, permuted so that each node owns a contiguous range
  std::vector<Node> nodes_;     // pre-order: children after their parent
  std::vector<std::uint32_t> leaves_;  // the leaf nodes, in pre-order
  std::vector<std::uint32_t> parent_;  // (nodes) each node's parent (the root's: 0)
  std::vector<std::uint32_t> leaf_of_; // (input size) each point's leaf; 0: not indexed
  std::size_t input_size_ = 0;  // x.size() at the last build
  std::uint64_t version_ = 0;   // new at every build and refit, unique in the process (NearestCache)
  unsigned age_ = 0;            // updates since the last build
};

/// The index of one scene's current state, refreshed on demand: what a
/// Simulation hands its policies through StepContext::neighbors() (the
/// scene's own, Scene::neighbor_cache()). It is fresh while the scene's
/// revision() is the one it was refitted at, so it goes stale by itself
/// when the agents move, come or go. get() is thread-safe (the first caller
/// after a change refits, the others wait), so it may be called from
/// inside ThreadPool::parallel_for.
class MNAV_CORE_API SceneNeighbors {
 public:
  /// The index of the scene's state as it is now (refitted from the last
  /// one when the agents are the same).
  /// `pool`, when given, refits or rebuilds on its threads (not from inside
  /// the pool's own work; policies asking from parallel_for give none).
  const NeighborIndex& get(const Scene& scene, ThreadPool* pool = nullptr);
  /// Forgets the state it was refitted at: the next get() refits.
  void invalidate() { revision_.store(kStale, std::memory_order_release); }

 private:
  static constexpr std::uint64_t kStale = 0;  // no scene's revision
  std::mutex mutex_;
  std::atomic<std::uint64_t> revision_{kStale};
  NeighborIndex index_;
};

}  // namespace mnav
