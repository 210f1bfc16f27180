// Exact triangle-square intersection for the map encoders; the one
// translation unit of mnav_maps that includes CGAL.
//
// Two closed convex polygons are disjoint iff a line parallel to one of
// their edges separates them strictly (separating axis theorem). For a
// triangle T and an axis-parallel square S that leaves: the bounding boxes
// are disjoint (exact double comparisons), or all four corners of S lie
// strictly on the outer side of one edge of T (CGAL's exact orientation).
// Touching (a shared boundary point) is therefore "meets".
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include "raster.hpp"

namespace mnav::maps::detail {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P = K::Point_2;

bool meets(const P (&t)[3], double tx0, double ty0, double tx1, double ty1, double x0, double y0, double x1,
           double y1) {
  if (tx1 < x0 || tx0 > x1 || ty1 < y0 || ty0 > y1) return false;
  const P corner[4] = {P(x0, y0), P(x1, y0), P(x1, y1), P(x0, y1)};
  for (int e = 0; e < 3; ++e) {
    const P& a = t[e];
    const P& b = t[(e + 1) % 3];
    bool all_out = true;
    for (const P& c : corner)
      if (CGAL::orientation(a, b, c) != CGAL::RIGHT_TURN) {
        all_out = false;
        break;
      }
    if (all_out) return false;
  }
  return true;
}

}  // namespace

void raster_triangle(const Grid& g, const double* v, std::vector<std::uint32_t>& out) {
  P t[3] = {P(v[0], v[1]), P(v[2], v[3]), P(v[4], v[5])};
  // The edge test needs a counter-clockwise triangle.
  const auto o = CGAL::orientation(t[0], t[1], t[2]);
  if (o == CGAL::COLLINEAR) return;
  if (o == CGAL::CLOCKWISE) std::swap(t[1], t[2]);
  const double tx0 = std::min({v[0], v[2], v[4]}), tx1 = std::max({v[0], v[2], v[4]});
  const double ty0 = std::min({v[1], v[3], v[5]}), ty1 = std::max({v[1], v[3], v[5]});
  const double h = 0.5 * g.extent + g.extent / g.n;
  if (tx0 > h || tx1 < -h || ty0 > h || ty1 < -h) return;
  std::int64_t r0, r1;
  g.rows_for(ty0, ty1, r0, r1);
  // Slack on the band so rounding in the clipped extent cannot lose a
  // column; the exact test decides every candidate.
  const double slack = g.extent / g.n * 1e-6;
  for (std::int64_t row = r0; row <= r1; ++row) {
    const double ylo = g.row_lo(row), yhi = g.row_hi(row);
    if (ty1 < ylo || ty0 > yhi) continue;
    const double ba = ylo - slack, bb = yhi + slack;
    // x-extent of the triangle within the band [ba, bb]: vertices inside it
    // plus the crossings of its edges with the band's two lines.
    double xa = 1e300, xb = -1e300;
    for (int k = 0; k < 3; ++k) {
      const double px = v[2 * k], py = v[2 * k + 1];
      const double qx = v[(2 * k + 2) % 6], qy = v[(2 * k + 3) % 6];
      if (py >= ba && py <= bb) {
        xa = std::min(xa, px);
        xb = std::max(xb, px);
      }
      for (double y : {ba, bb})
        if ((py - y) * (qy - y) < 0.0) {
          const double x = px + (y - py) * (qx - px) / (qy - py);
          xa = std::min(xa, x);
          xb = std::max(xb, x);
        }
    }
    if (xa > xb) continue;
    std::int64_t c0, c1;
    g.cols_for(xa, xb, c0, c1);
    // T meets a cell of this row iff T ∩ band (convex, spanning the band's
    // height where it exists) meets the cell's x-range: the meeting columns
    // form one run. Find its ends with the exact test; fill between.
    auto hit = [&](std::int64_t col) {
      return meets(t, tx0, ty0, tx1, ty1, g.col_lo(col), ylo, g.col_hi(col), yhi);
    };
    while (c0 <= c1 && !hit(c0)) ++c0;
    while (c1 > c0 && !hit(c1)) --c1;
    for (std::int64_t col = c0; col <= c1; ++col) out.push_back(static_cast<std::uint32_t>(row * g.n + col));
  }
}

}  // namespace mnav::maps::detail
