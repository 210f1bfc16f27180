// The social-force model (Helbing & Molnar 1995) as an mnav policy plugin.
//
// Each robot is a particle pulled towards its preferred velocity and pushed
// away from the others and from the walls:
//
//   dv/dt = (v_pref - v) / tau
//         + sum_j A exp((r_i + r_j - d_ij) / B) n_ji     (the robots near it)
//         + A_w exp((r_i - d_iw) / B_w) n_w              (the nearest wall)
//
// v_pref points at the next waypoint of the roadmap guide (so robots go
// round obstacles, not into them) at the robot's top speed. The result is
// turned into a command for the robot's kinematics: a holonomic robot takes
// it as is; a differential one turns towards it and drives at its component
// along the heading.
//
// Everything used comes from <mnav/plugin/plugin.hpp>: the step's neighbour
// index (ctx.neighbors()), the obstacle query (Scene::closest_obstacle),
// the roadmap (Roadmap, with its goal fields computed outside the parallel
// part), ctx.pool.parallel_for and a seeded random stream (mnav::Rng).
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <mnav/plugin/plugin.hpp>

namespace {

class SocialForce final : public mnav::Policy {
 public:
  explicit SocialForce(const mnav::Params& p)
      : a_(p.get_double("A")),
        b_(p.get_double("B")),
        a_wall_(p.get_double("A_wall")),
        b_wall_(p.get_double("B_wall")),
        tau_(p.get_double("tau")),
        range_(p.get_double("range")),
        neighbors_(static_cast<std::size_t>(p.get_int("neighbors"))),
        noise_(p.get_double("noise")) {}

  void reset(const mnav::Scene& s, std::span<const mnav::AgentId> agents, std::uint64_t seed) override {
    seed_ = seed;
    double r = 0.0;
    for (mnav::AgentId i : agents) r = std::max(r, s.radius(i));
    roadmap_.build(s.obstacles(), r + 0.05);
    // Roadmap::field_for may compute and cache a distance field, so it is
    // called here, serially; waypoint() is safe from parallel_for.
    field_.assign(s.num_agents(), 0);
    for (mnav::AgentId i : agents) field_[i] = roadmap_.field_for(s.goal(i));
  }

  void on_change(const mnav::Scene& s, std::span<const mnav::AgentId>, const mnav::SceneChange& c) override {
    // Between steps: a new goal, or a robot that joined, gets its field now.
    if (c.kind == mnav::SceneChange::Kind::Goal || c.kind == mnav::SceneChange::Kind::Joined) {
      if (field_.size() < s.num_agents()) field_.resize(s.num_agents(), 0);
      field_[c.agent] = roadmap_.field_for(s.goal(c.agent));
    }
  }

  void act(const mnav::StepContext& ctx, std::span<const mnav::AgentId> agents,
           std::span<mnav::Action> actions) override {
    const mnav::Scene& s = ctx.scene;
    const double dt = s.config().dt;
    const mnav::NeighborIndex& index = ctx.neighbors();
    ctx.pool.parallel_for(agents.size(), [&](std::size_t begin, std::size_t end) {
      std::vector<mnav::NeighborIndex::Hit> near;
      mnav::Roadmap::Scratch route;
      for (std::size_t k = begin; k < end; ++k) {
        const mnav::AgentId i = agents[k];
        const mnav::AgentParams& lim = s.params(i);
        const mnav::Vec2 p = s.position(i), v = s.velocity(i);
        const double ri = lim.radius;

        // Driving force towards the roadmap's waypoint.
        const mnav::Vec2 target = roadmap_.waypoint(field_[i], p, ri, route);
        const mnav::Vec2 to = target - p;
        const double dist_goal = mnav::norm(s.goal(i) - p), dist = mnav::norm(to);
        const double speed = std::min(lim.max_speed, dist_goal / dt);
        mnav::Vec2 pref = dist > 0.0 ? to * (speed / dist) : mnav::Vec2{0.0, 0.0};
        if (noise_ > 0.0) {
          // A small seeded jitter, its stream (episode seed, step, agent):
          // breaks exact symmetry and is the same at any thread count.
          mnav::Rng rng(seed_ ^ (s.steps() * 0x9E3779B97F4A7C15ull), i);
          pref = pref + mnav::Vec2{rng.normal(), rng.normal()} * (noise_ * lim.max_speed);
        }
        mnav::Vec2 force = (pref - v) * (1.0 / tau_);

        // The robots within range, at most `neighbors` of them, nearest first.
        index.nearest(p, range_ * range_, neighbors_, i, near);
        for (const auto& [d2, j] : near) {
          const double d = std::sqrt(d2);
          if (d <= 0.0) continue;
          const mnav::Vec2 n = (p - s.position(j)) * (1.0 / d);
          force = force + n * (a_ * std::exp((ri + s.radius(j) - d) / b_));
        }

        // The nearest wall, pushing along its outward normal.
        if (const auto wall = s.closest_obstacle(p, range_))
          force = force + wall->normal * (a_wall_ * std::exp(-s.obstacle_clearance(p, ri) / b_wall_));

        mnav::Vec2 u = v + force * dt;
        const double un = mnav::norm(u);
        if (un > lim.max_speed) u = u * (lim.max_speed / un);
        if (lim.kinematics == mnav::Kinematics::Holonomic) {
          actions[k] = mnav::Action::velocity(u);
          continue;
        }
        const double heading = s.theta()[i];
        if (mnav::norm(u) < 1e-9) {
          actions[k] = mnav::Action::unicycle(0.0, 0.0);
          continue;
        }
        const double err = mnav::wrap_angle(std::atan2(u.y, u.x) - heading);
        const double w = std::clamp(err / dt, -lim.max_angular, lim.max_angular);
        actions[k] = mnav::Action::unicycle(mnav::norm(u) * std::max(0.0, std::cos(err)), w);
      }
    });
  }

 private:
  double a_, b_, a_wall_, b_wall_, tau_, range_;
  std::size_t neighbors_;
  double noise_;
  std::uint64_t seed_ = 0;
  mnav::Roadmap roadmap_;
  std::vector<std::uint32_t> field_;
};

void register_social_force(mnav::Registries& r) {
  using mnav::ParamSpec;
  r.policies.add({"social-force",
                  "social-force model (Helbing & Molnar 1995) with the roadmap guide",
                  {ParamSpec::real("A", 2.0, 0.0, 100.0, "m/s^2", "robot repulsion strength"),
                   ParamSpec::real("B", 0.08, 0.01, 10.0, "m", "robot repulsion range"),
                   ParamSpec::real("A_wall", 3.0, 0.0, 100.0, "m/s^2", "wall repulsion strength"),
                   ParamSpec::real("B_wall", 0.05, 0.01, 10.0, "m", "wall repulsion range"),
                   ParamSpec::real("tau", 0.5, 0.05, 10.0, "s", "relaxation time towards the preferred velocity"),
                   ParamSpec::real("range", 2.0, 0.1, 100.0, "m", "how far robots and walls are felt"),
                   ParamSpec::integer("neighbors", 10, 1, 1000, "robots felt at most"),
                   ParamSpec::real("noise", 0.02, 0.0, 1.0, "", "jitter of the preferred velocity, x max_speed")},
                  [](const mnav::Params& p) -> std::unique_ptr<mnav::Policy> {
                    return std::make_unique<SocialForce>(p);
                  }});
}

}  // namespace

MNAV_PLUGIN(register_social_force)
