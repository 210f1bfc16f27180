// The run-time additions that wrap a learned network (ours, not the
// papers'; docs/learning.md "Tight spaces", "The network alone"): the laser
// guard, the recovery, the goal approach and the global guide. The network
// maps an observation to a command; this layer decides what the network is
// shown as its goal (the guide) and what becomes of its command (goal
// approach, recovery, guard). `assist=none` switches all four off: the
// network alone, as the papers evaluate it. No libtorch here.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "mnav/core/params.hpp"
#include "mnav/core/policy.hpp"
#include "mnav/core/scene.hpp"
#include "mnav/sensors/laser2d.hpp"
#include "observation.hpp"

namespace mnav::policies {

/// The learned policies' laser guard (our addition, not in the papers;
/// docs/learning.md "Guard"). The forward speed v of a command (v, w) is
/// scaled by the largest s in [0, 1] such that, along the step's arc
/// (approximated by its chord, which it leaves by at most v w dt^2 / 2),
/// the robot's surface comes at most `fraction` of the current gap closer to
/// any point its newest laser frame sees, and below 1 cm a gap may not
/// shrink at all. Two robots that see each other close at most 2 x fraction
/// of their gap per step together, so for fraction < 0.5 the gap never
/// reaches zero (with the 1 cm floor: it stays >= min((1 - 2f) g, 2 cm - g)
/// for a gap g >= 1 cm, and does not shrink below 1 cm). A differential robot only moves forward (v >= 0) and turns
/// by at most w_max dt per step, so with a 180 degree laser it never moves
/// toward what it cannot see. It uses only the robot's own observation.
class LaserGuard {
 public:
  explicit LaserGuard(const sensors::LaserConfig& cfg);
  /// `frame`: one frame of normalised ranges (range / max_range).
  double scale(std::span<const float> frame, double radius, double v, double w, double dt, double fraction) const;

  /// The recovery's turn (rad, relative to the heading, in [-pi, pi]): the
  /// beam direction along which the robot's disc (`radius`) can drive
  /// farthest before it comes within the guard's 1 cm of a point of the
  /// newest frame (the swept disc, exact against the scan's points; a
  /// direction that approaches a point already within 1 cm is worth 0, as
  /// the guard would not move there), capped at the laser's range; on ties
  /// the beam nearest the heading by index, then the left one. When even
  /// that is below `open` m, a half turn, toward the side whose beams see
  /// farther on average (behind is where the robot came from).
  double open_direction(std::span<const float> frame, double radius, double open) const;
  /// How far the disc can drive straight along beam k's direction (m).
  double free_travel(std::span<const float> frame, double radius, std::size_t k) const;

 private:
  std::vector<double> angle_;  // (beams) beam angles
  double range_;
  std::vector<double> cos_, sin_;  // (beams) beam directions in the robot frame
};

/// The learned policies' goal approach (our addition; docs/learning.md
/// "Goal approach"): the largest forward speed with which a robot whose goal
/// lies `dist` away at `bearing` (rad, from its heading) can still reach it
/// on an arc at its full turn rate, when dist < `within` (else max_speed).
/// The arc tangent to the heading through the goal has radius
/// dist / (2 sin|bearing|), so v <= max_angular dist / (2 sin|bearing|); a
/// faster robot has the goal inside its tightest turning circle and circles
/// round it. With the goal abeam or behind (|bearing| >= 90 degrees),
/// max_angular dist / 2: the robot turns toward the goal on a circle that
/// stays within dist of it. Capped at max_speed.
double approach_speed(double dist, double bearing, double within, double max_speed, double max_angular);

/// The additions' settings, from a learned plugin's parameters.
struct AssistConfig {
  double guard = 0.0;           ///< LaserGuard fraction; 0: off
  double recovery_after = 0.0;  ///< s held before a recovery (with the guard); 0: off
  double recovery_time = 1.5;   ///< s a recovery lasts
  double goal_approach = 0.0;   ///< m; 0: off
  std::string guide = "none";   ///< model (as the weights were trained), none, roadmap
  double guide_clearance = 0.2, guide_lane = 0.8, guide_ahead = 0.2;

  /// `assist=none` gives every addition off whatever the other parameters
  /// say; `assist=on` takes guard, recovery_after, recovery_time,
  /// goal_approach, guide and its three settings as given.
  static AssistConfig from_params(const Params& p);
  bool any() const { return guard > 0.0 || goal_approach > 0.0 || guide == "roadmap"; }
  /// The guide's settings applied to the observation the network reads
  /// (`model` leaves the weights' own).
  void apply_guide(ObsSpec& obs) const;
};

/// The command-side additions for one policy's agents: goal approach, then
/// the recovery, then the guard (which also guards the recovery's drive).
class Assist {
 public:
  Assist(const AssistConfig& c, const sensors::LaserConfig& laser);
  /// Whether apply() reads the newest laser frame.
  bool needs_frame() const { return c_.guard > 0.0; }
  void reset(std::size_t agents) { rec_.assign(agents, {}); }
  /// Agent i starts afresh (a live change): no recovery under way.
  void forget(AgentId i);
  /// Room for agents 0..n-1, so that apply() on different agents may run on
  /// different threads at once.
  void reserve(std::size_t n) {
    if (rec_.size() < n) rec_.resize(n);
  }
  /// The command agent i drives with, given the network's `a` and its
  /// newest laser frame (normalised ranges; empty without the guard).
  /// Touches agent i's state only (after reserve(i + 1), thread-safe across
  /// agents).
  Action apply(const Scene& s, AgentId i, std::span<const float> frame, Action a);

 private:
  // The recovery (with the guard): a robot that has driven slower than 5 %
  // of its top speed for recovery_after seconds (held by the guard, or
  // turning or waiting: a progress check, as navigation stacks have) turns
  // toward the most open direction of its newest scan and drives there
  // (guarded) for recovery_time seconds before the network drives again.
  // The count goes on during a recovery, so a robot still held at its end
  // starts the next at once.
  struct Recovery {
    int blocked_steps = 0;  // consecutive steps held by the guard
    int left = 0;           // recovery steps left
    double heading = 0.0;   // where to turn (world frame)
    double sign = 1.0;      // the way to turn a half turn
  };
  void recover(const Scene& s, AgentId i, std::span<const float> frame, Action& a);

  AssistConfig c_;
  LaserGuard guard_;
  std::vector<Recovery> rec_;
};

/// The parameters of the additions, for the learned plugins' declarations
/// (`guide`: that parameter's default).
std::vector<ParamSpec> assist_params(const std::string& guide);

}  // namespace mnav::policies
