// Spatial queries for ORCA (internal): a uniform grid over static obstacle
// edges. (The agents' k-d tree is the scene's: mnav/core/neighbors.hpp.)
#pragma once

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "mnav/baselines/orca_geometry.hpp"
#include "mnav/core/neighbors.hpp"
#include "mnav/core/types.hpp"

namespace mnav::baselines::detail {

/// (squared distance, id), ordered by distance then id.
using Hit = NeighborIndex::Hit;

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
