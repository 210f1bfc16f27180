#pragma once

#include "mnav/baselines/export.hpp"
#include "mnav/core/params.hpp"
#include "mnav/core/policy.hpp"

namespace mnav::baselines {

/// Turn toward the goal and drive, ignoring everyone else. The reference
/// point for "no avoidance at all", and the template plugin's model.
///
/// Differential agents turn at up to w_max toward the goal bearing (exactly
/// onto it when that fits in one step) and drive at speed * v_max * cos(e)
/// while the heading error e is below 90 degrees; holonomic agents move
/// straight at speed * v_max. Both slow down so as not to overshoot the goal.
class MNAV_BASELINES_API StraightPolicy final : public Policy {
 public:
  explicit StraightPolicy(const Params& p);
  static std::vector<ParamSpec> params();

  void act(const StepContext& ctx, std::span<const AgentId> agents, std::span<Action> actions) override;

 private:
  double speed_;  // fraction of v_max
};

}  // namespace mnav::baselines
