// mnav::policies::Environment: one scene as a multi-agent RL environment.
// No libtorch here: observations come from the Observer, experts from the
// registry.
#include "mnav/policies/environment.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "mnav/core/error.hpp"
#include "mnav/core/parallel.hpp"
#include "mnav/core/policy.hpp"
#include "mnav/core/rng.hpp"

namespace mnav::policies {

namespace {
constexpr std::size_t kMaxExperts = 16;
}  // namespace

struct Environment::Impl {
  EnvironmentOptions options;
  Observer observer;
  Scene scene;
  std::uint64_t seed = 0;
  std::vector<AgentId> ids;
  std::vector<double> prev_dist;  // (agents) distance to the goal before the step
  std::vector<float> own_raw, own_maps;  // the observation when the caller gives no memory
  std::span<float> raw, maps;             // where the last one was sensed
  ThreadPool pool{1};
  struct Expert {
    PolicySpec spec;
    std::unique_ptr<Policy> policy;
    std::uint64_t seed;
  };
  std::vector<Expert> experts;  // built in this episode, in order of first use

  explicit Impl(const EnvironmentOptions& o) : options(o), observer(o.observation, o.params, o.registries) {}

  // Refuses caller memory of the wrong size before anything changes.
  void check_outputs(std::size_t n, std::span<float> out_raw, std::span<float> out_maps) const {
    if (out_raw.empty()) return;
    if (out_raw.size() != n * observer.vec_size())
      throw Error("", "raw", "expected room for " + std::to_string(n) + " x " + std::to_string(observer.vec_size()) +
                                 " floats, got " + std::to_string(out_raw.size()));
    if (out_maps.size() != n * observer.map_size())
      throw Error("", "maps", "expected room for " + std::to_string(n) + " x " + std::to_string(observer.map_size()) +
                                  " floats, got " + std::to_string(out_maps.size()));
  }

  // Senses into the caller's memory when given (out_raw non-empty), else into our own.
  void sense(std::span<float> out_raw, std::span<float> out_maps) {
    const std::size_t n = ids.size();
    if (out_raw.empty()) {
      own_raw.resize(n * observer.vec_size());
      own_maps.resize(n * observer.map_size());
      out_raw = own_raw;
      out_maps = own_maps;
    }
    observer.observe_into(scene, ids, out_raw, observer.map_size() ? out_maps : std::span<float>());
    raw = out_raw;
    maps = observer.map_size() ? out_maps : std::span<float>();
  }
};

Environment::Environment(const EnvironmentOptions& options) : impl_(std::make_unique<Impl>(options)) {
  const RewardConfig& r = options.reward;
  for (const auto& [name, v] : {std::pair{"arrival", r.arrival}, {"collision", r.collision},
                                {"approaching", r.approaching}, {"smooth", r.smooth},
                                {"smooth_threshold", r.smooth_threshold}})
    if (!std::isfinite(v)) throw Error("", std::string("reward.") + name, "not a finite number");
  if (r.smooth_threshold < 0.0) throw Error("", "reward.smooth_threshold", "must be >= 0 (rad/s)");
}

Environment::~Environment() = default;
Environment::Environment(Environment&&) noexcept = default;
Environment& Environment::operator=(Environment&&) noexcept = default;

void Environment::reset(const Scenario& scenario) { reset(scenario, {}, {}); }

void Environment::reset(const Scenario& scenario, std::span<float> out_raw, std::span<float> out_maps) {
  validate_scenario(scenario);
  impl_->check_outputs(scenario.agents.size(), out_raw, out_maps);
  Impl& m = *impl_;
  m.scene = make_scene(scenario);
  m.seed = scenario.seed;
  m.ids.resize(m.scene.num_agents());
  for (AgentId i = 0; i < m.ids.size(); ++i) m.ids[i] = i;
  m.prev_dist.resize(m.ids.size());
  for (AgentId i : m.ids) m.prev_dist[i] = norm(m.scene.goal(i) - m.scene.position(i));
  m.experts.clear();
  m.observer.reset(m.scene, m.ids);
  m.sense(out_raw, out_maps);
}

StepReport Environment::step(std::span<const Action> actions, std::span<float> rewards) {
  return step(actions, rewards, {}, {});
}

StepReport Environment::step(std::span<const Action> actions, std::span<float> rewards, std::span<float> out_raw,
                             std::span<float> out_maps) {
  Impl& m = *impl_;
  const std::size_t n = m.scene.num_agents();
  if (actions.size() != n)
    throw Error("", "actions", "expected " + std::to_string(n) + " commands (one per robot), got " +
                                   std::to_string(actions.size()));
  if (rewards.size() != n)
    throw Error("", "rewards", "expected room for " + std::to_string(n) + " rewards, got " +
                                   std::to_string(rewards.size()));
  m.check_outputs(n, out_raw, out_maps);
  std::vector<char> was_active(n);
  for (AgentId i = 0; i < n; ++i) {
    was_active[i] = m.scene.status(i) == AgentStatus::Active;
    if (was_active[i] && !(std::isfinite(actions[i].a) && std::isfinite(actions[i].b)))
      throw Error("", "actions[" + std::to_string(i) + "]",
                  "not a finite command (" + std::to_string(actions[i].a) + ", " + std::to_string(actions[i].b) + ")");
  }
  const StepReport rep = m.scene.step(actions);
  const RewardConfig& rc = m.options.reward;
  for (AgentId i = 0; i < n; ++i) {
    if (!was_active[i]) {
      rewards[i] = 0.0f;
      continue;
    }
    const AgentStatus s = m.scene.status(i);
    const double d = norm(m.scene.goal(i) - m.scene.position(i));
    double r;
    if (s == AgentStatus::Arrived) r = rc.arrival;
    else if (s == AgentStatus::Collided) r = rc.collision;
    else r = rc.approaching * (m.prev_dist[i] - d);
    // The command as executed: the scene's turn rate after clipping.
    const double w = m.scene.params(i).kinematics == Kinematics::Differential ? std::abs(m.scene.w()[i]) : 0.0;
    if (w > rc.smooth_threshold) r += rc.smooth * w;
    m.prev_dist[i] = d;
    rewards[i] = static_cast<float>(r);
  }
  m.sense(out_raw, out_maps);
  return rep;
}

const Scene& Environment::scene() const { return impl_->scene; }
std::size_t Environment::num_agents() const { return impl_->scene.num_agents(); }
const Observer& Environment::observer() const { return impl_->observer; }
std::span<const float> Environment::raw() const { return impl_->raw; }
std::span<const float> Environment::maps() const { return impl_->maps; }

void Environment::expert_actions(const PolicySpec& spec, const Registries& registries, std::span<Action> out) {
  Impl& m = *impl_;
  if (out.size() != m.ids.size())
    throw Error("", "actions", "expected room for " + std::to_string(m.ids.size()) + " commands");
  Impl::Expert* e = nullptr;
  for (auto& x : m.experts)
    if (x.spec == spec) e = &x;
  if (!e) {
    // Each kept expert holds its own state; a loop asking with ever new
    // parameters is a bug, not a use.
    if (m.experts.size() == kMaxExperts)
      throw Error("", "expert", "more than " + std::to_string(kMaxExperts) +
                                    " different experts asked in one episode (each keeps its own state)");
    auto p = registries.policies.create(spec.type, spec.params, "expert");
    // Each expert's randomness is its own stream of the episode seed, as a
    // Simulation gives its groups.
    std::uint64_t st = m.seed ^ (0x5851F42D4C957F2Dull * (m.experts.size() + 1));
    const std::uint64_t seed = splitmix64(st);
    p->reset(m.scene, m.ids, seed);
    m.experts.push_back({spec, std::move(p), seed});
    e = &m.experts.back();
  }
  for (auto& a : out) a = Action{};
  StepContext ctx{m.scene, m.pool, e->seed};  // the scene's own index, if the expert asks
  e->policy->act(ctx, m.ids, out);
}

}  // namespace mnav::policies
