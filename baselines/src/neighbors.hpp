// Spatial queries for ORCA (internal): a k-d tree over agent centres, built
// in O(n log n) and refitted in O(n) between builds, and a uniform grid over
// static obstacle edges.
#pragma once

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "mnav/baselines/orca_geometry.hpp"
#include "mnav/core/types.hpp"

namespace mnav::baselines::detail {

/// (squared distance, id), ordered by distance then id so that ties never
/// depend on traversal order.
using Hit = std::pair<double, std::uint32_t>;

class AgentTree {
 public:
  /// Builds over points (x[i], y[i]), i = 0..n-1, leaving out those whose
  /// `status` (if given) is Removed.
  void build(std::span<const double> x, std::span<const double> y, std::span<const AgentStatus> status = {});
  /// The same tree for moved points: when the points are the ones of the
  /// last build (same n, nobody newly Removed), only the boxes are refitted
  /// to the new positions, in O(n); every kRebuild-th call (and otherwise)
  /// it builds afresh. Queries answer the same either way (a box only has
  /// to contain its points); a refitted tree is only a little slower to
  /// search while the boxes have grown.
  void update(std::span<const double> x, std::span<const double> y, std::span<const AgentStatus> status);

  /// The at most `k` nearest points with squared distance < range2, except
  /// `self`, nearest first, into `out` (cleared first).
  void nearest(Vec2 p, double range2, std::size_t k, std::uint32_t self, std::vector<Hit>& out) const;

 private:
  struct Node {
    double x0, y0, x1, y1;  // bounding box of the points below
    std::uint32_t begin, end;
    std::uint32_t left, right;  // children; 0 = leaf (the root is never a child)
  };
  std::uint32_t build_node(std::uint32_t begin, std::uint32_t end);

  struct Point {
    double x, y;
    std::uint32_t id;
  };
  std::vector<Point> pts_;  // (n) the centres, permuted so that each node owns a contiguous range
  std::vector<Node> nodes_;  // pre-order: children after their parent
  std::size_t input_size_ = 0;  // x.size() at the last build
  unsigned age_ = 0;            // updates since the last build
};

class EdgeGrid {
 public:
  /// Indexes every edge of `verts` (edge k: vertex k -> next). `cell` is
  /// the cell size in m (at least the typical query range works best).
  void build(std::span<const ObstacleVertex> verts, double cell);
  bool empty() const { return verts_.empty(); }

  /// Edges whose segment is closer than sqrt(range2) to p and that have p
  /// strictly on their free (right) side, nearest first (ties by index).
  void query(Vec2 p, double range2, std::vector<Hit>& scratch, std::vector<std::uint32_t>& out) const;

 private:
  std::span<const ObstacleVertex> verts_;
  double x0_ = 0, y0_ = 0, cell_ = 1;
  std::int64_t nx_ = 0, ny_ = 0;
  std::vector<std::uint32_t> start_;  // (nx*ny + 1) CSR offsets
  std::vector<std::uint32_t> items_;  // edge indices per cell
};

}  // namespace mnav::baselines::detail
