#include "mnav/core/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <deque>
#include <condition_variable>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include "mnav/core/check.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/io.hpp"
#include "mnav/core/neighbors.hpp"
#include "mnav/core/parallel.hpp"
#include "mnav/core/plugin_loader.hpp"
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
    // Named like any other failure: which policy, which call, which step.
    throw Error("", field(), what() + ": out of memory (std::bad_alloc)");
  } catch (const std::exception& e) {
    throw Error("", field(), what() + ": " + e.what());
  } catch (...) {
    throw Error("", field(), what() + ": threw an exception of a non-standard type");
  }
}

}  // namespace

// The step deadline (RunOptions::step_timeout): a thread that watches the
// act() in progress and ends the process when one overruns.
class ActWatchdog {
 public:
  explicit ActWatchdog(double timeout) : timeout_(timeout), thread_([this] { watch(); }) {}
  ~ActWatchdog() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  void begin(const std::string& policy, std::uint64_t step) {
    std::lock_guard<std::mutex> lock(m_);
    policy_ = policy;
    step_ = step;
    since_ = std::chrono::steady_clock::now();
    acting_ = true;
  }
  void end() {
    std::lock_guard<std::mutex> lock(m_);
    acting_ = false;
  }

 private:
  void watch() {
    const auto tick = std::chrono::duration<double>(std::min(0.05, timeout_ / 4.0));
    std::unique_lock<std::mutex> lock(m_);
    while (!stop_) {
      cv_.wait_for(lock, tick);
      if (stop_ || !acting_) continue;
      const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - since_).count();
      if (took > timeout_) {
        char b[96];
        std::snprintf(b, sizeof b, "%g", timeout_);
        cleanup::abort_run("mnav: error: policy '" + one_line(policy_) + "': act() did not return within " + b +
                               " s at step " + std::to_string(step_) + " (step_timeout); the run was stopped",
                           2);
      }
    }
  }
  const double timeout_;
  std::mutex m_;
  std::condition_variable cv_;
  bool stop_ = false, acting_ = false;
  std::string policy_;
  std::uint64_t step_ = 0;
  std::chrono::steady_clock::time_point since_;
  std::thread thread_;  // last: started once the rest is built
};

struct Simulation::Impl {
  std::unique_ptr<ActWatchdog> watchdog;  // with a step_timeout
  Scene scene;
  ThreadPool pool;
  GoalCheck goal_check;      // what mnav check warns about a goal, for live goals
  // A live goal that mnav check would warn about: a warning (the change is made).
  // At most kGoalWarnings are listed (a planner that sets goals all run
  // long must not grow the list without bound), then one line says so.
  static constexpr std::size_t kGoalWarnings = 100;
  std::size_t goal_warnings = 0;
  void warn_goal(AgentId i, const char* call) {
    for (const auto& w : goal_check.warnings(scene, i)) {
      if (++goal_warnings <= kGoalWarnings)
        warnings.push_back(std::string(call) + ": " + w);
      else if (goal_warnings == kGoalWarnings + 1)
        warnings.push_back("more goals that mnav check would warn about: not listed");
    }
  }
  std::uint64_t seed = 0;
  bool record = false;
  Trajectory traj;
  // A streamed recording: the file, its name, the samples recorded so far,
  // the first write error, and one sample's state in float (the rows).
  std::FILE* stream = nullptr;
  std::string stream_path;
  std::size_t recorded = 0;
  double kept_budget = kKeptStreamedSamples;
  int stream_error = 0;
  std::vector<float> row_x, row_y, row_theta, row_v, row_w;
  std::string rows;
  ~Impl() {
    if (stream) std::fclose(stream);
  }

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
  // The live simulation.
  const Registries* registries = nullptr;
  PolicySpec top;  // the run's policy, for agents added without their own
  std::map<std::pair<std::string, std::map<std::string, std::string>>, std::size_t> index;  // spec -> group
  std::vector<std::size_t> group_of;                                                       // (nagent)
  std::vector<AgentStatus> before;  // statuses before the step, for events
  // A deque: a handler may register another while it runs, and push_back
  // on a deque moves no element (the running one stays where it is).
  std::deque<std::function<void(const AgentEvent&)>> handlers;
  std::string source;  // the scenario's file (or name), for errors
  double wall = 0.0;   // s spent in step(), a measurement (not a result)

  // A new group for `spec` (its policy built, its seed drawn; not reset).
  // A policy the caller gave (RunOptions::policy: a flag, a keyword) is
  // not the file's: its errors name the field "policy", not the scenario.
  std::size_t make_group(const PolicySpec& spec, const std::string& field, bool given = false) {
    Group g;
    g.spec = spec;
    const std::string file = given ? std::string() : source;
    try {
      g.policy = registries->policies.create(spec.type, spec.params, field);
    } catch (const Error& e) {
      if (!given) throw e.in_file(source);
      if (!e.file().empty() || e.field().rfind(field, 0) == 0) throw;
      throw Error("", e.field().empty() ? field : field + "." + e.field(), e.message());
    } catch (const std::bad_alloc&) {
      throw;
    } catch (const std::exception& e) {
      throw Error(file, field, "policy '" + spec.type + "' could not be created: " + e.what());
    } catch (...) {
      throw Error(file, field,
                  "policy '" + spec.type + "' could not be created: it threw an exception of a non-standard type");
    }
    // Each group's randomness is its own stream of the episode seed.
    std::uint64_t st = seed ^ (0x5851F42D4C957F2Dull * (groups.size() + 1));
    g.seed = splitmix64(st);
    index.emplace(std::make_pair(spec.type, spec.params), groups.size());
    groups.push_back(std::move(g));
    return groups.size() - 1;
  }
  // The group running `spec` during the run: made and reset (with no agents
  // yet) if none does.
  std::size_t group_for(const PolicySpec& spec, const std::string& field) {
    if (auto it = index.find(std::make_pair(spec.type, spec.params)); it != index.end()) return it->second;
    const std::size_t gi = make_group(spec, field);
    Group& g = groups[gi];
    guarded(g.spec.type, [] { return std::string("reset() failed"); },
            [&] { g.policy->reset(scene, g.agents, g.seed); });
    return gi;
  }

  void tell(std::size_t gi, SceneChange::Kind kind, AgentId i) {
    Group& g = groups[gi];
    guarded(g.spec.type, [] { return std::string("on_change() failed"); },
            [&] { g.policy->on_change(scene, g.agents, SceneChange{kind, i}); });
  }
  void join(std::size_t gi, AgentId i) {
    groups[gi].agents.push_back(i);
    groups[gi].actions.resize(groups[gi].agents.size());
    group_of[i] = gi;
    tell(gi, SceneChange::Kind::Joined, i);
  }
  void leave(AgentId i) {
    Group& g = groups[group_of[i]];
    std::erase(g.agents, i);
    g.actions.resize(g.agents.size());
    tell(group_of[i], SceneChange::Kind::Left, i);
  }
  // A live change needs an agent that is there.
  void check(AgentId i) const {
    if (i >= scene.num_agents()) throw Error("", "agent", "index " + std::to_string(i) + " out of range");
    if (!scene.present(i)) throw Error("", "agents[" + std::to_string(i) + "]", "was removed");
  }

  Impl(Scene s, std::size_t threads) : scene(std::move(s)), pool(threads) {}

  void write_sample(std::size_t n) {
    if (!stream) return;  // closed
    row_x.resize(n), row_y.resize(n), row_theta.resize(n), row_v.resize(n), row_w.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      row_x[i] = static_cast<float>(scene.px()[i]);
      row_y[i] = static_cast<float>(scene.py()[i]);
      row_theta[i] = static_cast<float>(scene.theta()[i]);
      row_v[i] = static_cast<float>(scene.v()[i]);
      row_w[i] = static_cast<float>(scene.w()[i]);
    }
    rows.clear();
    append_trajectory_rows(rows, scene.time(), n, row_x.data(), row_y.data(), row_theta.data(), row_v.data(),
                           row_w.data(), scene.status().data());
    if (!stream_error && std::fwrite(rows.data(), 1, rows.size(), stream) != rows.size()) stream_error = errno ? errno : EIO;
  }
  // Drops every other kept sample (the kept ones stay recorded samples
  // 0, 2 stride, 4 stride, ...).
  void thin() {
    const std::size_t n = traj.agents, kept = traj.samples();
    std::size_t to = 0;
    for (std::size_t k = 0; k < kept; k += 2, ++to) {
      traj.t[to] = traj.t[k];
      for (auto* v : {&traj.x, &traj.y, &traj.theta, &traj.v, &traj.w})
        std::copy_n(v->begin() + static_cast<std::ptrdiff_t>(k * n), n, v->begin() + static_cast<std::ptrdiff_t>(to * n));
      std::copy_n(traj.status.begin() + static_cast<std::ptrdiff_t>(k * n), n,
                  traj.status.begin() + static_cast<std::ptrdiff_t>(to * n));
    }
    traj.t.resize(to);
    for (auto* v : {&traj.x, &traj.y, &traj.theta, &traj.v, &traj.w}) v->resize(to * n);
    traj.status.resize(to * n);
    traj.stride *= 2;
  }

  void sample() {
    if (!record) return;
    const std::size_t n = scene.num_agents();
    if (!stream_path.empty()) {  // streamed (the file may be closed already)
      write_sample(n);
      // Keep every stride-th sample; past the budget, every other kept one
      // goes and the stride doubles.
      if (recorded++ % traj.stride != 0) return;
      if (static_cast<double>(traj.x.size() + n) > kept_budget && traj.samples() > 1) thin();
      if ((recorded - 1) % traj.stride != 0) return;
    }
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
    // Recording keeps every step of every agent in memory, or streamed, on
    // disk (trajectories.csv holds ~56 bytes per sample): refuse a run that
    // could not finish, before it starts (time_limit 1e7 grew without bound).
    const double samples = std::floor(sc.config.time_limit / sc.config.dt) + 1.0;
    const double total = samples * static_cast<double>(sc.agents.size());
    const double most = opt.trajectory_file.empty() ? kMaxRecordedSamples : kMaxStreamedSamples;
    if (total > most) {
      char b[256];
      std::snprintf(b, sizeof b,
                    "recording %.0f steps x %zu agents = %.3g agent-samples exceeds %.0e (about %.0f GB of "
                    "trajectories.csv); lower time_limit or run without --out",
                    samples, sc.agents.size(), total, most, total * 56e-9);
      throw Error(sc.source.empty() ? sc.name : sc.source, "time_limit", b);
    }
  }
  if (!(opt.step_timeout >= 0.0 && opt.step_timeout <= 1e6))
    throw Error("", "step_timeout", "must be a number of seconds in [0, 1e6] (0: no limit)");
  impl_ = std::make_unique<Impl>(make_scene(sc), opt.threads);
  if (opt.step_timeout > 0.0) impl_->watchdog = std::make_unique<ActWatchdog>(opt.step_timeout);
  impl_->seed = opt.seed.value_or(sc.seed);
  impl_->record = opt.record;
  impl_->traj.agents = sc.agents.size();
  if (opt.record && !opt.trajectory_file.empty()) {
    impl_->stream_path = opt.trajectory_file;
    impl_->kept_budget = opt.trajectory_kept;
    impl_->stream = std::fopen(opt.trajectory_file.c_str(), "wb");
    if (!impl_->stream) throw Error(opt.trajectory_file, "", std::string("cannot write: ") + std::strerror(errno));
    if (std::fputs(kTrajectoryCsvHeader, impl_->stream) < 0) impl_->stream_error = errno ? errno : EIO;
  }

  // The policy of each agent after --policy / --param.
  PolicySpec top = sc.policy;
  if (opt.policy && *opt.policy != top.type) top = PolicySpec{*opt.policy, {}};
  for (const auto& [k, v] : opt.params) top.params[k] = v;

  impl_->registries = &reg;
  impl_->top = top;
  impl_->source = sc.source.empty() ? sc.name : sc.source;
  impl_->group_of.resize(sc.agents.size());
  for (std::size_t i = 0; i < sc.agents.size(); ++i) {
    const bool own = sc.agents[i].policy && !opt.policy;
    const PolicySpec& spec = own ? *sc.agents[i].policy : top;
    auto it = impl_->index.find(std::make_pair(spec.type, spec.params));
    const std::size_t gi = it != impl_->index.end()
                               ? it->second
                               : impl_->make_group(spec, own ? "agents[" + std::to_string(i) + "].policy" : "policy",
                                                   !own && opt.policy && *opt.policy != sc.policy.type);
    impl_->groups[gi].agents.push_back(static_cast<AgentId>(i));
    impl_->group_of[i] = gi;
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
  // The episode loop's wall time, however the step ends (a throwing policy too).
  struct Clock {
    double& acc;
    std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
    ~Clock() { acc += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
  } clock{s.wall};
  if (!s.handlers.empty()) s.before.assign(s.scene.status().begin(), s.scene.status().end());
  // Act: every group reads the same (current) state; outputs are disjoint.
  for (auto& g : s.groups) {
    if (g.agents.empty()) continue;  // every agent left it (the live simulation)
    // The scene's own index: the last step's collision check refitted it
    // (it is stale by itself after any change of the agents).
    StepContext ctx{s.scene, s.pool, g.seed, &s.scene.neighbor_cache()};
    if (s.watchdog) s.watchdog->begin(g.spec.type, s.scene.steps() + 1);
    guarded(g.spec.type, [&] { return "act() failed at step " + std::to_string(s.scene.steps() + 1); },
            [&] {
              try {
                g.policy->act(ctx, g.agents, g.actions);
              } catch (...) {
                if (s.watchdog) s.watchdog->end();
                throw;
              }
              if (s.watchdog) s.watchdog->end();
            });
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
  StepReport r = s.scene.step(s.actions, s.pool);
  s.sample();
  if (!s.handlers.empty()) {
    // Handlers registered during this dispatch hear the next step.
    const std::size_t nh = s.handlers.size();
    for (AgentId i = 0; i < s.before.size(); ++i)
      if (s.before[i] == AgentStatus::Active && s.scene.status(i) != AgentStatus::Active)
        for (std::size_t h = 0; h < nh; ++h) s.handlers[h](AgentEvent{s.scene.status(i), i, s.scene.time()});
  }
  return r;
}

void Simulation::set_goal(AgentId i, Vec2 goal) {
  impl_->check(i);
  impl_->scene.set_goal(i, goal);
  impl_->tell(impl_->group_of[i], SceneChange::Kind::Goal, i);
  impl_->warn_goal(i, "set_goal");
}

void Simulation::set_pose(AgentId i, Vec2 position, double theta) {
  impl_->check(i);
  impl_->scene.set_pose(i, position, theta);
  impl_->tell(impl_->group_of[i], SceneChange::Kind::Moved, i);
}

void Simulation::set_velocity(AgentId i, double v, double w) {
  impl_->check(i);
  impl_->scene.set_velocity(i, v, w);
  impl_->tell(impl_->group_of[i], SceneChange::Kind::Params, i);
}

void Simulation::set_params(AgentId i, const AgentParams& params) {
  impl_->check(i);
  impl_->scene.set_params(i, params);
  impl_->tell(impl_->group_of[i], SceneChange::Kind::Params, i);
}

AgentId Simulation::add_agent(const AgentSpec& a) {
  auto& s = *impl_;
  if (s.record)
    throw Error("", "add_agent", "not while recording (the trajectory has a fixed set of agents); run without record");
  const std::string field = "agents[" + std::to_string(s.scene.num_agents()) + "]";
  // The policy first: a bad one leaves the scene as it was.
  const std::size_t gi = s.group_for(a.policy ? *a.policy : s.top, field + ".policy");
  // Checked like set_pose also before the first step (the scene checks a
  // placement only after it: before, scenarios are validated as a whole).
  s.scene.check_placement(s.scene.num_agents(), a.start, a.params.radius, field + ".start");
  s.scene.check_goal(a.goal, a.params.radius, field + ".goal");
  const AgentId id = s.scene.add_agent(a.params, a.start, a.theta, a.goal);
  s.actions.resize(s.scene.num_agents());
  s.group_of.resize(s.scene.num_agents());
  s.join(gi, id);
  s.warn_goal(id, "add_agent");
  return id;
}

void Simulation::remove_agent(AgentId i) {
  if (i < impl_->scene.num_agents() && !impl_->scene.present(i)) return;  // removed already
  impl_->check(i);
  impl_->scene.remove_agent(i);
  impl_->leave(i);
}

void Simulation::set_policy(AgentId i, const PolicySpec& policy) {
  auto& s = *impl_;
  s.check(i);
  const std::size_t gi = s.group_for(policy, "agents[" + std::to_string(i) + "].policy");
  if (gi == s.group_of[i]) return;
  s.leave(i);
  s.join(gi, i);
}

void Simulation::on_event(std::function<void(const AgentEvent&)> handler) {
  impl_->handlers.push_back(std::move(handler));
}

void Simulation::run() {
  while (!impl_->scene.done()) step();
}

const Scene& Simulation::scene() const { return impl_->scene; }
const Trajectory& Simulation::trajectory() const { return impl_->traj; }

void Simulation::close_trajectory() {
  auto& s = *impl_;
  if (!s.stream) return;
  const bool flushed = std::fflush(s.stream) == 0;
  if (!flushed && !s.stream_error) s.stream_error = errno ? errno : EIO;
  if (std::fclose(s.stream) != 0 && !s.stream_error) s.stream_error = errno ? errno : EIO;
  s.stream = nullptr;
  if (s.stream_error)
    throw Error(s.stream_path, "", std::string("write failed (disk full or file-size limit?): ") +
                                       std::strerror(s.stream_error));
}
std::uint64_t Simulation::seed() const { return impl_->seed; }
double Simulation::wall_seconds() const { return impl_->wall; }
const std::vector<std::string>& Simulation::warnings() const { return impl_->warnings; }

std::vector<PolicyProvenance> Simulation::provenance() const {
  std::vector<PolicyProvenance> out;
  for (const auto& g : impl_->groups) {
    PolicyProvenance p;
    p.type = g.spec.type;
    p.given = g.spec.params;
    const auto& entry = impl_->registries->policies.at(g.spec.type);
    const Params resolved = Params::resolve(entry.params, g.spec.params);
    for (const auto& [name, value] : resolved.values()) p.resolved.emplace_back(name, to_string(value));
    p.plugin = entry.origin;
    // A module file's identity; "built-in" and "python" entries have none.
    std::error_code ec;
    if (std::filesystem::is_regular_file(entry.origin, ec)) p.plugin_id = module_identity(entry.origin);
    p.extra = g.policy->provenance();
    p.agents = g.agents.size();
    out.push_back(std::move(p));
  }
  return out;
}

std::string PolicyProvenance::spec() const {
  std::string s = type;
  for (const auto& [k, v] : given) s += ":" + k + "=" + v;
  return s;
}

std::string Simulation::policy_label() const {
  std::vector<std::string> names;
  for (const auto& g : impl_->groups)
    if (std::find(names.begin(), names.end(), g.spec.type) == names.end()) names.push_back(g.spec.type);
  std::string label;
  for (const auto& n : names) label += (label.empty() ? "" : "+") + n;
  return label;
}

}  // namespace mnav
