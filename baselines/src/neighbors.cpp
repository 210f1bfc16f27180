#include "neighbors.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mnav::baselines::detail {

void EdgeGrid::build(std::span<const ObstacleVertex> verts, double cell) {
  verts_ = verts;
  start_.clear();
  items_.clear();
  if (verts.empty()) return;
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const auto& v : verts) {
    x0 = std::min(x0, v.point.x);
    y0 = std::min(y0, v.point.y);
    x1 = std::max(x1, v.point.x);
    y1 = std::max(y1, v.point.y);
  }
  // At most 512 cells a side: huge worlds get coarser cells, not huge grids.
  cell_ = std::max({cell, (x1 - x0) / 512.0, (y1 - y0) / 512.0, 1e-3});
  x0_ = x0;
  y0_ = y0;
  nx_ = static_cast<std::int64_t>(std::floor((x1 - x0) / cell_)) + 1;
  ny_ = static_cast<std::int64_t>(std::floor((y1 - y0) / cell_)) + 1;
  auto cells_of = [&](std::uint32_t e, auto&& fn) {
    const Vec2 a = verts[e].point, b = verts[verts[e].next].point;
    const auto cx0 = static_cast<std::int64_t>(std::floor((std::min(a.x, b.x) - x0_) / cell_));
    const auto cx1 = static_cast<std::int64_t>(std::floor((std::max(a.x, b.x) - x0_) / cell_));
    const auto cy0 = static_cast<std::int64_t>(std::floor((std::min(a.y, b.y) - y0_) / cell_));
    const auto cy1 = static_cast<std::int64_t>(std::floor((std::max(a.y, b.y) - y0_) / cell_));
    for (std::int64_t cy = std::max<std::int64_t>(cy0, 0); cy <= std::min(cy1, ny_ - 1); ++cy)
      for (std::int64_t cx = std::max<std::int64_t>(cx0, 0); cx <= std::min(cx1, nx_ - 1); ++cx)
        fn(static_cast<std::size_t>(cy * nx_ + cx));
  };
  // Counting sort into CSR.
  start_.assign(static_cast<std::size_t>(nx_ * ny_) + 1, 0);
  const auto ne = static_cast<std::uint32_t>(verts.size());
  for (std::uint32_t e = 0; e < ne; ++e) cells_of(e, [&](std::size_t c) { ++start_[c + 1]; });
  for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  items_.resize(start_.back());
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::uint32_t e = 0; e < ne; ++e) cells_of(e, [&](std::size_t c) { items_[fill[c]++] = e; });
}

void EdgeGrid::query(Vec2 p, double range2, std::vector<Hit>& scratch, std::vector<std::uint32_t>& out) const {
  out.clear();
  scratch.clear();
  if (verts_.empty()) return;
  const double r = std::sqrt(range2);
  const auto cx0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor((p.x - r - x0_) / cell_)));
  const auto cx1 = std::min<std::int64_t>(nx_ - 1, static_cast<std::int64_t>(std::floor((p.x + r - x0_) / cell_)));
  const auto cy0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor((p.y - r - y0_) / cell_)));
  const auto cy1 = std::min<std::int64_t>(ny_ - 1, static_cast<std::int64_t>(std::floor((p.y + r - y0_) / cell_)));
  for (std::int64_t cy = cy0; cy <= cy1; ++cy) {
    for (std::int64_t cx = cx0; cx <= cx1; ++cx) {
      const auto c = static_cast<std::size_t>(cy * nx_ + cx);
      for (std::uint32_t k = start_[c]; k < start_[c + 1]; ++k) {
        const std::uint32_t e = items_[k];
        const Vec2 a = verts_[e].point, b = verts_[verts_[e].next].point;
        // Only edges that face the agent: p strictly right of a -> b.
        if (cross(b - a, p - a) >= 0.0) continue;
        const double d2 = dist2_point_segment(p, a, b);
        if (d2 < range2) scratch.push_back({d2, e});
      }
    }
  }
  // An edge may sit in several cells.
  std::sort(scratch.begin(), scratch.end());
  scratch.erase(std::unique(scratch.begin(), scratch.end()), scratch.end());
  for (const Hit& h : scratch) out.push_back(h.second);
}

}  // namespace mnav::baselines::detail
