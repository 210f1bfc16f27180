// Scenario warnings (check.hpp): reachability by the roadmap, shared goals,
// narrow passages.
#include "mnav/core/check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>

#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"
#include "mnav/core/roadmap.hpp"

namespace mnav {

namespace {

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

std::string point(Vec2 p) {
  char b[80];
  std::snprintf(b, sizeof b, "(%.3g, %.3g)", p.x, p.y);
  return b;
}

// Roadmaps by robot radius, built on first use; the paths keep the radius
// (and a hair more: a touch is a collision) from every obstacle.
struct Roadmaps {
  const std::vector<Polygon>& obstacles;
  std::map<double, std::unique_ptr<Roadmap>> by_radius;
  std::string failed;  // why a roadmap could not be built
  Roadmap* get(double r) {
    auto it = by_radius.find(r);
    if (it != by_radius.end()) return it->second.get();
    auto rm = std::make_unique<Roadmap>();
    try {
      rm->build(obstacles, r * (1.0 + 1e-9) + 1e-9);
    } catch (const Error& e) {
      failed = e.message();
      rm.reset();
    }
    return (by_radius[r] = std::move(rm)).get();
  }
};

// Smallest distance between the boundaries of two polygons, and the
// midpoint of the closest pair (0 when they touch, overlap or one holds
// the other).
double polygon_gap(const Polygon& a, const Polygon& b, Vec2& mid) {
  // One inside the other: a single solid, no passage between them.
  if (point_in_polygon(a[0], b) || point_in_polygon(b[0], a)) return 0.0;
  double best = INFINITY;
  auto consider = [&](Vec2 p, Vec2 q0, Vec2 q1) {
    const Vec2 c = closest_point_segment(p, q0, q1);
    const double d2 = norm2(p - c);
    if (d2 < best) {
      best = d2;
      mid = (p + c) * 0.5;
    }
  };
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) {
      const Vec2 a0 = a[i], a1 = a[(i + 1) % a.size()], b0 = b[j], b1 = b[(j + 1) % b.size()];
      // Crossing edges: the polygons meet.
      const double d1 = cross(a1 - a0, b0 - a0), d2 = cross(a1 - a0, b1 - a0);
      const double d3 = cross(b1 - b0, a0 - b0), d4 = cross(b1 - b0, a1 - b0);
      if (((d1 < 0) != (d2 < 0)) && ((d3 < 0) != (d4 < 0))) return 0.0;
      consider(a0, b0, b1);
      consider(b0, a0, a1);
    }
  return std::sqrt(best);
}

}  // namespace

std::vector<ScenarioWarning> check_scenario(const Scenario& s) {
  std::vector<ScenarioWarning> out;
  const std::size_t n = s.agents.size();
  Roadmaps maps{s.obstacles, {}, {}};
  bool reported_failure = false;
  for (std::size_t i = 0; i < n; ++i) {
    const AgentSpec& a = s.agents[i];
    const std::string field = "agents[" + std::to_string(i) + "].goal";
    Roadmap* rm = maps.get(a.params.radius);
    if (!rm) {
      if (!reported_failure)
        out.push_back({ScenarioWarning::Kind::NotChecked, "obstacles", "paths not checked: " + maps.failed, a.start});
      reported_failure = true;
      continue;
    }
    if (rm->route(rm->field_for(a.goal), a.start, a.params.radius).empty())
      out.push_back({ScenarioWarning::Kind::UnreachableGoal, field,
                     "no path from the start " + point(a.start) + " to the goal " + point(a.goal) +
                         " keeps the robot's radius " + fmt(a.params.radius) + " m from the obstacles",
                     a.goal});
  }
  // Goals whose discs overlap: sorted by x, each against those within reach.
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return s.agents[x].goal.x < s.agents[y].goal.x || (s.agents[x].goal.x == s.agents[y].goal.x && x < y);
  });
  double rmax = 0.0;
  for (const auto& a : s.agents) rmax = std::max(rmax, a.params.radius);
  std::vector<std::pair<std::size_t, std::size_t>> close;
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t q = k + 1; q < n; ++q) {
      const AgentSpec &a = s.agents[order[k]], &b = s.agents[order[q]];
      if (b.goal.x - a.goal.x >= 2.0 * rmax) break;
      const double r = a.params.radius + b.params.radius;
      if (norm2(a.goal - b.goal) < r * r) close.emplace_back(std::min(order[k], order[q]), std::max(order[k], order[q]));
    }
  std::sort(close.begin(), close.end());
  for (const auto& [i, j] : close) {
    const double d = norm(s.agents[i].goal - s.agents[j].goal);
    out.push_back({ScenarioWarning::Kind::SharedGoal, "agents[" + std::to_string(j) + "].goal",
                   (d == 0.0 ? "the same goal as agents[" + std::to_string(i) + "]"
                             : "goal " + fmt(d) + " m from agents[" + std::to_string(i) + "]'s, less than their radii (" +
                                   fmt(s.agents[i].params.radius + s.agents[j].params.radius) + " m)") +
                       ": both cannot arrive and stay",
                   s.agents[j].goal});
  }
  // Passages: two obstacles apart by less than the largest robot's diameter.
  if (n > 0 && s.obstacles.size() <= 2000)
    for (std::size_t i = 0; i < s.obstacles.size(); ++i)
      for (std::size_t j = i + 1; j < s.obstacles.size(); ++j) {
        Vec2 mid{};
        const double g = polygon_gap(s.obstacles[i], s.obstacles[j], mid);
        if (g > 0.0 && g < 2.0 * rmax)
          out.push_back({ScenarioWarning::Kind::NarrowPassage, "obstacles[" + std::to_string(j) + "]",
                         "a gap of " + fmt(g) + " m to obstacles[" + std::to_string(i) + "] at " + point(mid) +
                             ", narrower than a robot (" + fmt(2.0 * rmax) + " m)",
                         mid});
      }
  return out;
}

std::vector<std::vector<Vec2>> shortest_paths(const Scenario& s) {
  Roadmaps maps{s.obstacles, {}, {}};
  std::vector<std::vector<Vec2>> out;
  for (const AgentSpec& a : s.agents) {
    Roadmap* rm = maps.get(a.params.radius);
    std::vector<Vec2> r = rm ? rm->route(rm->field_for(a.goal), a.start, a.params.radius) : std::vector<Vec2>{};
    if (r.empty()) r = {a.start, a.goal};
    out.push_back(std::move(r));
  }
  return out;
}

struct GoalCheck::Impl {
  std::vector<Polygon> obstacles;  // the scene's, when the roadmaps were built
  std::unique_ptr<Roadmaps> maps;
};

GoalCheck::GoalCheck() : impl_(std::make_unique<Impl>()) {}
GoalCheck::~GoalCheck() = default;
GoalCheck::GoalCheck(GoalCheck&&) noexcept = default;
GoalCheck& GoalCheck::operator=(GoalCheck&&) noexcept = default;

std::vector<std::string> GoalCheck::warnings(const Scene& scene, AgentId i) {
  std::vector<std::string> out;
  const Vec2 g = scene.goal(i), p = scene.position(i);
  const double r = scene.radius(i);
  const std::string who = "agent " + std::to_string(i);
  if (!impl_->maps || impl_->obstacles != scene.obstacles()) {
    impl_->obstacles = scene.obstacles();
    impl_->maps = std::make_unique<Roadmaps>(Roadmaps{impl_->obstacles, {}, {}});
  }
  if (Roadmap* rm = impl_->maps->get(r); rm && rm->route(rm->field_for(g), p, r).empty())
    out.push_back(who + ": no path from " + point(p) + " to its goal " + point(g) + " keeps its radius " + fmt(r) +
                  " m from the obstacles");
  for (AgentId j = 0; j < scene.num_agents(); ++j) {
    if (j == i || !scene.present(j)) continue;
    const double rr = r + scene.radius(j), d2 = norm2(scene.goal(j) - g);
    if (d2 < rr * rr) {
      out.push_back(who + ": its goal " + point(g) +
                    (d2 == 0.0 ? " is agent " + std::to_string(j) + "'s too"
                               : " is " + fmt(std::sqrt(d2)) + " m from agent " + std::to_string(j) + "'s") +
                    ": both cannot arrive and stay");
      break;
    }
  }
  return out;
}

}  // namespace mnav
