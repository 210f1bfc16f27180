// The `orca` policy: ORCA velocities, used directly by holonomic agents and
// tracked by a heading controller on differential ones.
#include "mnav/baselines/orca.hpp"

#include <algorithm>
#include <cmath>

#include "mnav/core/parallel.hpp"
#include "orca_engine.hpp"

namespace mnav::baselines {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kGrain = 128;  // agents per range of the act phase
}

OrcaOptions OrcaOptions::from(const Params& p) {
  OrcaOptions o;
  o.neighbor_dist = p.get_double("neighbor_dist");
  o.max_neighbors = p.get_int("max_neighbors");
  o.time_horizon = p.get_double("time_horizon");
  o.time_horizon_obst = p.get_double("time_horizon_obst");
  o.pref_speed = p.get_double("pref_speed");
  o.safety_margin = p.get_double("safety_margin");
  o.perturbation = p.get_double("perturbation");
  o.stall_perturbation = p.get_double("stall_perturbation");
  o.step_guard = p.get_bool("step_guard");
  o.roadmap = p.get_bool("roadmap");
  o.roadmap_clearance = p.get_double("roadmap_clearance");
  return o;
}

std::vector<ParamSpec> OrcaPolicy::params() {
  const OrcaOptions d;
  return {
      ParamSpec::real("neighbor_dist", d.neighbor_dist, 1e-3, 1e4, "m",
                      "agents whose centres are closer than this are considered"),
      ParamSpec::integer("max_neighbors", d.max_neighbors, 0, 1000,
                         "at most this many nearest agents are considered; more is slower"),
      ParamSpec::real("time_horizon", d.time_horizon, 1e-3, 1e4, "s",
                      "agents are avoided for this long; longer reacts earlier but restricts more"),
      ParamSpec::real("time_horizon_obst", d.time_horizon_obst, 1e-3, 1e4, "s",
                      "obstacles are avoided for this long"),
      ParamSpec::real("pref_speed", d.pref_speed, 0.0, 1e3, "m/s",
                      "cruise speed toward the goal; 0 = each agent's max_speed"),
      ParamSpec::real("safety_margin", d.safety_margin, 0.0, 10.0, "m",
                      "added to every radius in the constraints"),
      ParamSpec::real("perturbation", d.perturbation, 0.0, 10.0, "m/s",
                      "random vector of at most this length added to the preferred velocity "
                      "(seeded; breaks symmetric deadlocks, as RVO2's examples do)"),
      ParamSpec::real("stall_perturbation", d.stall_perturbation, 0.0, 10.0, "m/s",
                      "an agent slower than a tenth of its cruise speed, away from its goal, draws its "
                      "random vector up to this length instead (breaks symmetric jams; our addition; "
                      "0 = off)"),
      ParamSpec::boolean("step_guard", d.step_guard,
                         "slow down so one step closes at most half the real gap to any neighbour "
                         "(our addition; off = the published algorithm)"),
      ParamSpec::boolean("roadmap", d.roadmap,
                         "aim the preferred velocity at the next waypoint of the shortest path "
                         "through a visibility graph of the obstacles instead of straight at the goal "
                         "(our addition; off = the published algorithm)"),
      ParamSpec::real("roadmap_clearance", d.roadmap_clearance, 0.0, 10.0, "m",
                      "roadmap paths keep the group's largest radius plus this from obstacles"),
  };
}

struct OrcaPolicy::Impl {
  explicit Impl(const OrcaOptions& o) : engine(o) {}
  detail::OrcaEngine engine;
};

OrcaPolicy::OrcaPolicy(const Params& p) : OrcaPolicy(OrcaOptions::from(p)) {}
OrcaPolicy::OrcaPolicy(const OrcaOptions& o) : impl_(std::make_unique<Impl>(o)) {}
OrcaPolicy::~OrcaPolicy() = default;

void OrcaPolicy::reset(const Scene& scene, std::span<const AgentId> agents, std::uint64_t) {
  impl_->engine.reset(scene, agents);
}

void OrcaPolicy::on_change(const Scene& scene, std::span<const AgentId> agents, const SceneChange&) {
  impl_->engine.reset(scene, agents);  // the engine keeps nothing else between steps
}

void OrcaPolicy::act(const StepContext& ctx, std::span<const AgentId> agents, std::span<Action> actions) {
  const Scene& s = ctx.scene;
  detail::OrcaEngine& eng = impl_->engine;
  eng.prepare(s, agents);
  const double dt = s.config().dt;
  // The agents in the index's order, leaf by leaf: neighbours are asked
  // for one after another, so their data is in cache and the index's
  // NearestCache holds. Each agent's velocity depends on the state alone
  // (not on the order or the thread), and ranges of kGrain go to whichever
  // thread is free: on a shared machine a core slowed by its neighbours
  // then takes fewer. Removed agents are not indexed and get no command.
  const NeighborIndex& tree = eng.tree();
  for (std::size_t k = 0; k < agents.size(); ++k)
    if (s.status(agents[k]) == AgentStatus::Removed) actions[k] = Action{};
  ctx.pool.parallel_for(tree.size(), kGrain, [&](std::size_t b, std::size_t e) {
    detail::OrcaEngine::Scratch w;
    for (std::size_t t = b; t < e; ++t) {
      const AgentId i = tree.id_at(t);
      const std::uint32_t k = eng.slot(i);
      if (k == detail::OrcaEngine::kNotInGroup) continue;
      if (s.status(i) != AgentStatus::Active) {
        actions[k] = Action{};
        continue;
      }
      const AgentParams& p = s.params(i);
      const Vec2 u = eng.solve(s, i, eng.preferred(s, i, ctx.seed, w), 0.0, p.max_speed, {}, w).velocity;
      if (p.kinematics == Kinematics::Holonomic) {
        actions[k] = Action::velocity(eng.options().step_guard ? u * eng.step_scale(s, i, u * dt, w) : u);
        continue;
      }
      // Differential: turn toward u, drive at its component along the heading.
      const double speed = norm(u);
      if (speed <= 0.0) {
        actions[k] = Action::unicycle(0.0, 0.0);
        continue;
      }
      const double err = wrap_angle(std::atan2(u.y, u.x) - s.theta()[i]);
      const double wz = std::clamp(err / dt, -p.max_angular, p.max_angular);
      const double v = std::abs(err) < 0.5 * kPi ? speed * std::cos(err) : 0.0;
      if (eng.options().step_guard) {
        const double th = s.theta()[i];
        const Vec2 d = std::abs(wz) < 1e-9 ? Vec2{std::cos(th), std::sin(th)} * (v * dt)
                                           : Vec2{std::sin(th + wz * dt) - std::sin(th),
                                                  std::cos(th) - std::cos(th + wz * dt)} * (v / wz);
        actions[k] = Action::unicycle(v * eng.step_scale(s, i, d, w), wz);
      } else {
        actions[k] = Action::unicycle(v, wz);
      }
    }
  });
}

}  // namespace mnav::baselines
