// Scene's public spatial queries: neighbours, obstacles and rays, by direct
// evaluation.
#include <algorithm>
#include <cmath>
#include <tuple>

#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"
#include "mnav/core/scene.hpp"

namespace mnav {

namespace {

// Distance along the unit ray (o, u) to segment [a, b], or +inf.
double ray_segment(Vec2 o, Vec2 u, Vec2 a, Vec2 b) {
  const Vec2 e = b - a, ao = a - o;
  const double den = cross(u, e);
  if (den == 0.0) {
    // Parallel: a hit only when collinear, at the nearer endpoint ahead.
    if (cross(ao, u) != 0.0) return INFINITY;
    const double ta = dot(ao, u), tb = dot(b - o, u);
    if (ta < 0.0 && tb < 0.0) return INFINITY;
    return (ta < 0.0 || tb < 0.0) ? 0.0 : std::min(ta, tb);
  }
  const double t = cross(ao, e) / den, s = cross(ao, u) / den;
  return t >= 0.0 && s >= 0.0 && s <= 1.0 ? t : INFINITY;
}

}  // namespace

std::vector<AgentId> Scene::agents_within(Vec2 p, double radius, std::optional<AgentId> exclude) const {
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !(radius >= 0.0))
    throw Error("", "agents_within", "needs a finite point and a radius >= 0");
  std::vector<std::pair<double, AgentId>> found;
  const double r2 = radius * radius;
  for (AgentId j = 0; j < num_agents(); ++j) {
    if ((exclude && *exclude == j) || !present(j)) continue;
    const double dx = px_[j] - p.x, dy = py_[j] - p.y, d2 = dx * dx + dy * dy;
    if (d2 <= r2) found.emplace_back(d2, j);
  }
  std::sort(found.begin(), found.end());
  std::vector<AgentId> out;
  out.reserve(found.size());
  for (const auto& f : found) out.push_back(f.second);
  return out;
}

std::vector<AgentId> Scene::nearest_agents(Vec2 p, std::size_t k, std::optional<AgentId> exclude) const {
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) throw Error("", "nearest_agents", "needs a finite point");
  std::vector<std::pair<double, AgentId>> all;
  all.reserve(num_agents());
  for (AgentId j = 0; j < num_agents(); ++j) {
    if ((exclude && *exclude == j) || !present(j)) continue;
    const double dx = px_[j] - p.x, dy = py_[j] - p.y;
    all.emplace_back(dx * dx + dy * dy, j);
  }
  k = std::min(k, all.size());
  std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(k), all.end());
  std::vector<AgentId> out;
  out.reserve(k);
  for (std::size_t q = 0; q < k; ++q) out.push_back(all[q].second);
  return out;
}

std::optional<ObstaclePoint> Scene::closest_obstacle(Vec2 p, double max_range) const {
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !(max_range >= 0.0))
    throw Error("", "closest_obstacle", "needs a finite point and a range >= 0");
  std::optional<ObstaclePoint> best;
  for (std::uint32_t k = 0; k < obstacles_.size(); ++k) {
    ObstaclePoint c = closest_boundary_point(p, obstacles_[k]);
    c.obstacle = k;
    if (c.distance <= max_range && (!best || c.distance < best->distance)) best = c;
  }
  return best;
}

double Scene::obstacle_clearance(Vec2 c, double r) const {
  if (!(r >= 0.0)) throw Error("", "obstacle_clearance", "needs a radius >= 0");
  const auto o = closest_obstacle(c);
  return o ? o->distance - r : INFINITY;
}

Scene::RayHit Scene::ray_cast(Vec2 origin, Vec2 dir, double max_range, std::optional<AgentId> exclude) const {
  const double len = std::hypot(dir.x, dir.y);
  if (!std::isfinite(origin.x) || !std::isfinite(origin.y) || !(len > 0.0) || !std::isfinite(len) ||
      !(max_range >= 0.0))
    throw Error("", "ray_cast", "needs a finite origin, a finite non-zero direction and a range >= 0");
  const Vec2 u{dir.x / len, dir.y / len};
  RayHit hit;
  hit.distance = max_range;
  // Nearer wins; at equal distance agents before obstacles, then the lower index.
  auto consider = [&](double t, RayHit::Kind kind, std::uint32_t index) {
    if (t > max_range) return;
    if (hit.kind == RayHit::Kind::None || std::tie(t, kind, index) < std::tie(hit.distance, hit.kind, hit.index))
      hit = {kind, index, t};
  };
  for (AgentId j = 0; j < num_agents(); ++j) {
    if ((exclude && *exclude == j) || !present(j)) continue;
    const Vec2 oc{px_[j] - origin.x, py_[j] - origin.y};
    const double r = params_[j].radius, c2 = dot(oc, oc);
    if (c2 <= r * r) {
      consider(0.0, RayHit::Kind::Agent, j);
      continue;
    }
    const double along = dot(oc, u), across = cross(u, oc);
    if (along <= 0.0 || std::abs(across) > r) continue;
    consider(along - std::sqrt(r * r - across * across), RayHit::Kind::Agent, j);
  }
  for (std::uint32_t k = 0; k < obstacles_.size(); ++k) {
    const Polygon& poly = obstacles_[k];
    if (point_in_polygon(origin, poly)) {
      consider(0.0, RayHit::Kind::Obstacle, k);
      continue;
    }
    double t = INFINITY;
    for (std::size_t e = 0; e < poly.size(); ++e) t = std::min(t, ray_segment(origin, u, poly[e], poly[(e + 1) % poly.size()]));
    if (std::isfinite(t)) consider(t, RayHit::Kind::Obstacle, k);
  }
  return hit;
}

}  // namespace mnav
