// A template policy plugin: copy this folder, rename the policy, and write
// your own act(). It drives every agent at the goal like `straight`, but
// brakes to `caution` x speed when another agent, or a wall, is within
// `clearance` metres in front of it. It shows parameters, the batch
// interface, the step's neighbour index, an obstacle query, parallel_for
// and the registration entry point: everything from <mnav/plugin/plugin.hpp>.
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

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
    // The step's shared k-d tree: built once per step by whoever asks first,
    // safe to query from every worker below.
    const mnav::NeighborIndex& neighbors = ctx.neighbors();
    // Agents in parallel; each writes only its own slot of `actions`, so the
    // result is the same at any thread count.
    ctx.pool.parallel_for(agents.size(), [&](std::size_t begin, std::size_t end) {
      std::vector<mnav::NeighborIndex::Hit> near;  // per worker: no sharing
      for (std::size_t k = begin; k < end; ++k) {
        const mnav::AgentId i = agents[k];
        const mnav::Vec2 p = s.position(i), to_goal = s.goal(i) - p;
        const double dist = mnav::norm(to_goal);
        const double heading = s.theta()[i];
        const mnav::Vec2 fwd{std::cos(heading), std::sin(heading)};
        // Someone ahead and close? Only the agents within reach are looked
        // at (O(log n + hits)); 1 m covers the radii of most scenes.
        const double reach = clearance_ + 2.0 * s.radius(i) + 1.0;
        neighbors.within(p, reach * reach, i, near);
        bool blocked = false;
        for (const auto& [d2, j] : near) {
          const mnav::Vec2 d = s.position(j) - p;
          blocked |= mnav::dot(d, fwd) > 0.0 && std::sqrt(d2) < clearance_ + s.radius(i) + s.radius(j);
        }
        // A wall ahead and close? The nearest obstacle point, its normal
        // pointing out of the solid towards us.
        if (const auto wall = s.closest_obstacle(p, clearance_ + s.radius(i)))
          blocked |= mnav::dot(wall->normal, fwd) < 0.0;
        const auto& lim = s.params(i);
        double v = std::min(lim.max_speed * (blocked ? caution_ : 1.0), dist / dt);
        const double err = mnav::wrap_angle(std::atan2(to_goal.y, to_goal.x) - heading);
        const double w = std::clamp(err / dt, -lim.max_angular, lim.max_angular);
        if (std::abs(err) > 1.5707963267948966) v = 0.0;
        actions[k] = mnav::Action::unicycle(v * std::max(0.0, std::cos(err)), w);
      }
    });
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
