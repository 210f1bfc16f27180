#include "mnav/core/geometry.hpp"

#include <algorithm>
#include <cmath>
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

ObstaclePoint closest_boundary_point(Vec2 q, const Polygon& p) {
  ObstaclePoint out;
  double best = std::numeric_limits<double>::infinity();
  std::size_t edge = 0;
  for (std::size_t i = 0, n = p.size(); i < n; ++i) {
    const Vec2 c = closest_point_segment(q, p[i], p[(i + 1) % n]);
    const double d2 = norm2(q - c);
    if (d2 < best) {
      best = d2;
      out.point = c;
      edge = i;
    }
  }
  if (p.empty()) return out;
  const bool inside = point_in_polygon(q, p);
  const double d = std::sqrt(best);
  if (d > 0.0) {
    const Vec2 away = (q - out.point) * (1.0 / d);
    out.normal = inside ? Vec2{-away.x, -away.y} : away;
    out.distance = inside ? -d : d;
  } else {
    // On the boundary: the edge's outward normal (right of a CCW edge).
    const Vec2 e = p[(edge + 1) % p.size()] - p[edge];
    const double len = norm(e);
    out.normal = len > 0.0 ? Vec2{e.y / len, -e.x / len} : Vec2{0.0, 0.0};
    out.distance = 0.0;
  }
  return out;
}

double disc_signed_distance(Vec2 c, double r, const Polygon& p) { return closest_boundary_point(c, p).distance - r; }

bool disc_meets_polygon(Vec2 c, double r, const Polygon& p) {
  return point_in_polygon(c, p) || dist2_point_boundary(c, p) <= r * r;
}

}  // namespace mnav
