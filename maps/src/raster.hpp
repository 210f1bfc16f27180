// Internal: exact rasterisation of discs and triangles onto the square grid
// of a motion-information map (layout in mnav/maps/motion_map.hpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstddef>
#include <vector>

namespace mnav::maps::detail {

/// The cell boundaries of one map configuration, tabulated once so the
/// rasterisers never divide: xb[c] = -E/2 + (c*E)/n and yb[r] = E/2 - (r*E)/n
/// for 0 <= c, r <= n (exactly the documented formulas).
struct Grid {
  std::uint32_t n = 1;  // cells per side
  double extent = 1.0;  // m
  double inv_cell = 1.0;  // n / E
  std::vector<double> xb, yb;  // (n + 1)

  Grid() = default;
  Grid(std::uint32_t cells, double e) : n(cells), extent(e), inv_cell(cells / e), xb(cells + 1), yb(cells + 1) {
    for (std::uint32_t k = 0; k <= n; ++k) {
      xb[k] = -0.5 * extent + (static_cast<double>(k) * extent) / n;
      yb[k] = 0.5 * extent - (static_cast<double>(k) * extent) / n;
    }
  }

  double col_lo(std::int64_t c) const { return xb[static_cast<std::size_t>(c)]; }
  double col_hi(std::int64_t c) const { return xb[static_cast<std::size_t>(c) + 1]; }
  double row_hi(std::int64_t r) const { return yb[static_cast<std::size_t>(r)]; }
  double row_lo(std::int64_t r) const { return yb[static_cast<std::size_t>(r) + 1]; }

  // Candidate index ranges: every cell whose tabulated boundaries meet
  // [v0 - tol, v1 + tol], tol = 1e-7 cell (slack for rounding in the
  // object's extent; the exact test decides), clamped to [0, n-1]. The
  // first guess from the cell size is corrected against the table.
  void cols_for(double x0, double x1, std::int64_t& lo, std::int64_t& hi) const {
    const double tol = 1e-7 / inv_cell;
    x0 -= tol;
    x1 += tol;
    lo = clampi(std::floor((x0 + 0.5 * extent) * inv_cell));
    hi = clampi(std::floor((x1 + 0.5 * extent) * inv_cell));
    const auto last = static_cast<std::int64_t>(n) - 1;
    while (lo > 0 && xb[lo] >= x0) --lo;
    while (lo < last && xb[lo + 1] < x0) ++lo;
    while (hi < last && xb[hi + 1] <= x1) ++hi;
    while (hi > 0 && xb[hi] > x1) --hi;
  }
  void rows_for(double y0, double y1, std::int64_t& lo, std::int64_t& hi) const {
    const double tol = 1e-7 / inv_cell;
    y0 -= tol;
    y1 += tol;
    lo = clampi(std::floor((0.5 * extent - y1) * inv_cell));
    hi = clampi(std::floor((0.5 * extent - y0) * inv_cell));
    const auto last = static_cast<std::int64_t>(n) - 1;
    while (lo > 0 && yb[lo] <= y1) --lo;
    while (lo < last && yb[lo + 1] > y1) ++lo;
    while (hi < last && yb[hi + 1] >= y0) ++hi;
    while (hi > 0 && yb[hi] < y0) --hi;
  }

 private:
  std::int64_t clampi(double v) const {
    if (!(v == v)) return 0;
    return static_cast<std::int64_t>(std::clamp(v, 0.0, static_cast<double>(n) - 1.0));
  }
};

/// Appends row * n + col of every cell the closed disc (cx, cy, r) meets:
/// the centre clamped to the closed cell is within distance r.
inline void raster_disc(const Grid& g, double cx, double cy, double r, std::vector<std::uint32_t>& out) {
  std::int64_t c0, c1, r0, r1;
  // Entirely outside the map (with a cell of slack): nothing to test.
  const double h = 0.5 * g.extent + g.extent / g.n;
  if (cx - r > h || cx + r < -h || cy - r > h || cy + r < -h) return;
  g.cols_for(cx - r, cx + r, c0, c1);
  g.rows_for(cy - r, cy + r, r0, r1);
  const double r2 = r * r;
  for (std::int64_t row = r0; row <= r1; ++row) {
    const double ylo = g.row_lo(row), yhi = g.row_hi(row);
    const double dy = cy < ylo ? ylo - cy : (cy > yhi ? cy - yhi : 0.0);
    if (dy * dy > r2) continue;
    for (std::int64_t col = c0; col <= c1; ++col) {
      const double xlo = g.col_lo(col), xhi = g.col_hi(col);
      const double dx = cx < xlo ? xlo - cx : (cx > xhi ? cx - xhi : 0.0);
      if (dx * dx + dy * dy <= r2) out.push_back(static_cast<std::uint32_t>(row * g.n + col));
    }
  }
}

/// Appends row * n + col of every cell the closed triangle (x0 y0 x1 y1 x2 y2,
/// either orientation, non-degenerate) meets, decided with exact predicates
/// (CGAL, raster_cgal.cpp). Rows outside the triangle's band and columns far
/// from its extent in each row are never tested.
void raster_triangle(const Grid& g, const double* tri, std::vector<std::uint32_t>& out);

}  // namespace mnav::maps::detail
