// A template policy plugin: copy this folder, rename the policy, and write
// your own act(). It drives every agent at the goal like `straight`, but
// brakes to `caution` x speed when another agent is within `clearance`
// metres in front of it — enough to show parameters, the batch interface
// and the registration entry point.
#include <algorithm>
#include <cmath>
#include <memory>

#include <mnav/plugin/plugin.hpp>

namespace {

class SeekPolicy final : public mnav::Policy {
 public:
  explicit SeekPolicy(const mnav::Params& p)
      : clearance_(p.get_double("clearance")), caution_(p.get_double("caution")) {}

  void act(const mnav::StepContext& ctx, std::span<const mnav::AgentId> agents,
           std::span<mnav::Action> actions) override {
    const mnav::Scene& s = ctx.scene;
    const double dt = s.config().dt;
    for (std::size_t k = 0; k < agents.size(); ++k) {
      const mnav::AgentId i = agents[k];
      const mnav::Vec2 p = s.position(i), to_goal = s.goal(i) - p;
      const double dist = mnav::norm(to_goal);
      const double heading = s.theta()[i];
      const mnav::Vec2 fwd{std::cos(heading), std::sin(heading)};
      // Someone ahead and close? (All-pairs for clarity; a real plugin
      // would use a spatial index.)
      bool blocked = false;
      for (mnav::AgentId j = 0; j < s.num_agents() && !blocked; ++j) {
        if (j == i) continue;
        const mnav::Vec2 d = s.position(j) - p;
        blocked = mnav::dot(d, fwd) > 0.0 && mnav::norm(d) < clearance_ + s.radius(i) + s.radius(j);
      }
      const auto& lim = s.params(i);
      double v = std::min(lim.max_speed * (blocked ? caution_ : 1.0), dist / dt);
      const double err = mnav::wrap_angle(std::atan2(to_goal.y, to_goal.x) - heading);
      const double w = std::clamp(err / dt, -lim.max_angular, lim.max_angular);
      if (std::abs(err) > 1.5707963267948966) v = 0.0;
      actions[k] = mnav::Action::unicycle(v * std::max(0.0, std::cos(err)), w);
    }
  }

 private:
  double clearance_, caution_;
};

void register_template(mnav::Registries& r) {
  r.policies.add({"template-seek",
                  "template plugin: drive to the goal, slow down behind others",
                  {mnav::ParamSpec::real("clearance", 0.5, 0.0, 100.0, "m", "gap ahead that triggers braking"),
                   mnav::ParamSpec::real("caution", 0.3, 0.0, 1.0, "", "speed fraction while braking")},
                  [](const mnav::Params& p) -> std::unique_ptr<mnav::Policy> {
                    return std::make_unique<SeekPolicy>(p);
                  }});
}

}  // namespace

MNAV_PLUGIN(register_template)
