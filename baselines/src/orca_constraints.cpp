// ORCA half-planes for neighbouring discs and for polygon obstacle edges
// (van den Berg et al. 2011, sections 4 and 5.3 "static obstacles").
#include <cmath>
#include <limits>

#include "mnav/baselines/orca_geometry.hpp"

namespace mnav::baselines {

namespace {

constexpr double kEps = 1e-9;

Vec2 unit(Vec2 v) { return v / norm(v); }

// Unit directions of the two tangents from the origin to the disc
// D(c, r), |c| > r. "Left" is the tangent counter-clockwise of c.
// A tangent makes the angle asin(r/|c|) with c; with leg = sqrt(|c|^2 - r^2)
// its direction is rot(+-alpha) c / |c| where cos = leg/|c|, sin = r/|c|.
Vec2 left_tangent(Vec2 c, double r, double c2) {
  const double leg = std::sqrt(std::max(0.0, c2 - r * r));
  return Vec2{c.x * leg - c.y * r, c.x * r + c.y * leg} / c2;
}
Vec2 right_tangent(Vec2 c, double r, double c2) {
  const double leg = std::sqrt(std::max(0.0, c2 - r * r));
  return Vec2{c.x * leg + c.y * r, -c.x * r + c.y * leg} / c2;
}

}  // namespace

OrcaLine agent_half_plane(Vec2 pos_a, Vec2 vel_a, Vec2 pos_b, Vec2 vel_b, double radius, double tau,
                          double dt, double share) {
  const Vec2 rel_pos = pos_b - pos_a;
  const Vec2 rel_vel = vel_a - vel_b;
  const double dist2 = norm2(rel_pos);
  const double r2 = radius * radius;

  OrcaLine line;
  Vec2 u;  // smallest change of rel_vel that leaves the velocity obstacle
  if (dist2 > r2) {
    // w: from the centre of the cut-off disc to the relative velocity.
    const Vec2 w = rel_vel - rel_pos / tau;
    const double w2 = norm2(w);
    const double wp = dot(w, rel_pos);
    // The closest boundary point is on the cut-off arc when w points back
    // toward the origin within the cone's half-angle: the angle between w
    // and -rel_pos is below the one between a tangent and -rel_pos, i.e.
    // cos^2 > 1 - r^2/|p|^2 <=> wp^2 > r^2 |w|^2 (with wp < 0).
    if (wp < 0.0 && wp * wp > r2 * w2) {
      const double wl = std::sqrt(w2);
      const Vec2 n = w / wl;  // outward normal of the cut-off arc
      line.direction = Vec2{n.y, -n.x};
      u = n * (radius / tau - wl);
    } else {
      // Closest boundary point on a leg: which one depends on the side of
      // rel_pos that w lies on.
      if (cross(rel_pos, w) > 0.0) {
        line.direction = left_tangent(rel_pos, radius, dist2);
      } else {
        line.direction = -right_tangent(rel_pos, radius, dist2);
      }
      // Project rel_vel on the leg (the leg passes through the origin).
      u = line.direction * dot(rel_vel, line.direction) - rel_vel;
    }
  } else {
    // Already overlapping: leave the VO with horizon dt, i.e. separate
    // within the next step.
    const Vec2 w = rel_vel - rel_pos / dt;
    const double wl = norm(w);
    const Vec2 n = wl > 0.0 ? w / wl : Vec2{-rel_pos.x, -rel_pos.y} / std::sqrt(std::max(dist2, 1e-300));
    line.direction = Vec2{n.y, -n.x};
    u = n * (radius / dt - wl);
  }
  line.point = vel_a + u * share;
  return line;
}

std::vector<ObstacleVertex> obstacle_vertices(const std::vector<Polygon>& polygons) {
  std::vector<ObstacleVertex> out;
  for (const Polygon& poly : polygons) {
    const auto base = static_cast<std::uint32_t>(out.size());
    const auto n = static_cast<std::uint32_t>(poly.size());
    for (std::uint32_t k = 0; k < n; ++k) {
      ObstacleVertex v;
      v.point = poly[k];
      v.next = base + (k + 1) % n;
      v.prev = base + (k + n - 1) % n;
      const Vec2 nxt = poly[(k + 1) % n];
      const Vec2 prv = poly[(k + n - 1) % n];
      v.unit_dir = unit(nxt - v.point);
      // CCW polygon: convex when the turn prev -> this -> next is to the left.
      v.convex = n <= 2 || cross(v.point - prv, nxt - v.point) >= 0.0;
      out.push_back(v);
    }
  }
  return out;
}

void add_obstacle_half_planes(std::span<const ObstacleVertex> verts, std::span<const std::uint32_t> edges,
                              Vec2 pos, Vec2 vel, double radius, double tau_obst,
                              std::vector<OrcaLine>& lines) {
  const double inv_tau = 1.0 / tau_obst;
  const double r2 = radius * radius;
  const std::size_t first = lines.size();

  for (const std::uint32_t e : edges) {
    const ObstacleVertex* v1 = &verts[e];
    const ObstacleVertex* v2 = &verts[v1->next];
    const Vec2 rel1 = v1->point - pos;
    const Vec2 rel2 = v2->point - pos;

    // Already covered: the cut-off images of both end points lie beyond an
    // earlier line by at least the cut-off radius, so this edge's whole
    // velocity obstacle is excluded already.
    bool covered = false;
    for (std::size_t k = first; k < lines.size() && !covered; ++k) {
      const OrcaLine& L = lines[k];
      covered = -slack(L, rel1 * inv_tau) - inv_tau * radius >= -kEps &&
                -slack(L, rel2 * inv_tau) - inv_tau * radius >= -kEps;
    }
    if (covered) continue;

    const double d1 = norm2(rel1);
    const double d2 = norm2(rel2);
    const Vec2 edge = v2->point - v1->point;
    // Parameter of the closest point of the edge's line to the agent.
    const double s = dot(-rel1, edge) / norm2(edge);
    const double dline = norm2(-rel1 - edge * s);

    // ---- collision in progress: leave the obstacle at once ---------------
    if (s < 0.0 && d1 <= r2) {
      // Touching the first vertex; a non-convex one is handled by the edges
      // around it.
      if (v1->convex) lines.push_back({{0.0, 0.0}, unit(Vec2{-rel1.y, rel1.x})});
      continue;
    }
    if (s > 1.0 && d2 <= r2) {
      // Touching the second vertex; skipped when the next edge will handle
      // it (the agent is on the free side of that edge).
      if (v2->convex && cross(rel2, v2->unit_dir) >= 0.0)
        lines.push_back({{0.0, 0.0}, unit(Vec2{-rel2.y, rel2.x})});
      continue;
    }
    if (s >= 0.0 && s <= 1.0 && dline <= r2) {
      // Touching the edge itself: do not move toward it.
      lines.push_back({{0.0, 0.0}, -v1->unit_dir});
      continue;
    }

    // ---- no collision: the legs of the edge's velocity obstacle ----------
    Vec2 left_leg, right_leg;
    if (s < 0.0 && dline <= r2) {
      // Seen end-on from beyond the first vertex: the vertex alone shapes
      // the obstacle (a disc VO).
      if (!v1->convex) continue;
      v2 = v1;
      left_leg = left_tangent(rel1, radius, d1);
      right_leg = right_tangent(rel1, radius, d1);
    } else if (s > 1.0 && dline <= r2) {
      // Seen end-on from beyond the second vertex.
      if (!v2->convex) continue;
      v1 = v2;
      left_leg = left_tangent(rel2, radius, d2);
      right_leg = right_tangent(rel2, radius, d2);
    } else {
      // Usual case. At a non-convex vertex the leg continues the edge, as
      // the neighbouring edge's obstacle covers the rest.
      left_leg = v1->convex ? left_tangent(rel1, radius, d1) : -v1->unit_dir;
      right_leg = v2->convex ? right_tangent(rel2, radius, d2) : v1->unit_dir;
    }

    // A leg that points into the neighbouring edge is replaced by that
    // edge's direction ("foreign" leg): the neighbour's constraint owns it.
    const ObstacleVertex& left_nb = verts[v1->prev];
    bool left_foreign = false, right_foreign = false;
    if (v1->convex && cross(left_leg, -left_nb.unit_dir) >= 0.0) {
      left_leg = -left_nb.unit_dir;
      left_foreign = true;
    }
    if (v2->convex && cross(right_leg, v2->unit_dir) <= 0.0) {
      right_leg = v2->unit_dir;
      right_foreign = true;
    }

    // Cut-off segment between the scaled vertices.
    const Vec2 left_c = rel1 * inv_tau;
    const Vec2 right_c = (v2->point - pos) * inv_tau;
    const Vec2 cut = right_c - left_c;
    const bool same = v1 == v2;
    const double t = same ? 0.5 : dot(vel - left_c, cut) / norm2(cut);
    const double t_left = dot(vel - left_c, left_leg);
    const double t_right = dot(vel - right_c, right_leg);

    // Closest boundary point on a cut-off circle (the end caps).
    if ((t < 0.0 && t_left < 0.0) || (same && t_left < 0.0 && t_right < 0.0)) {
      const Vec2 n = unit(vel - left_c);
      lines.push_back({left_c + n * (radius * inv_tau), Vec2{n.y, -n.x}});
      continue;
    }
    if (t > 1.0 && t_right < 0.0) {
      const Vec2 n = unit(vel - right_c);
      lines.push_back({right_c + n * (radius * inv_tau), Vec2{n.y, -n.x}});
      continue;
    }

    // Otherwise the nearest of: the cut-off segment, the left leg, the right leg.
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const double dc = (t < 0.0 || t > 1.0 || same) ? kInf : norm2(vel - (left_c + cut * t));
    const double dl = t_left < 0.0 ? kInf : norm2(vel - (left_c + left_leg * t_left));
    const double dr = t_right < 0.0 ? kInf : norm2(vel - (right_c + right_leg * t_right));

    OrcaLine L;
    if (dc <= dl && dc <= dr) {
      L.direction = -v1->unit_dir;
      L.point = left_c + Vec2{-L.direction.y, L.direction.x} * (radius * inv_tau);
    } else if (dl <= dr) {
      if (left_foreign) continue;
      L.direction = left_leg;
      L.point = left_c + Vec2{-L.direction.y, L.direction.x} * (radius * inv_tau);
    } else {
      if (right_foreign) continue;
      L.direction = -right_leg;
      L.point = right_c + Vec2{-L.direction.y, L.direction.x} * (radius * inv_tau);
    }
    lines.push_back(L);
  }
}

}  // namespace mnav::baselines
