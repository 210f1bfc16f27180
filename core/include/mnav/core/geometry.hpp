// Exact polygon processing (CGAL behind the boundary) and plain-double
// geometric queries shared by validation, sensors and tests.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "mnav/core/export.hpp"
#include "mnav/core/scene.hpp"
#include "mnav/core/types.hpp"

namespace mnav {

/// Validates and normalises an obstacle polygon with CGAL's exact predicates:
/// drops a closing vertex equal to the first, repeated consecutive vertices
/// and collinear vertices; rejects fewer than 3 remaining vertices (degenerate,
/// zero area) and self-intersecting outlines; returns it counter-clockwise.
/// Throws mnav::Error with `field` on failure.
MNAV_CORE_API Polygon normalize_polygon(const std::vector<Vec2>& vertices,
                                        const std::string& field);

/// Triangles covering a normalised simple polygon exactly (CGAL constrained
/// triangulation restricted to the interior). Each triangle is CCW.
MNAV_CORE_API std::vector<std::array<Vec2, 3>> triangulate_polygon(const Polygon& polygon);

/// True when p lies inside or on the boundary of the polygon (double
/// arithmetic; crossing-number test).
MNAV_CORE_API bool point_in_polygon(Vec2 p, const Polygon& polygon);

/// Squared distance from p to the polygon's boundary.
MNAV_CORE_API double dist2_point_boundary(Vec2 p, const Polygon& polygon);

/// The point of the polygon's boundary nearest to p, the outward unit
/// normal there, and the signed distance (> 0 outside, < 0 inside, 0 on the
/// boundary). At a vertex the normal points from the vertex to p (outside)
/// or away from p (inside); when p is on the boundary, the normal is that of
/// the nearest edge. `obstacle` is left 0.
MNAV_CORE_API ObstaclePoint closest_boundary_point(Vec2 p, const Polygon& polygon);

/// Signed clearance between the disc (c, r) and the polygon region: the
/// distance from the disc's rim to the polygon, < 0 when they overlap.
MNAV_CORE_API double disc_signed_distance(Vec2 c, double r, const Polygon& polygon);

/// True when the closed disc (c, r) meets the closed polygon region.
MNAV_CORE_API bool disc_meets_polygon(Vec2 c, double r, const Polygon& polygon);

/// Signed area, > 0 for counter-clockwise.
MNAV_CORE_API double signed_area(const Polygon& polygon);

}  // namespace mnav
