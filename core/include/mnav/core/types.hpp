// Plain value types shared by every mnav module. No third-party types appear
// here, so embedding the core costs no FCL, CGAL or libtorch compilation.
#pragma once

#include <cmath>
#include <cstdint>

#include "mnav/core/export.hpp"

namespace mnav {

/// Index of an agent in its Scene, 0 .. num_agents()-1.
using AgentId = std::uint32_t;

/// A point or vector in the plane, metres (or m/s for velocities).
struct Vec2 {
  double x = 0.0;
  double y = 0.0;

  constexpr Vec2() = default;
  constexpr Vec2(double x_, double y_) : x(x_), y(y_) {}

  constexpr Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  constexpr Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  constexpr Vec2 operator-() const { return {-x, -y}; }
  constexpr Vec2 operator*(double s) const { return {x * s, y * s}; }
  constexpr Vec2 operator/(double s) const { return {x / s, y / s}; }
  constexpr Vec2& operator+=(Vec2 o) { x += o.x; y += o.y; return *this; }
  constexpr Vec2& operator-=(Vec2 o) { x -= o.x; y -= o.y; return *this; }
  constexpr bool operator==(const Vec2&) const = default;
};

constexpr Vec2 operator*(double s, Vec2 v) { return {s * v.x, s * v.y}; }
constexpr double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
/// z-component of the 3-D cross product; > 0 when b is counter-clockwise of a.
constexpr double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
constexpr double norm2(Vec2 a) { return dot(a, a); }
inline double norm(Vec2 a) { return std::sqrt(norm2(a)); }

/// Wraps an angle to (-pi, pi].
inline double wrap_angle(double a) {
  constexpr double kPi = 3.14159265358979323846;
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

/// The point of the segment [a, b] nearest to p.
inline Vec2 closest_point_segment(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double l2 = norm2(ab);
  double t = l2 > 0.0 ? dot(p - a, ab) / l2 : 0.0;
  t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
  return a + ab * t;
}

/// Squared distance from point p to the segment [a, b].
inline double dist2_point_segment(Vec2 p, Vec2 a, Vec2 b) { return norm2(p - closest_point_segment(p, a, b)); }

/// Kinematic model of an agent.
enum class Kinematics : std::uint8_t {
  Differential,  ///< action (v, w): v in [0, v_max] m/s, w in [-w_max, w_max] rad/s
  Holonomic,     ///< action (vx, vy): |u| <= v_max m/s, world frame
};

/// Per-agent termination state (DESIGN.md, Core model).
enum class AgentStatus : std::uint8_t {
  Active,    ///< still moving toward its goal
  Arrived,   ///< within goal_tolerance of its goal; stopped, stays as an obstacle
  Collided,  ///< overlapped another disc or an obstacle; stopped, stays
  Stuck,     ///< time limit passed before it arrived or collided
  Removed,   ///< taken out of the scene by an embedder: invisible, never collides, not in the metrics
};

MNAV_CORE_API const char* to_string(AgentStatus s);
MNAV_CORE_API const char* to_string(Kinematics k);

/// One agent's command for one step. Differential agents read (v, w) as
/// forward speed (m/s) and turn rate (rad/s); holonomic agents read it as the
/// world-frame velocity (vx, vy). Out-of-range commands are clipped by the
/// integrator, never trusted.
struct Action {
  double a = 0.0;  ///< v (differential) or vx (holonomic)
  double b = 0.0;  ///< w (differential) or vy (holonomic)

  static constexpr Action unicycle(double v, double w) { return {v, w}; }
  static constexpr Action velocity(Vec2 u) { return {u.x, u.y}; }
};

}  // namespace mnav
