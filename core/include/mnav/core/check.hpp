// What a valid scenario may still get wrong, found before it runs (`mnav
// check`): goals no path reaches, goals shared or too close to be held at
// once, and passages narrower than a robot. The file's errors (what
// parse_scenario refuses) come first and stop there; these are warnings.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "mnav/core/export.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/scene.hpp"
#include "mnav/core/types.hpp"

namespace mnav {

struct ScenarioWarning {
  enum class Kind : std::uint8_t {
    UnreachableGoal,  ///< no path keeps the robot's radius from every obstacle
    SharedGoal,       ///< two robots' goal discs overlap: both cannot arrive and stay
    NarrowPassage,    ///< two obstacles closer than the largest robot's diameter
    NotChecked,       ///< a check that could not run (e.g. too many obstacle vertices)
  } kind;
  std::string field;    ///< e.g. "agents[3].goal", "obstacles[1]"
  std::string message;  ///< one line
  Vec2 where{};         ///< a point to mark in a drawing
};

/// Every warning of `s`, agents in order, then the obstacles. O(agents
/// log agents) for shared goals, one roadmap per distinct radius for the
/// paths, O(edges^2) over obstacle pairs for passages.
MNAV_CORE_API std::vector<ScenarioWarning> check_scenario(const Scenario& s);

/// The goal warnings of check_scenario for one agent of a live scene: its
/// goal unreachable from where it is now, or overlapping the goal disc of
/// another agent present. What Simulation::set_goal and add_agent report
/// in Simulation::warnings(). Keeps one roadmap per robot radius, built on
/// first use (the obstacles do not change during a run).
class MNAV_CORE_API GoalCheck {
 public:
  GoalCheck();
  ~GoalCheck();
  GoalCheck(GoalCheck&&) noexcept;
  GoalCheck& operator=(GoalCheck&&) noexcept;
  /// One line each; empty when the goal draws no warning.
  std::vector<std::string> warnings(const Scene& scene, AgentId i);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Each robot's shortest path from start to goal keeping its radius from
/// the obstacles (the roadmap's), as points from start to goal; just the
/// two ends when no path was found.
MNAV_CORE_API std::vector<std::vector<Vec2>> shortest_paths(const Scenario& s);

}  // namespace mnav
