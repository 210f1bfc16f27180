#include "mnav/core/scene.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstring>

#include "collision_world.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"
#include "mnav/core/limits.hpp"
#include "mnav/core/neighbors.hpp"
#include "mnav/core/parallel.hpp"

namespace mnav {

const char* to_string(AgentStatus s) {
  switch (s) {
    case AgentStatus::Active: return "active";
    case AgentStatus::Arrived: return "arrived";
    case AgentStatus::Collided: return "collided";
    case AgentStatus::Stuck: return "stuck";
    case AgentStatus::Removed: return "removed";
  }
  return "?";
}

const char* to_string(Kinematics k) {
  return k == Kinematics::Differential ? "differential" : "holonomic";
}

namespace {

// Revisions are drawn from one counter for the whole process, so no two
// states of any two scenes share one (0 is SceneNeighbors' "stale").
std::atomic<std::uint64_t> g_revision{0};

std::uint64_t next_revision() { return g_revision.fetch_add(1, std::memory_order_relaxed) + 1; }

}  // namespace

Scene::Scene(SceneConfig config)
    : config_(config), revision_(next_revision()), neighbors_(std::make_unique<SceneNeighbors>()) {}
Scene::~Scene() = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

void Scene::touch() { revision_ = next_revision(); }

SceneNeighbors& Scene::neighbor_cache() const { return *neighbors_; }

namespace {
std::string agent_field(std::size_t i, const char* what) { return "agents[" + std::to_string(i) + "]." + what; }
}  // namespace

void Scene::check_id(AgentId i) const {
  if (i >= num_agents()) throw Error("", "agent", "index " + std::to_string(i) + " out of range");
}

void Scene::check_placement(std::size_t i, Vec2 p, double radius, const std::string& field) const {
  limits::check_point(p, field);
  const double tol = config_.collision_tolerance;
  for (std::size_t k = 0; k < obstacles_.size(); ++k)
    if (disc_meets_polygon(p, std::max(radius - tol, 0.0), obstacles_[k]))
      throw Error("", field, "the disc meets obstacles[" + std::to_string(k) + "]");
  for (std::size_t j = 0; j < num_agents(); ++j) {
    if (j == i || status_[j] == AgentStatus::Removed) continue;
    const double r = radius + params_[j].radius - tol, dx = p.x - px_[j], dy = p.y - py_[j];
    if (r > 0.0 && dx * dx + dy * dy < r * r)
      throw Error("", field, "the disc overlaps agent " + std::to_string(j) + "'s");
  }
}

void Scene::check_goal(Vec2 goal, double radius, const std::string& field) const {
  limits::check_point(goal, field);
  const double tol = config_.collision_tolerance;
  for (std::size_t k = 0; k < obstacles_.size(); ++k)
    if (disc_meets_polygon(goal, std::max(radius - tol, 0.0), obstacles_[k]))
      throw Error("", field, "the disc at the goal meets obstacles[" + std::to_string(k) + "]");
}

AgentId Scene::add_agent(const AgentParams& p, Vec2 start, double theta, Vec2 goal) {
  // The limits of every way in hold always; whether the disc is clear is
  // checked here only after the first step (before it, scenarios are
  // validated as a whole, and Simulation::add_agent checks each one).
  const std::size_t n = px_.size();
  limits::check_room_for_agent(n, agent_field(n, "start"));
  limits::check_agent_params(p, agent_field(n, "params"));
  limits::check_point(start, agent_field(n, "start"));
  limits::check_point(goal, agent_field(n, "goal"));
  limits::check_angle(theta, agent_field(n, "theta"));
  if (steps_ != 0) {
    check_placement(n, start, p.radius, agent_field(n, "start"));
    check_goal(goal, p.radius, agent_field(n, "goal"));
  }
  const auto id = static_cast<AgentId>(px_.size());
  px_.push_back(start.x);
  py_.push_back(start.y);
  theta_.push_back(wrap_angle(theta));
  v_.push_back(0.0);
  w_.push_back(0.0);
  vx_.push_back(0.0);
  vy_.push_back(0.0);
  sx_.push_back(start.x);
  sy_.push_back(start.y);
  gx_.push_back(goal.x);
  gy_.push_back(goal.y);
  end_time_.push_back(-1.0);
  path_length_.push_back(0.0);
  params_.push_back(p);
  max_radius_ = std::max(max_radius_, p.radius);
  status_.push_back(AgentStatus::Active);
  hit_.push_back({});
  ++active_count_;
  collision_.reset();
  touch();
  return id;
}

void Scene::set_goal(AgentId i, Vec2 goal) {
  check_id(i);
  check_goal(goal, params_[i].radius, agent_field(i, "goal"));
  gx_[i] = goal.x;
  gy_[i] = goal.y;
  if (status_[i] == AgentStatus::Arrived) {
    status_[i] = AgentStatus::Active;
    end_time_[i] = -1.0;
    ++active_count_;
  }
}

void Scene::set_pose(AgentId i, Vec2 position, double theta) {
  check_id(i);
  limits::check_angle(theta, agent_field(i, "theta"));
  check_placement(i, position, params_[i].radius, agent_field(i, "position"));
  px_[i] = position.x;
  py_[i] = position.y;
  theta_[i] = wrap_angle(theta);
  touch();
  if (params_[i].kinematics == Kinematics::Differential) {
    vx_[i] = v_[i] * std::cos(theta_[i]);
    vy_[i] = v_[i] * std::sin(theta_[i]);
  }
}

void Scene::set_velocity(AgentId i, double v, double w) {
  check_id(i);
  const AgentParams& p = params_[i];
  if (!(v >= 0.0 && v <= p.max_speed)) throw Error("", agent_field(i, "v"), "must be in [0, max_speed]");
  if (!(std::abs(w) <= p.max_angular)) throw Error("", agent_field(i, "w"), "must be in [-max_angular, max_angular]");
  v_[i] = v;
  w_[i] = w;
  vx_[i] = v * std::cos(theta_[i]);
  vy_[i] = v * std::sin(theta_[i]);
}

void Scene::set_params(AgentId i, const AgentParams& p) {
  check_id(i);
  limits::check_agent_params(p, agent_field(i, "params"));
  check_placement(i, position(i), p.radius, agent_field(i, "params.radius"));
  params_[i] = p;
  refresh_max_radius();
  collision_.reset();  // the discs' shapes live in the collision world
}

void Scene::refresh_max_radius() {
  max_radius_ = 0.0;
  for (std::size_t i = 0; i < params_.size(); ++i)
    if (status_[i] != AgentStatus::Removed) max_radius_ = std::max(max_radius_, params_[i].radius);
}

void Scene::remove_agent(AgentId i) {
  check_id(i);
  if (status_[i] == AgentStatus::Removed) return;
  if (status_[i] == AgentStatus::Active) --active_count_;
  status_[i] = AgentStatus::Removed;
  ++removed_;
  refresh_max_radius();
  touch();
  end_time_[i] = time_;
  v_[i] = w_[i] = vx_[i] = vy_[i] = 0.0;
}

void Scene::add_obstacle(Polygon polygon) {
  if (steps_ != 0) throw Error("", "obstacles", "obstacles cannot be added after the first step");
  obstacles_.push_back(std::move(polygon));
  collision_.reset();
}

void Scene::ensure_collision_world() const {
  if (!collision_) collision_ = std::make_unique<CollisionWorld>(*this);
}

namespace {
// Below this many agents the integration and the collision check run on
// the calling thread (a parallel_for costs more than it saves; at 1 000
// ORCA agents the whole step is 0.2-0.4 ms).
constexpr std::size_t kParallelStep = 1000;
// The contacts are searched in fixed blocks of this many agents (against
// the obstacles) and of this many leaves of the neighbour index (agent
// pairs), one result list each, joined in order; the blocks go to
// whichever thread is free. Small enough that 1 000 agents (64 leaves of
// at most 16) make four blocks: with one, the search ran on one thread.
constexpr std::size_t kContactBlock = 256;
constexpr std::size_t kContactLeaves = 16;
// Agents per range of the integration.
constexpr std::size_t kIntegrateGrain = 256;
}  // namespace

Scene::Contacts Scene::contacts() const { return find_contacts(0.0); }

Scene::Contacts Scene::find_contacts(double depth_tolerance, ThreadPool* pool) const {
  Contacts c;
  const std::size_t n = num_agents();
  if (n == 0) return c;
  ensure_collision_world();
  const NeighborIndex& index = neighbors_->get(*this, pool);
  const double rmax = max_radius_;  // kept by add_agent, set_params, remove_agent
  // Whether discs i and j meet. Without a tolerance this is FCL's
  // sphere-sphere test (sqrt of the squared distance against the sum of
  // the radii; the squares of dx and -dx are equal); with one,
  // filter_by_depth's.
  const auto meet = [&](std::size_t i, std::size_t j) {
    const double dx = px_[j] - px_[i], dy = py_[j] - py_[i];
    if (depth_tolerance > 0.0) {
      const double r = params_[i].radius + params_[j].radius - depth_tolerance;
      return r > 0.0 && dx * dx + dy * dy < r * r;
    }
    return !(std::sqrt(dx * dx + dy * dy) > params_[i].radius + params_[j].radius);
  };
  // Agent pairs: every pair of centres within the largest reach (with a
  // margin over the rounding of the squares), from blocks of the index's
  // leaves; the exact test decides. Obstacles: blocks of agents.
  const double reach = 2.0 * rmax * (1.0 + 1e-9);
  const std::size_t leaf_blocks = (index.leaves() + kContactLeaves - 1) / kContactLeaves;
  const std::size_t agent_blocks = obstacles_.empty() ? 0 : (n + kContactBlock - 1) / kContactBlock;
  const std::size_t blocks = std::max(leaf_blocks, agent_blocks);
  std::vector<Contacts> part(blocks);
  const auto search = [&](std::size_t b0, std::size_t b1) {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> close;
    for (std::size_t b = b0; b < b1; ++b) {
      if (b < leaf_blocks) {
        close.clear();
        index.close_pairs(reach * reach, b * kContactLeaves, (b + 1) * kContactLeaves, close);
        for (const auto& [i, j] : close)
          if (meet(i, j)) part[b].agent_agent.emplace_back(i, j);
      }
      if (b < agent_blocks) {
        const std::size_t begin = b * kContactBlock;
        collision_->obstacle_contacts(*this, begin, std::min(n, begin + kContactBlock), part[b].agent_obstacle);
      }
    }
  };
  if (pool && n >= kParallelStep) pool->parallel_for(blocks, 1, search);
  else search(0, blocks);
  std::size_t naa = 0, nao = 0;
  for (const auto& p : part) {
    naa += p.agent_agent.size();
    nao += p.agent_obstacle.size();
  }
  c.agent_agent.reserve(naa);
  c.agent_obstacle.reserve(nao);
  for (const auto& p : part) {
    c.agent_agent.insert(c.agent_agent.end(), p.agent_agent.begin(), p.agent_agent.end());
    c.agent_obstacle.insert(c.agent_obstacle.end(), p.agent_obstacle.begin(), p.agent_obstacle.end());
  }
  // The obstacle pairs come sorted (blocks of agents in order); the agent
  // pairs in the leaves' order.
  std::sort(c.agent_agent.begin(), c.agent_agent.end());
  return c;
}

namespace {

// NaN -> 0, then clip to [lo, hi] (infinities clip to the limits).
double clip(double x, double lo, double hi) {
  if (std::isnan(x)) return 0.0;
  return std::min(std::max(x, lo), hi);
}

}  // namespace

void Scene::filter_by_depth(Contacts& c) const {
  // FCL reports every touch; keep the contacts deeper than the tolerance,
  // decided exactly in the plane.
  const double tol = config_.collision_tolerance;
  std::erase_if(c.agent_agent, [&](const std::pair<AgentId, AgentId>& p) {
    const double r = params_[p.first].radius + params_[p.second].radius - tol;
    const double dx = px_[p.first] - px_[p.second], dy = py_[p.first] - py_[p.second];
    return !(r > 0.0 && dx * dx + dy * dy < r * r);
  });
  std::erase_if(c.agent_obstacle, [&](const std::pair<AgentId, std::uint32_t>& p) {
    const double r = params_[p.first].radius - tol;
    const Vec2 q{px_[p.first], py_[p.first]};
    const Polygon& o = obstacles_[p.second];
    return !(point_in_polygon(q, o) || (r > 0.0 && dist2_point_boundary(q, o) < r * r));
  });
}

StepReport Scene::step(std::span<const Action> actions) { return step_on(actions, nullptr); }

StepReport Scene::step(std::span<const Action> actions, ThreadPool& pool) { return step_on(actions, &pool); }

StepReport Scene::step_on(std::span<const Action> actions, ThreadPool* pool) {
  StepReport rep;
  if (actions.size() != num_agents())
    throw Error("", "actions", "step() needs one action per agent");
  if (active_count_ == 0) return rep;
  const double dt = config_.dt;
  const std::size_t n = num_agents();

  // Integrate: every new pose depends on this agent's old state and command
  // only (so any partition over threads gives the same result).
  const auto integrate = [&](std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    if (status_[i] != AgentStatus::Active) continue;
    const AgentParams& p = params_[i];
    const Action& a = actions[i];
    double dx, dy, dist;
    if (p.kinematics == Kinematics::Differential) {
      const double v = clip(a.a, 0.0, p.max_speed);
      const double w = clip(a.b, -p.max_angular, p.max_angular);
      const double th0 = theta_[i];
      const double th1 = th0 + w * dt;
      if (std::abs(w) < 1e-9) {
        dx = v * dt * std::cos(th0);
        dy = v * dt * std::sin(th0);
      } else {
        // Exact unicycle arc: radius v / w, swept angle w dt.
        const double r = v / w;
        dx = r * (std::sin(th1) - std::sin(th0));
        dy = r * (std::cos(th0) - std::cos(th1));
      }
      theta_[i] = wrap_angle(th1);
      v_[i] = v;
      w_[i] = w;
      dist = v * dt;
    } else {
      // Scale the whole vector, so the direction survives the speed limit.
      double ux = std::isfinite(a.a) ? a.a : 0.0;
      double uy = std::isfinite(a.b) ? a.b : 0.0;
      const double s = std::hypot(ux, uy);  // no overflow for huge commands
      if (s > p.max_speed) {
        ux *= p.max_speed / s;
        uy *= p.max_speed / s;
      }
      dx = ux * dt;
      dy = uy * dt;
      // Unscaled, the speed is s itself (the same hypot of the same numbers).
      const double sp = s > p.max_speed ? std::hypot(ux, uy) : s;
      const double th0 = theta_[i];
      if (sp > 0.0) theta_[i] = std::atan2(uy, ux);
      v_[i] = sp;
      w_[i] = wrap_angle(theta_[i] - th0) / dt;
      dist = sp * dt;
    }
    px_[i] += dx;
    py_[i] += dy;
    vx_[i] = dx / dt;
    vy_[i] = dy / dt;
    path_length_[i] += dist;
  }
  };
  if (pool && n >= kParallelStep) pool->parallel_for(n, kIntegrateGrain, integrate);
  else integrate(0, n);
  ++steps_;
  touch();
  // Multiply rather than accumulate, so the clock does not drift.
  time_ = static_cast<double>(steps_) * dt;

  // Collisions first: an agent that touches something in the step it would
  // arrive has collided.
  Contacts c = find_contacts(config_.collision_tolerance, pool);
  if (config_.collision_tolerance > 0.0) filter_by_depth(c);
  auto collide = [&](std::size_t i, CollisionPartner::Kind kind, std::uint32_t with) {
    if (status_[i] != AgentStatus::Active) return;
    status_[i] = AgentStatus::Collided;
    hit_[i] = {kind, with};
    end_time_[i] = time_;
    v_[i] = w_[i] = vx_[i] = vy_[i] = 0.0;
    ++rep.collided;
    --active_count_;
  };
  for (const auto& [i, j] : c.agent_agent) {
    const bool ai = status_[i] == AgentStatus::Active, aj = status_[j] == AgentStatus::Active;
    if (ai) collide(i, CollisionPartner::Kind::Agent, j);
    if (aj) collide(j, CollisionPartner::Kind::Agent, i);
  }
  for (const auto& [i, k] : c.agent_obstacle) collide(i, CollisionPartner::Kind::Obstacle, k);

  const double tol2 = config_.goal_tolerance * config_.goal_tolerance;
  // Stuck when the clock reaches the limit (half a step of slack for round-off).
  const bool out_of_time = time_ >= config_.time_limit - 0.5 * dt;
  for (std::size_t i = 0; i < n; ++i) {
    if (status_[i] != AgentStatus::Active) continue;
    const double ex = px_[i] - gx_[i], ey = py_[i] - gy_[i];
    if (ex * ex + ey * ey < tol2) {
      status_[i] = AgentStatus::Arrived;
    } else if (out_of_time) {
      status_[i] = AgentStatus::Stuck;
    } else {
      continue;
    }
    (status_[i] == AgentStatus::Arrived ? rep.arrived : rep.stuck)++;
    end_time_[i] = time_;
    v_[i] = w_[i] = vx_[i] = vy_[i] = 0.0;
    --active_count_;
  }
  rep.active = static_cast<std::uint32_t>(active_count_);
  return rep;
}

std::uint64_t Scene::obstacle_hash() const {
  std::uint64_t h = 0x84222325CBF29CE4ull ^ obstacles_.size();
  for (const auto& poly : obstacles_) {
    h = (h ^ poly.size()) * 0x100000001B3ull;
    for (const Vec2& v : poly) {
      h = (h ^ std::bit_cast<std::uint64_t>(v.x)) * 0x100000001B3ull;
      h = (h ^ std::bit_cast<std::uint64_t>(v.y)) * 0x100000001B3ull;
    }
  }
  return h;
}

std::uint64_t Scene::state_hash() const {
  // FNV-1a over the bit patterns, in id order (ids are stable, so this is
  // independent of how the state was computed).
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](std::uint64_t v) {
    for (int b = 0; b < 8; ++b) {
      h ^= (v >> (8 * b)) & 0xFF;
      h *= 1099511628211ull;
    }
  };
  mix(std::bit_cast<std::uint64_t>(time_));
  mix(steps_);
  for (std::size_t i = 0; i < num_agents(); ++i) {
    for (double d : {px_[i], py_[i], theta_[i], v_[i], w_[i], vx_[i], vy_[i], path_length_[i], end_time_[i]})
      mix(std::bit_cast<std::uint64_t>(d));
    mix(static_cast<std::uint64_t>(status_[i]));
  }
  return h;
}

}  // namespace mnav
