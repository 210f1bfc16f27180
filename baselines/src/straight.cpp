#include "mnav/baselines/straight.hpp"

#include <algorithm>
#include <cmath>

#include "mnav/core/parallel.hpp"

namespace mnav::baselines {

StraightPolicy::StraightPolicy(const Params& p) : speed_(p.get_double("speed")) {}

std::vector<ParamSpec> StraightPolicy::params() {
  return {ParamSpec::real("speed", 1.0, 0.0, 1.0, "", "cruise speed as a fraction of the agent's max_speed")};
}

void StraightPolicy::act(const StepContext& ctx, std::span<const AgentId> agents, std::span<Action> actions) {
  const Scene& s = ctx.scene;
  const double dt = s.config().dt;
  ctx.pool.parallel_for(agents.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const AgentId i = agents[k];
      const AgentParams& p = s.params(i);
      const Vec2 to_goal = s.goal(i) - s.position(i);
      const double dist = norm(to_goal);
      // Never overshoot: the last step lands on the goal.
      const double v = std::min(speed_ * p.max_speed, dist / dt);
      if (p.kinematics == Kinematics::Holonomic) {
        actions[k] = dist > 0.0 ? Action::velocity(to_goal * (v / dist)) : Action{};
        continue;
      }
      const double err = wrap_angle(std::atan2(to_goal.y, to_goal.x) - s.theta()[i]);
      const double w = std::clamp(err / dt, -p.max_angular, p.max_angular);
      const double fwd = std::abs(err) < 0.5 * 3.14159265358979323846 ? v * std::cos(err) : 0.0;
      actions[k] = Action::unicycle(fwd, w);
    }
  });
}

}  // namespace mnav::baselines
