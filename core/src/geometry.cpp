#include "mnav/core/geometry.hpp"

#include <algorithm>
#include <limits>

namespace mnav {

double signed_area(const Polygon& p) {
  double a = 0.0;
  for (std::size_t i = 0, n = p.size(); i < n; ++i) a += cross(p[i], p[(i + 1) % n]);
  return 0.5 * a;
}

bool point_in_polygon(Vec2 q, const Polygon& p) {
  const std::size_t n = p.size();
  bool inside = false;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2 a = p[j], b = p[i];
    if (dist2_point_segment(q, a, b) == 0.0) return true;  // on the boundary
    if ((b.y > q.y) != (a.y > q.y)) {
      const double x = a.x + (q.y - a.y) * (b.x - a.x) / (b.y - a.y);
      if (q.x < x) inside = !inside;
    }
  }
  return inside;
}

double dist2_point_boundary(Vec2 q, const Polygon& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, n = p.size(); i < n; ++i)
    best = std::min(best, dist2_point_segment(q, p[i], p[(i + 1) % n]));
  return best;
}

bool disc_meets_polygon(Vec2 c, double r, const Polygon& p) {
  return point_in_polygon(c, p) || dist2_point_boundary(c, p) <= r * r;
}

}  // namespace mnav
