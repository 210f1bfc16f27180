// The `nh-orca` policy (Alonso-Mora et al. 2013): ORCA over holonomic
// velocities that a differential robot can track with bounded error.
//
// Tracking model (paper, section 4). From heading theta, a holonomic
// velocity u = V (cos(theta + phi), sin(theta + phi)) is tracked by an arc of
// constant (v, w) that reaches the heading theta + phi after
// T_eff = max(T, |phi| / w_max) (w = phi / T_eff), followed by a straight
// line at speed V. The forward speed that minimises the error at the end of
// the arc is v = V (phi/2) / tan(phi/2). For unit V, let e1(phi) be the
// largest distance between the holonomic point t u / V and the robot over
// the arc (afterwards it is constant). The error scales with V, so u is
// trackable with error <= epsilon iff V <= epsilon / e1(phi) (and V <= v_max).
// e1 is a 1-D maximisation over t, done with NLopt from the best point of a
// coarse grid, because the error along the arc is not monotone in general.
#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "mnav/baselines/orca.hpp"
#include "mnav/core/parallel.hpp"
#include "orca_engine.hpp"

namespace mnav::baselines {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kGrain = 64;  // agents per range of the act phase

// v / V for the error-minimising arc: (phi/2) cot(phi/2), 1 at phi = 0.
double arc_speed_ratio(double phi) {
  const double h = 0.5 * std::abs(phi);
  return h < 1e-8 ? 1.0 : h / std::tan(h);
}

struct ArcModel {
  double phi, omega, v;  // heading change, turn rate, forward speed (for V = 1)
  double error(double t) const {
    double nx, ny;
    if (std::abs(omega) < 1e-12) {
      nx = v * t;
      ny = 0.0;
    } else {
      nx = v / omega * std::sin(omega * t);
      ny = v / omega * (1.0 - std::cos(omega * t));
    }
    const double hx = t * std::cos(phi), hy = t * std::sin(phi);
    return std::hypot(hx - nx, hy - ny);
  }
};

// Largest tracking error over the manoeuvre for unit holonomic speed.
double max_unit_error(double phi, double w_max, double T) {
  phi = std::abs(wrap_angle(phi));
  if (phi < 1e-12) return 0.0;
  const double t_eff = std::max(T, phi / w_max);
  const ArcModel m{phi, phi / t_eff, arc_speed_ratio(phi)};
  // Coarse grid for the basin, then a bounded local refinement.
  constexpr int kGrid = 32;
  double best_t = t_eff, best = m.error(t_eff);
  for (int k = 1; k < kGrid; ++k) {
    const double t = t_eff * k / kGrid;
    const double e = m.error(t);
    if (e > best) best = e, best_t = t;
  }
  nlopt::opt opt(nlopt::LN_COBYLA, 1);
  opt.set_lower_bounds(std::vector<double>{0.0});
  opt.set_upper_bounds(std::vector<double>{t_eff});
  opt.set_xtol_abs(1e-9 * t_eff);
  opt.set_maxeval(200);
  opt.set_max_objective(
      [](const std::vector<double>& x, std::vector<double>&, void* data) {
        const double e = static_cast<const ArcModel*>(data)->error(x[0]);
        return std::isfinite(e) ? e : 0.0;  // COBYLA does not stop on NaN
      },
      const_cast<ArcModel*>(&m));
  opt.set_initial_step(std::vector<double>{t_eff / kGrid});
  std::vector<double> x{best_t};
  double f = best;
  try {
    opt.optimize(x, f);
  } catch (const std::exception&) {
    // Round-off stop: keep the grid value.
  }
  return std::max(best, f);
}

// Largest t with t * dir/|dir| inside every half-plane (which contain the origin).
double ray_extent(std::span<const OrcaLine> lines, Vec2 dir) {
  const double l = norm(dir);
  if (l <= 0.0) return 0.0;
  const Vec2 d = dir / l;
  double t = std::numeric_limits<double>::infinity();
  for (const OrcaLine& L : lines) {
    const double c = cross(L.direction, d);
    if (c < 0.0) t = std::min(t, std::max(0.0, cross(L.direction, L.point) / c));
  }
  return t;
}

// Displacement of one integrator step with (v, w) from heading th (exact arc).
Vec2 arc_displacement(const Action& a, double th, double dt) {
  const double v = a.a, om = a.b;
  if (std::abs(om) < 1e-9) return Vec2{std::cos(th), std::sin(th)} * (v * dt);
  const double th1 = th + om * dt;
  return Vec2{std::sin(th1) - std::sin(th), std::cos(th) - std::cos(th1)} * (v / om);
}

}  // namespace

double nh_max_tracking_speed(double phi, double v_max, double w_max, double epsilon, double T) {
  const double e1 = max_unit_error(phi, w_max, T);
  return e1 <= epsilon / v_max ? v_max : epsilon / e1;
}

std::vector<Vec2> nh_trackable_polygon(double v_max, double w_max, double epsilon, double T, int sides) {
  // Boundary samples in every direction (phi = 0 first), then their convex
  // hull (Andrew's monotone chain).
  std::vector<Vec2> pts;
  for (int k = 0; k < sides; ++k) {
    const double phi = wrap_angle(2.0 * kPi * k / sides);
    const double r = nh_max_tracking_speed(phi, v_max, w_max, epsilon, T);
    pts.push_back({r * std::cos(phi), r * std::sin(phi)});
  }
  std::sort(pts.begin(), pts.end(), [](Vec2 a, Vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  std::vector<Vec2> hull(2 * pts.size());
  std::size_t h = 0;
  for (std::size_t pass = 0; pass < 2; ++pass) {
    const std::size_t floor = h;
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const Vec2 p = pass == 0 ? pts[k] : pts[pts.size() - 1 - k];
      while (h >= floor + 2 && cross(hull[h - 1] - hull[h - 2], p - hull[h - 2]) <= 0.0) --h;
      hull[h++] = p;
    }
    --h;  // the last point starts the other chain
  }
  hull.resize(h);

  // The trackable set is star-shaped but not convex, so the hull may leave
  // it between samples: shrink uniformly until the densely sampled boundary
  // lies inside.
  double scale = 1.0;
  constexpr int kSub = 16;
  for (std::size_t k = 0; k < hull.size(); ++k) {
    const Vec2 a = hull[k], b = hull[(k + 1) % hull.size()];
    for (int j = 0; j < kSub; ++j) {
      const Vec2 q = a + (b - a) * (static_cast<double>(j) / kSub);
      const double r = norm(q);
      if (r <= 0.0) continue;
      const double lim = nh_max_tracking_speed(std::atan2(q.y, q.x), v_max, w_max, epsilon, T);
      scale = std::min(scale, lim / r);
    }
  }
  for (Vec2& p : hull) p = p * (scale * (1.0 - 1e-9));
  return hull;
}

Action nh_tracking_control(Vec2 u, double theta, double v_max, double w_max, double T) {
  const double speed = norm(u);
  if (speed <= 0.0) return Action::unicycle(0.0, 0.0);
  const double phi = wrap_angle(std::atan2(u.y, u.x) - theta);
  const double w = std::clamp(phi / T, -w_max, w_max);
  const double v = std::clamp(speed * arc_speed_ratio(phi), 0.0, v_max);
  return Action::unicycle(v, w);
}

// ---- the policy -------------------------------------------------------------

NhOrcaOptions NhOrcaOptions::from(const Params& p) {
  NhOrcaOptions o;
  o.orca = OrcaOptions::from(p);
  o.tracking_error = p.get_double("tracking_error");
  o.tracking_time = p.get_double("tracking_time");
  o.polygon_sides = p.get_int("polygon_sides");
  return o;
}

std::vector<ParamSpec> NhOrcaPolicy::params() {
  const NhOrcaOptions d;
  std::vector<ParamSpec> s = OrcaPolicy::params();
  for (ParamSpec& p : s)
    if (p.name == "step_guard") p.default_value = d.orca.step_guard;  // on for nh-orca
    else if (p.name == "stall_perturbation") p.default_value = d.orca.stall_perturbation;  // likewise
  s.push_back(ParamSpec::real("tracking_error", d.tracking_error, 1e-4, 10.0, "m",
                              "epsilon: max distance between robot and holonomic trajectory; added to the radius"));
  s.push_back(ParamSpec::real("tracking_time", d.tracking_time, 1e-3, 100.0, "s",
                              "T: time to reach the holonomic heading (at least dt is used)"));
  s.push_back(ParamSpec::integer("polygon_sides", d.polygon_sides, 8, 256,
                                 "directions sampled for the trackable-velocity polygon"));
  return s;
}

struct NhOrcaPolicy::Impl {
  explicit Impl(const NhOrcaOptions& o) : opt(o), engine(o.orca) {}
  NhOrcaOptions opt;
  detail::OrcaEngine engine;
  double dt = -1.0;
  // Trackable polygons per (v_max, w_max), robot frame; built on first use.
  std::map<std::pair<double, double>, std::vector<Vec2>> polygons;
  // Per agent of the scene: the polygon to use (null for holonomic agents).
  std::vector<const std::vector<Vec2>*> agent_polygon;

  double T() const { return std::max(opt.tracking_time, dt); }

  void setup(const Scene& s, std::span<const AgentId> group) {
    if (dt != s.config().dt) polygons.clear();
    dt = s.config().dt;
    agent_polygon.assign(s.num_agents(), nullptr);
    for (AgentId i : group) {
      const AgentParams& p = s.params(i);
      if (p.kinematics != Kinematics::Differential) continue;
      auto key = std::make_pair(p.max_speed, p.max_angular);
      auto it = polygons.find(key);
      if (it == polygons.end())
        it = polygons
                 .emplace(key, nh_trackable_polygon(p.max_speed, p.max_angular, opt.tracking_error, T(),
                                                    static_cast<int>(opt.polygon_sides)))
                 .first;
      agent_polygon[i] = &it->second;
    }
  }
};

NhOrcaPolicy::NhOrcaPolicy(const Params& p) : NhOrcaPolicy(NhOrcaOptions::from(p)) {}
NhOrcaPolicy::NhOrcaPolicy(const NhOrcaOptions& o) : impl_(std::make_unique<Impl>(o)) {}
NhOrcaPolicy::~NhOrcaPolicy() = default;

void NhOrcaPolicy::reset(const Scene& scene, std::span<const AgentId> agents, std::uint64_t) {
  impl_->engine.reset(scene, agents);
  impl_->setup(scene, agents);
}

void NhOrcaPolicy::on_change(const Scene& scene, std::span<const AgentId> agents, const SceneChange&) {
  impl_->engine.reset(scene, agents);  // no state between steps but these
  impl_->setup(scene, agents);
}

void NhOrcaPolicy::act(const StepContext& ctx, std::span<const AgentId> agents, std::span<Action> actions) {
  const Scene& s = ctx.scene;
  Impl& im = *impl_;
  if (im.agent_polygon.size() != s.num_agents() || im.dt != s.config().dt) im.setup(s, agents);
  im.engine.prepare(s, agents);
  const double eps = im.opt.tracking_error;
  const double T = im.T();
  // Ranges of kGrain agents to whichever thread is free; each command
  // depends on the state alone, never on the thread.
  ctx.pool.parallel_for(agents.size(), kGrain, [&](std::size_t b, std::size_t e) {
    detail::OrcaEngine::Scratch w;
    std::vector<OrcaLine> hard;
    for (std::size_t k = b; k < e; ++k) {
      const AgentId i = agents[k];
      if (s.status(i) != AgentStatus::Active) {
        actions[k] = Action{};
        continue;
      }
      const AgentParams& p = s.params(i);
      const Vec2 pref = im.engine.preferred(s, i, ctx.seed, w);
      const std::vector<Vec2>* poly = im.agent_polygon[i];
      if (!poly) {  // holonomic: plain ORCA
        actions[k] = Action::velocity(im.engine.solve(s, i, pref, 0.0, p.max_speed, {}, w).velocity);
        continue;
      }
      // The trackable polygon rotated into the world frame: CCW edges, so
      // the interior is on each edge's left, as OrcaLine wants.
      const double th = s.theta()[i], c = std::cos(th), sn = std::sin(th);
      hard.clear();
      for (std::size_t m = 0; m < poly->size(); ++m) {
        const Vec2 a = (*poly)[m], bb = (*poly)[(m + 1) % poly->size()];
        const Vec2 wa{c * a.x - sn * a.y, sn * a.x + c * a.y};
        const Vec2 wb{c * bb.x - sn * bb.y, sn * bb.x + c * bb.y};
        hard.push_back({wa, (wb - wa) / norm(wb - wa)});
      }
      // Preferred velocity clipped radially to the trackable set: toward the
      // goal at the largest speed the robot can track in that direction. Left
      // unclipped, the closest trackable point to a goal abeam is a fast
      // forward velocity, and the robot orbits its goal instead of turning.
      const double reach = ray_extent(hard, pref);
      const double pl = norm(pref);
      const Vec2 pref_nh = pl > reach ? pref * (reach / pl) : pref;
      const Vec2 u = im.engine.solve(s, i, pref_nh, eps, p.max_speed, hard, w).velocity;
      Action a = nh_tracking_control(u, th, p.max_speed, p.max_angular, T);
      if (im.opt.orca.step_guard) a.a *= im.engine.step_scale(s, i, arc_displacement(a, th, s.config().dt), w);
      actions[k] = a;
    }
  });
}

}  // namespace mnav::baselines
