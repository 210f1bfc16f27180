#include "assist.hpp"

#include <algorithm>
#include <cmath>

#include "mnav/core/geometry.hpp"

namespace mnav::policies {

namespace {
constexpr double kGuardMargin = 0.01;  // m
}  // namespace

LaserGuard::LaserGuard(const sensors::LaserConfig& cfg) : range_(cfg.range) {
  const sensors::Laser2D laser(cfg);
  for (std::uint32_t k = 0; k < cfg.beams; ++k) {
    angle_.push_back(laser.beam_angle(k));
    cos_.push_back(std::cos(laser.beam_angle(k)));
    sin_.push_back(std::sin(laser.beam_angle(k)));
  }
}

double LaserGuard::scale(std::span<const float> frame, double radius, double v, double w, double dt,
                         double fraction) const {
  if (!(v > 0.0) || fraction <= 0.0) return 1.0;
  // Displacement of the whole step in the robot frame (exact arc), scaled by s.
  double dx, dy;
  if (std::abs(w) < 1e-9) {
    dx = v * dt;
    dy = 0.0;
  } else {
    dx = v / w * std::sin(w * dt);
    dy = v / w * (1.0 - std::cos(w * dt));
  }
  const double dd = dx * dx + dy * dy;
  double s = 1.0;
  for (std::size_t k = 0; k < frame.size() && k < cos_.size(); ++k) {
    if (frame[k] >= 1.0f) continue;  // nothing within range
    const double r = frame[k] * range_;
    const double qx = r * cos_[k], qy = r * sin_[k];
    const double qd = qx * dx + qy * dy;
    if (qd <= 0.0) continue;  // the step moves away from this point
    // Smallest t > 0 with |q - t d| = R, the distance allowed at the end.
    // Half (fraction) of the gap may be closed, down to kGuardMargin; below
    // that the gap may not shrink at all.
    const double R = std::min(r, radius + std::max(kGuardMargin, (1.0 - fraction) * (r - radius)));
    const double c = r * r - R * R;
    if (c <= 0.0) return 0.0;  // already at (or within) the allowed distance
    const double disc = qd * qd - dd * c;
    if (disc < 0.0) continue;  // the chord passes farther than R
    const double t = c / (qd + std::sqrt(disc));  // = (qd - sqrt(disc)) / dd, stably
    s = std::min(s, t);
  }
  return std::max(0.0, s);
}

double approach_speed(double dist, double bearing, double within, double max_speed, double max_angular) {
  if (!(dist < within)) return max_speed;
  const double b = std::fabs(bearing), sb = b >= M_PI / 2 ? 1.0 : std::sin(b);
  // v sin|b| = max_angular dist / 2 on the arc through the goal.
  return sb * max_speed <= max_angular * dist / 2.0 ? max_speed : max_angular * dist / (2.0 * sb);
}

double LaserGuard::free_travel(std::span<const float> frame, double radius, std::size_t k) const {
  // The guard's terms: the disc keeps kGuardMargin from every point, and a
  // point already nearer than that may not be approached at all.
  const double ux = cos_[k], uy = sin_[k], R = radius + kGuardMargin;
  double best = range_;
  for (std::size_t j = 0; j < frame.size() && j < cos_.size(); ++j) {
    if (frame[j] >= 1.0f) continue;  // nothing within range
    const double r = frame[j] * range_;
    const double qx = r * cos_[j], qy = r * sin_[j];
    const double along = qx * ux + qy * uy;
    if (along <= 0.0) continue;  // behind the start: driving away from it
    if (r < R) return 0.0;       // within the guard's floor and approached
    const double across = qx * uy - qy * ux;
    if (std::abs(across) >= R) continue;  // the disc passes it
    best = std::min(best, along - std::sqrt(R * R - across * across));
  }
  return std::max(0.0, best);
}

double LaserGuard::open_direction(std::span<const float> frame, double radius, double open) const {
  const std::size_t n = std::min(frame.size(), cos_.size());
  if (n == 0) return 0.0;
  double best = -1.0, best_angle = 0.0;
  std::size_t best_off = n;  // |2k - (n - 1)|: twice the beam's index distance from the centre
  for (std::size_t k = 0; k < n; ++k) {
    const double room = free_travel(frame, radius, k);
    // Ties go to the beam nearest the heading by index, then to the left
    // one (the later k): exact, whatever the rounding of the angles.
    const std::size_t off = 2 * k > n - 1 ? 2 * k - (n - 1) : (n - 1) - 2 * k;
    if (room > best || (room == best && off <= best_off)) {
      best = room;
      best_angle = angle_[k];
      best_off = off;
    }
  }
  if (best >= open) return best_angle;
  double left = 0.0, right = 0.0;
  for (std::size_t k = 0; k < n; ++k) (angle_[k] > 0.0 ? left : right) += frame[k];
  return left >= right ? M_PI : -M_PI;
}

AssistConfig AssistConfig::from_params(const Params& p) {
  AssistConfig c;
  if (p.get_string("assist") == "none") return c;  // the network alone
  c.guard = p.get_double("guard");
  c.recovery_after = p.get_double("recovery_after");
  c.recovery_time = p.get_double("recovery_time");
  c.goal_approach = p.get_double("goal_approach");
  c.guide = p.get_string("guide");
  c.guide_clearance = p.get_double("guide_clearance");
  c.guide_lane = p.get_double("guide_lane");
  c.guide_ahead = p.get_double("guide_ahead");
  return c;
}

void AssistConfig::apply_guide(ObsSpec& o) const {
  if (guide == "model") return;
  o.guide = guide == "roadmap";
  o.guide_clearance = guide_clearance;
  o.guide_lane = guide_lane;
  o.guide_ahead = guide_ahead;
}

namespace {
constexpr double kMoving = 0.05;  // below this fraction of max_speed a robot is "held"
constexpr double kOpen = 0.6;     // m: less room than this in front: turn round
}  // namespace

Assist::Assist(const AssistConfig& c, const sensors::LaserConfig& laser) : c_(c), guard_(laser) {}

void Assist::forget(AgentId i) {
  if (rec_.size() <= i) rec_.resize(i + 1);
  rec_[i] = {};
}

Action Assist::apply(const Scene& s, AgentId i, std::span<const float> frame, Action a) {
  const AgentParams& p = s.params(i);
  if (c_.goal_approach > 0.0) {
    const Vec2 g = s.goal(i) - s.position(i);
    a.a = std::min(a.a, approach_speed(norm(g), wrap_angle(std::atan2(g.y, g.x) - s.theta()[i]), c_.goal_approach,
                                       p.max_speed, p.max_angular));
  }
  if (c_.guard <= 0.0) return a;
  if (rec_.size() <= i) rec_.resize(i + 1);
  const bool recovery = c_.recovery_after > 0.0;
  if (recovery) recover(s, i, frame, a);
  a.a *= guard_.scale(frame, p.radius, a.a, a.b, s.config().dt, c_.guard);
  if (recovery) rec_[i].blocked_steps = a.a < kMoving * p.max_speed ? rec_[i].blocked_steps + 1 : 0;
  return a;
}

void Assist::recover(const Scene& s, AgentId i, std::span<const float> frame, Action& a) {
  Recovery& r = rec_[i];
  const double dt = s.config().dt, th = s.theta()[i];
  const AgentParams& p = s.params(i);
  if (r.left == 0 && r.blocked_steps * dt >= c_.recovery_after) {
    const double turn = guard_.open_direction(frame, p.radius, kOpen);
    r.heading = th + turn;
    r.sign = turn >= 0.0 ? 1.0 : -1.0;
    r.left = static_cast<int>(std::lround(c_.recovery_time / dt));
    r.blocked_steps = 0;
  }
  if (r.left == 0) return;
  --r.left;
  double err = wrap_angle(r.heading - th);
  if (std::fabs(err) > 3.0) err = r.sign * std::fabs(err);  // a half turn: keep the chosen way
  const double w = std::clamp(err / dt, -p.max_angular, p.max_angular);
  a = Action::unicycle(p.max_speed * std::max(0.0, std::cos(err)), w);
}

std::vector<ParamSpec> assist_params(const std::string& guide) {
  return {ParamSpec::text("assist", "on", {"on", "none"},
                          "the run-time additions below (guard, recovery, goal approach, guide), ours and not the "
                          "papers': on, as their parameters say; none: all off, the network alone"),
          ParamSpec::real("guard", 0.25, 0.0, 1.0, "",
                          "laser guard (our addition): scale the forward speed so that a step closes at most this "
                          "fraction of the gap to anything the newest scan sees (< 0.5: two guarded robots never "
                          "touch; the shipped models are trained with 0.25); 0: off"),
          ParamSpec::real("recovery_after", 1.0, 0.0, 60.0, "s",
                          "with the guard (our addition): a robot slower than 5 % of its top speed this long turns "
                          "toward the most open direction of its scan and drives there for recovery_time; 0: off"),
          ParamSpec::real("recovery_time", 1.5, 0.1, 60.0, "s", "how long a recovery lasts"),
          ParamSpec::real("goal_approach", 0.5, 0.0, 10.0, "m",
                          "our addition: nearer its goal than this, a robot drives no faster than lets it reach the "
                          "goal on an arc at its full turn rate (no circling round the goal); 0: off"),
          ParamSpec::text("guide", guide, {"model", "none", "roadmap"},
                          "global guide (our addition): the goal input is the shortest path around the static "
                          "obstacles (its length, its first waypoint's bearing) instead of the straight line; "
                          "model: as the weights were trained (their sidecar's guide, clearance and lane)"),
          ParamSpec::real("guide_clearance", 0.2, 0.0, 10.0, "m",
                          "with guide=roadmap: paths keep the group's largest radius plus this from obstacles"),
          ParamSpec::real("guide_lane", 0.8, 0.0, 10.0, "m",
                          "with guide=roadmap: passages narrower than this are one-way; a robot is routed round an "
                          "oncoming robot that stands in one ahead of it (0: off)"),
          ParamSpec::real("guide_ahead", 0.2, 0.0, 10.0, "m",
                          "with guide=roadmap: when the path's first waypoint is nearer than this, aim where the path "
                          "on from it is this far away (no circling round a corner's node; <= guide_clearance keeps "
                          "the line to it a radius from walls); 0: the waypoint")};
}

}  // namespace mnav::policies
