#include "mnav/core/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>

#include "mnav/core/error.hpp"
#include "mnav/core/parallel.hpp"
#include "mnav/core/policy.hpp"
#include "mnav/core/rng.hpp"

namespace mnav {

namespace {

// Runs f, turning whatever a policy throws into one mnav::Error that names
// it (a plugin may throw anything, including non-std types). `what()` gives
// the call's description, built only when something was thrown (f runs
// every step).
template <class F, class W>
void guarded(const std::string& type, W&& what, F&& f) {
  const auto field = [&] { return "policy '" + type + "'"; };
  try {
    f();
  } catch (const Error& e) {
    throw Error(e.file(), e.field().empty() ? field() : e.field(), what() + ": " + e.message());
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    throw Error("", field(), what() + ": " + e.what());
  } catch (...) {
    throw Error("", field(), what() + ": threw an exception of a non-standard type");
  }
}

}  // namespace

struct Simulation::Impl {
  Scene scene;
  ThreadPool pool;
  std::uint64_t seed = 0;
  bool record = false;
  Trajectory traj;

  struct Group {
    PolicySpec spec;
    std::unique_ptr<Policy> policy;
    std::vector<AgentId> agents;
    std::vector<Action> actions;  // (group size)
    std::uint64_t seed = 0;
    bool warned = false;  // a non-finite command was reported
  };
  std::vector<Group> groups;
  std::vector<std::string> warnings;
  std::vector<Action> actions;  // (nagent)

  Impl(Scene s, std::size_t threads) : scene(std::move(s)), pool(threads) {}

  void sample() {
    if (!record) return;
    const std::size_t n = scene.num_agents();
    traj.t.push_back(scene.time());
    for (std::size_t i = 0; i < n; ++i) {
      traj.x.push_back(static_cast<float>(scene.px()[i]));
      traj.y.push_back(static_cast<float>(scene.py()[i]));
      traj.theta.push_back(static_cast<float>(scene.theta()[i]));
      traj.v.push_back(static_cast<float>(scene.v()[i]));
      traj.w.push_back(static_cast<float>(scene.w()[i]));
      traj.status.push_back(scene.status()[i]);
    }
  }
};

Simulation::Simulation(const Scenario& sc, const Registries& reg, const RunOptions& opt) {
  if (opt.record) {
    // Recording keeps every step of every agent in memory (and trajectories
    // .csv holds ~56 bytes per sample): refuse a run that could not finish,
    // before it starts (issue 16 item 5: time_limit 1e7 grew without bound).
    const double samples = std::floor(sc.config.time_limit / sc.config.dt) + 1.0;
    const double total = samples * static_cast<double>(sc.agents.size());
    if (total > kMaxRecordedSamples) {
      char b[256];
      std::snprintf(b, sizeof b,
                    "recording %.0f steps x %zu agents = %.3g agent-samples exceeds %.0e (about %.0f GB of "
                    "trajectories.csv); lower time_limit or run without --out",
                    samples, sc.agents.size(), total, kMaxRecordedSamples, total * 56e-9);
      throw Error(sc.source.empty() ? sc.name : sc.source, "time_limit", b);
    }
  }
  impl_ = std::make_unique<Impl>(make_scene(sc), opt.threads);
  impl_->seed = opt.seed.value_or(sc.seed);
  impl_->record = opt.record;
  impl_->traj.agents = sc.agents.size();

  // The policy of each agent after --policy / --param.
  PolicySpec top = sc.policy;
  if (opt.policy && *opt.policy != top.type) top = PolicySpec{*opt.policy, {}};
  for (const auto& [k, v] : opt.params) top.params[k] = v;

  std::map<std::pair<std::string, std::map<std::string, std::string>>, std::size_t> index;
  for (std::size_t i = 0; i < sc.agents.size(); ++i) {
    const bool own = sc.agents[i].policy && !opt.policy;
    const PolicySpec& spec = own ? *sc.agents[i].policy : top;
    const std::string field = own ? "agents[" + std::to_string(i) + "].policy" : "policy";
    auto key = std::make_pair(spec.type, spec.params);
    auto it = index.find(key);
    if (it == index.end()) {
      Impl::Group g;
      g.spec = spec;
      try {
        g.policy = reg.policies.create(spec.type, spec.params, field);
      } catch (const Error& e) {
        throw e.in_file(sc.source.empty() ? sc.name : sc.source);
      } catch (const std::bad_alloc&) {
        throw;
      } catch (const std::exception& e) {
        throw Error(sc.source.empty() ? sc.name : sc.source, field,
                    "policy '" + spec.type + "' could not be created: " + e.what());
      } catch (...) {
        throw Error(sc.source.empty() ? sc.name : sc.source, field,
                    "policy '" + spec.type + "' could not be created: it threw an exception of a non-standard type");
      }
      // Each group's randomness is its own stream of the episode seed.
      std::uint64_t st = impl_->seed ^ (0x5851F42D4C957F2Dull * (impl_->groups.size() + 1));
      g.seed = splitmix64(st);
      it = index.emplace(key, impl_->groups.size()).first;
      impl_->groups.push_back(std::move(g));
    }
    impl_->groups[it->second].agents.push_back(static_cast<AgentId>(i));
  }
  for (auto& g : impl_->groups) {
    g.actions.resize(g.agents.size());
    guarded(g.spec.type, [] { return std::string("reset() failed"); },
            [&] { g.policy->reset(impl_->scene, g.agents, g.seed); });
  }
  impl_->actions.resize(sc.agents.size());
  impl_->sample();
}

Simulation::~Simulation() = default;

StepReport Simulation::step() {
  auto& s = *impl_;
  if (s.scene.done()) return {};
  // Act: every group reads the same (current) state; outputs are disjoint.
  for (auto& g : s.groups) {
    StepContext ctx{s.scene, s.pool, g.seed};
    guarded(g.spec.type, [&] { return "act() failed at step " + std::to_string(s.scene.steps() + 1); },
            [&] { g.policy->act(ctx, g.agents, g.actions); });
    for (std::size_t k = 0; k < g.agents.size(); ++k) {
      const Action& a = g.actions[k];
      if (!g.warned && s.scene.status(g.agents[k]) == AgentStatus::Active &&
          !(std::isfinite(a.a) && std::isfinite(a.b))) {
        g.warned = true;
        char b[160];
        std::snprintf(b, sizeof b, "gave agent %u the non-finite command (%g, %g) at t = %g s", g.agents[k], a.a,
                      a.b, s.scene.time());
        s.warnings.push_back("policy '" + g.spec.type + "' " + b +
                             "; the scene treats it as Scene::step documents (NaN as 0; reported once per policy)");
      }
      s.actions[g.agents[k]] = a;
    }
  }
  // Integrate, then collisions and termination.
  StepReport r = s.scene.step(s.actions);
  s.sample();
  return r;
}

void Simulation::run() {
  while (!impl_->scene.done()) step();
}

const Scene& Simulation::scene() const { return impl_->scene; }
const Trajectory& Simulation::trajectory() const { return impl_->traj; }
std::uint64_t Simulation::seed() const { return impl_->seed; }
const std::vector<std::string>& Simulation::warnings() const { return impl_->warnings; }

std::string Simulation::policy_label() const {
  std::vector<std::string> names;
  for (const auto& g : impl_->groups)
    if (std::find(names.begin(), names.end(), g.spec.type) == names.end()) names.push_back(g.spec.type);
  std::string label;
  for (const auto& n : names) label += (label.empty() ? "" : "+") + n;
  return label;
}

}  // namespace mnav
