// Internal: exact rasterisation of discs and triangles onto the square grid
// of a motion-information map (layout in mnav/maps/motion_map.hpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace mnav::maps::detail {

struct Grid {
  std::uint32_t n = 1;  // cells per side
  double extent = 1.0;  // m

  double col_lo(std::int64_t c) const { return -0.5 * extent + (static_cast<double>(c) * extent) / n; }
  double col_hi(std::int64_t c) const { return col_lo(c + 1); }
  double row_hi(std::int64_t r) const { return 0.5 * extent - (static_cast<double>(r) * extent) / n; }
  double row_lo(std::int64_t r) const { return row_hi(r + 1); }

  // Candidate index ranges (padded by one cell against rounding, clamped);
  // empty when hi < lo.
  void cols_for(double x0, double x1, std::int64_t& lo, std::int64_t& hi) const {
    lo = clampi(std::floor((x0 + 0.5 * extent) * n / extent) - 1);
    hi = clampi(std::floor((x1 + 0.5 * extent) * n / extent) + 1);
  }
  void rows_for(double y0, double y1, std::int64_t& lo, std::int64_t& hi) const {
    lo = clampi(std::floor((0.5 * extent - y1) * n / extent) - 1);
    hi = clampi(std::floor((0.5 * extent - y0) * n / extent) + 1);
  }

 private:
  std::int64_t clampi(double v) const {
    if (!(v == v)) return 0;
    return static_cast<std::int64_t>(std::clamp(v, -1.0, static_cast<double>(n)));
  }
};

/// Appends row * n + col of every cell the closed disc (cx, cy, r) meets:
/// the centre clamped to the closed cell is within distance r.
inline void raster_disc(const Grid& g, double cx, double cy, double r, std::vector<std::uint32_t>& out) {
  std::int64_t c0, c1, r0, r1;
  g.cols_for(cx - r, cx + r, c0, c1);
  g.rows_for(cy - r, cy + r, r0, r1);
  c0 = std::max<std::int64_t>(c0, 0);
  r0 = std::max<std::int64_t>(r0, 0);
  c1 = std::min<std::int64_t>(c1, g.n - 1);
  r1 = std::min<std::int64_t>(r1, g.n - 1);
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
