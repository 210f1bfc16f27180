// mnav saliency: the perturbation saliency (Greydanus et al. 2018) of a
// learned policy's action and value over agent I's map and laser at time T
// (docs/saliency.md).
#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/io.hpp"
#include "mnav/core/limits.hpp"
#include "mnav/core/simulation.hpp"
#if MNAV_HAVE_POLICIES
#include "mnav/policies/observer.hpp"
#include "mnav/policies/policy_network.hpp"
#include "mnav/policies/saliency.hpp"
#endif

namespace mnav::app {

#if !MNAV_HAVE_POLICIES
int cmd_saliency(const std::vector<std::string>&) {
  throw Error("", "saliency", "this mnav was built without the policies module (MNAV_SKIP_MODULES)");
}
#else

namespace {

// The paper's mask and blur, 5 and 3 cells on an 84-cell Atari frame, as
// fractions of the side.
constexpr double kPaperSide = 84.0, kPaperSigma = 5.0, kPaperBlur = 3.0;

double positive_flag(const Args& a, const std::string& flag, double def) {
  const auto t = a.get(flag);
  if (!t) return def;
  double v = 0.0;
  if (!parse_number(*t, v) || !std::isfinite(v) || v <= 0.0)
    throw Error("", flag, "must be a finite number > 0, got '" + *t + "'");
  return v;
}

const char* status_name(AgentStatus s) {
  switch (s) {
    case AgentStatus::Active: return "active";
    case AgentStatus::Arrived: return "arrived";
    case AgentStatus::Collided: return "collided";
    case AgentStatus::Stuck: return "stuck";
    default: return "removed";
  }
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

int cmd_saliency(const std::vector<std::string>& argv) {
  Args a(argv, {},
         {"--agent", "--time", "--policy", "--seed", "--sigma", "--blur", "--laser-sigma", "--laser-blur", "--stride",
          "--out"},
         {"--param"});
  if (a.positional().size() != 1) throw Error("", "SCENARIO", "mnav saliency needs exactly one scenario file");
  if (!a.has("--agent")) throw Error("", "--agent", "required (index of the agent to explain)");
  if (!a.has("--time")) throw Error("", "--time", "required (s, the moment to explain)");
  if (!a.has("--out")) throw Error("", "--out", "required (output directory)");
  double t_req = 0.0;
  if (!parse_number(*a.get("--time"), t_req) || !std::isfinite(t_req) || t_req < 0.0)
    throw Error("", "--time", "must be a finite number of seconds >= 0, got '" + *a.get("--time") + "'");
  const double sigma_opt = positive_flag(a, "--sigma", 0.0), blur_opt = positive_flag(a, "--blur", 0.0);
  const double lsigma_opt = positive_flag(a, "--laser-sigma", 0.0), lblur_opt = positive_flag(a, "--laser-blur", 0.0);
  const auto stride = static_cast<std::uint32_t>(a.get_int("--stride", 1, 1, 4096));
  const Scenario sc = load_scenario(a.positional()[0]);
  // The scenario's own range, not the integer type's.
  const long long agent = a.get_int("--agent", 0, LLONG_MIN, LLONG_MAX);
  if (agent < 0 || agent >= static_cast<long long>(sc.agents.size()))
    throw Error(sc.source, "--agent",
                "no agent " + std::to_string(agent) + " (the scenario's agents are 0 to " +
                    std::to_string(sc.agents.size() - 1) + ")");
  const auto id = static_cast<AgentId>(agent);
  const double dt = sc.config.dt;
  const long long steps = std::llround(t_req / dt);
  if (std::fabs(static_cast<double>(steps) * dt - t_req) > 1e-9 * std::max(1.0, t_req))
    throw Error("", "--time", "must be a multiple of the time step dt = " + fmt("%g", dt) + " s, got " +
                                  fmt("%g", t_req));
  if (static_cast<double>(steps) * dt > sc.config.time_limit + 1e-9)
    throw Error("", "--time", fmt("%g", t_req) + " s is beyond the episode (time_limit " +
                                  fmt("%g", sc.config.time_limit) + " s)");

  // The policy, resolved as the simulation will (core/src/simulation.cpp):
  // --policy replaces every agent's, --param is merged into the run-level
  // one. Without --policy, agent I's own policy when it is a learned one,
  // else deepmnavigate for every agent (a benchmark scene written with a
  // geometric policy can be explained without editing it).
  auto learned = [](const std::string& t) { return t == "local-drl" || t == "deepmnavigate"; };
  RunOptions opt;
  const auto common = a.params();
  if (a.has("--seed")) opt.seed = static_cast<std::uint64_t>(a.get_int("--seed", 0, 0, static_cast<long long>(limits::kMaxSeed)));
  std::string replaced;  // the scenario's policy that deepmnavigate replaces
  std::vector<std::string> items;
  if (a.has("--policy")) {
    items = a.list("--policy");
  } else if (const PolicySpec& own = sc.agents[id].policy ? *sc.agents[id].policy : sc.policy; !learned(own.type)) {
    items = {"deepmnavigate"};
    replaced = own.type;
  }
  if (!items.empty()) {
    auto vs = policy_variants(items, "--policy");
    if (vs.size() != 1) throw Error("", "--policy", "one policy, got '" + *a.get("--policy") + "'");
    std::map<std::string, bool> declared;
    resolve_variant(vs[0], common, "--policy", &declared);
    check_common_params(common, declared, vs);
    opt.policy = vs[0].name;
    opt.params = vs[0].params;
  } else if (!common.empty()) {
    PolicyVariant v{sc.policy.type, sc.policy.type, {}};
    std::map<std::string, bool> declared;
    resolve_variant(v, common, "--param", &declared);
    check_common_params(common, declared, {v});
    opt.params = common;
  }
  PolicySpec top = sc.policy;
  if (opt.policy && *opt.policy != top.type) top = PolicySpec{*opt.policy, {}};
  for (const auto& [k, v] : opt.params) top.params[k] = v;
  auto spec_of = [&](std::size_t i) -> const PolicySpec& {
    return sc.agents[i].policy && !opt.policy ? *sc.agents[i].policy : top;
  };
  const PolicySpec spec = spec_of(id);
  if (!learned(spec.type))
    throw Error("", "--policy",
                "saliency needs a learned policy (local-drl or deepmnavigate); agent " + std::to_string(agent) +
                    " runs '" + spec.type + "'");

  Simulation sim(sc, registries(), opt);
  policies::Observer observer(spec.type, spec.params);
  const policies::PolicyNetwork net(spec.type, spec.params);
  // The observer follows the agent as its policy does: reset with the
  // agent's group (the guide's clearance uses the group's largest radius),
  // one observation per step (the laser's frame history).
  std::vector<AgentId> group;
  for (std::size_t i = 0; i < sc.agents.size(); ++i)
    if (spec_of(i) == spec) group.push_back(static_cast<AgentId>(i));
  observer.reset(sim.scene(), group);
  const AgentId me[] = {id};
  std::vector<float> raw, maps;
  auto stopped = [&](const Scene& s) {
    return Error("", "--time",
                 fmt("%g", t_req) + " s is beyond agent " + std::to_string(agent) + "'s episode: it ended at t = " +
                     fmt("%g", s.end_time(id)) + " s (" + status_name(s.status(id)) + ") and no longer acts");
  };
  for (long long k = 0; k < steps; ++k) {
    if (sim.scene().status(id) != AgentStatus::Active) throw stopped(sim.scene());
    observer.observe(sim.scene(), me, raw);
    sim.step();
  }
  const Scene& scene = sim.scene();
  if (scene.status(id) != AgentStatus::Active) throw stopped(scene);
  observer.observe(scene, me, raw, &maps);

  const std::size_t beams = observer.laser_beams(), frames = observer.laser_frames(), scan = beams * frames;
  const std::uint32_t cells = observer.map_cells(), channels = observer.map_channels();
  const std::vector<float> base = net.evaluate(raw, maps, 1);

  policies::SaliencyOptions mo;
  mo.sigma = sigma_opt > 0.0 ? sigma_opt : kPaperSigma * cells / kPaperSide;
  mo.blur = blur_opt > 0.0 ? blur_opt : kPaperBlur * cells / kPaperSide;
  mo.stride = stride;
  policies::Saliency map_s;
  if (cells > 0) {
    // f(maps): the network on this observation's vector with each map.
    const auto f = [&](std::span<const float> in, std::size_t n) {
      std::vector<float> r(n * raw.size());
      for (std::size_t k = 0; k < n; ++k)
        std::copy(raw.begin(), raw.end(), r.begin() + static_cast<std::ptrdiff_t>(k * raw.size()));
      return net.evaluate(r, in, n);
    };
    map_s = policies::map_saliency(f, maps, channels, cells, cells, mo);
  }
  policies::SaliencyOptions lo;
  lo.sigma = lsigma_opt > 0.0 ? lsigma_opt : kPaperSigma * static_cast<double>(beams) / kPaperSide;
  lo.blur = lblur_opt > 0.0 ? lblur_opt : kPaperBlur * static_cast<double>(beams) / kPaperSide;
  // f(frames first..first+count): the observation with those frames replaced.
  auto laser_saliency = [&](std::size_t first, std::size_t count) {
    const auto f = [&](std::span<const float> in, std::size_t n) {
      std::vector<float> r(n * raw.size()), m(n * maps.size());
      for (std::size_t k = 0; k < n; ++k) {
        auto row = r.begin() + static_cast<std::ptrdiff_t>(k * raw.size());
        std::copy(raw.begin(), raw.end(), row);
        std::copy_n(in.begin() + static_cast<std::ptrdiff_t>(k * count * beams), count * beams,
                    row + static_cast<std::ptrdiff_t>(first * beams));
        std::copy(maps.begin(), maps.end(), m.begin() + static_cast<std::ptrdiff_t>(k * maps.size()));
      }
      return net.evaluate(r, m, n);
    };
    return policies::signal_saliency(
        f, std::span<const float>(raw).subspan(first * beams, count * beams), static_cast<std::uint32_t>(count),
        static_cast<std::uint32_t>(beams), lo);
  };
  std::vector<policies::Saliency> laser_s;
  for (std::size_t fr = 0; fr < frames; ++fr) laser_s.push_back(laser_saliency(fr, 1));
  laser_s.push_back(laser_saliency(0, frames));

  // ---- outputs ------------------------------------------------------------
  const double extent = observer.map_extent();
  const bool local = observer.map_local();
  const Vec2 p = scene.position(id);
  const double th = scene.theta()[id];
  auto cell_xy = [&](std::uint32_t r, std::uint32_t c) {
    const double x = -extent / 2 + (c + 0.5) * extent / cells, y = extent / 2 - (r + 0.5) * extent / cells;
    if (!local) return std::pair{Vec2{x, y}, Vec2{x, y}};
    const Vec2 world{p.x + std::cos(th) * x - std::sin(th) * y, p.y + std::sin(th) * x + std::cos(th) * y};
    return std::pair{Vec2{x, y}, world};
  };
  char buf[320];
  std::string map_csv = "row,col,x,y,world_x,world_y,code,v,w,action,value\n";
  double map_action_total = 0.0, map_value_total = 0.0;
  std::vector<double> fig_action, fig_value;
  for (std::size_t ai = 0; ai < map_s.rows.size(); ++ai)
    for (std::size_t bi = 0; bi < map_s.cols.size(); ++bi) {
      const std::uint32_t r = map_s.rows[ai], c = map_s.cols[bi];
      const auto [m, w] = cell_xy(r, c);
      const double sv = map_s.at(ai, bi, 0), sw = map_s.at(ai, bi, 1), sval = map_s.at(ai, bi, 2);
      std::snprintf(buf, sizeof buf, "%u,%u,%.6g,%.6g,%.6g,%.6g,%g,%.9g,%.9g,%.9g,%.9g\n", r, c, m.x, m.y, w.x, w.y,
                    static_cast<double>(maps[std::size_t{r} * cells + c]), sv, sw, sv + sw, sval);
      map_csv += buf;
      map_action_total += sv + sw;
      map_value_total += sval;
      fig_action.push_back(sv + sw);
      fig_value.push_back(sval);
    }
  std::string laser_csv = "beam,angle";
  for (std::size_t fr = 0; fr < frames; ++fr) laser_csv += ",range_" + std::to_string(fr);
  for (std::size_t fr = 0; fr < frames; ++fr)
    laser_csv += ",action_" + std::to_string(fr) + ",value_" + std::to_string(fr);
  laser_csv += ",action_all,value_all\n";
  const double fov = observer.laser_fov(), range = observer.laser_range();
  std::vector<double> angle(beams), newest(beams), fig_laser(beams);
  for (std::size_t b = 0; b < beams; ++b) {
    angle[b] = beams == 1 ? 0.0 : -fov / 2 + static_cast<double>(b) * fov / static_cast<double>(beams - 1);
    std::snprintf(buf, sizeof buf, "%zu,%.9g", b, angle[b]);
    laser_csv += buf;
    for (std::size_t fr = 0; fr < frames; ++fr) {
      std::snprintf(buf, sizeof buf, ",%.6g", static_cast<double>(raw[fr * beams + b]) * range);
      laser_csv += buf;
    }
    for (const auto& s : laser_s) {
      std::snprintf(buf, sizeof buf, ",%.9g,%.9g", s.at(0, b, 0) + s.at(0, b, 1), s.at(0, b, 2));
      laser_csv += buf;
    }
    laser_csv += '\n';
    newest[b] = static_cast<double>(raw[(frames - 1) * beams + b]) * range;
    fig_laser[b] = laser_s.back().at(0, b, 0) + laser_s.back().at(0, b, 1);
  }

  using nlohmann::ordered_json;
  ordered_json j;
  j["scenario"] = sc.name;
  j["file"] = sc.source;
  j["policy"] = {{"type", spec.type}, {"params", spec.params}};
  if (!replaced.empty()) j["policy"]["replaces"] = replaced;
  j["seed"] = sim.seed();
  j["agent"] = agent;
  j["time"] = scene.time();
  j["step"] = steps;
  const AgentParams& ap = scene.params(id);
  j["state"] = {{"x", p.x},         {"y", p.y},           {"theta", th},
                {"v", scene.v()[id]}, {"w", scene.w()[id]}, {"goal", {scene.goal(id).x, scene.goal(id).y}},
                {"radius", ap.radius}};
  // The other agents now, for reading the map's saliency (which robot a
  // cell of code 2 is): world pose, status, and where they lie in this
  // agent's frame (ahead = +x, left = +y).
  ordered_json others = ordered_json::array();
  for (AgentId o = 0; o < scene.num_agents(); ++o) {
    if (o == id || scene.status(o) == AgentStatus::Removed) continue;
    const Vec2 q = scene.position(o), d = q - p;
    others.push_back({{"agent", o},
                      {"x", q.x},
                      {"y", q.y},
                      {"theta", scene.theta()[o]},
                      {"radius", scene.radius(o)},
                      {"status", std::string(status_name(scene.status(o)))},
                      {"ahead", std::cos(th) * d.x + std::sin(th) * d.y},
                      {"left", -std::sin(th) * d.x + std::cos(th) * d.y}});
  }
  j["others"] = others;
  j["observation"] = {{"goal_distance", raw[scan]}, {"goal_bearing", raw[scan + 1]}, {"speed", raw[scan + 2]},
                      {"turn_rate", raw[scan + 3]}};
  j["outputs"] = {
      {"what", "the actor's deterministic mean (v in (0, 1) by sigmoid, w in (-1, 1) by tanh, before scaling by "
               "the robot's limits, the guard, the goal approach and the recovery) and the critic's value"},
      {"mean_v", base[0]},
      {"mean_w", base[1]},
      {"value", base[2]}};
  j["definition"] =
      "S(i,j) = 1/2 (f(I) - f(phi(I,i,j)))^2 per output, phi = I + M(i,j) (A(I) - I), M a Gaussian of peak 1 and "
      "std-dev sigma centred at (i,j), A the blur of I by a Gaussian of std-dev blur (normalised at the border); "
      "action = S_v + S_w, value = S_value (Greydanus et al. 2018)";
  if (cells > 0)
    j["map"] = {{"encoder", local ? "local-map" : "global-map"},
                {"cells", cells},
                {"channels", channels},
                {"extent", extent},
                {"sigma", mo.sigma},
                {"blur", mo.blur},
                {"stride", stride},
                {"total_action", map_action_total},
                {"total_value", map_value_total},
                {"max_action", fig_action.empty() ? 0.0 : *std::max_element(fig_action.begin(), fig_action.end())},
                {"max_value", fig_value.empty() ? 0.0 : *std::max_element(fig_value.begin(), fig_value.end())}};
  double la = 0.0, lv = 0.0;
  for (std::size_t b = 0; b < beams; ++b) la += fig_laser[b], lv += laser_s.back().at(0, b, 2);
  j["laser"] = {{"beams", beams}, {"frames", frames},     {"fov", fov},
                {"range", range}, {"sigma", lo.sigma},    {"blur", lo.blur},
                {"total_action_all", la}, {"total_value_all", lv}};

  SaliencyFigure fig;
  std::snprintf(buf, sizeof buf, "%s | %s | agent %lld | t = %.1f s | mean v %.3f w %.3f | value %.2f", sc.name.c_str(),
                spec.type.c_str(), agent, scene.time(), static_cast<double>(base[0]), static_cast<double>(base[1]),
                static_cast<double>(base[2]));
  fig.title = buf;
  fig.cells = cells;
  fig.local = local;
  fig.codes.resize(std::size_t{cells} * cells);
  for (std::size_t k = 0; k < fig.codes.size(); ++k) fig.codes[k] = static_cast<int>(maps[k]);
  fig.rows = map_s.rows;
  fig.cols = map_s.cols;
  fig.stride = stride;
  fig.action = fig_action;
  fig.value = fig_value;
  fig.beam_angle = angle;
  fig.beam_range = newest;
  fig.beam_action = fig_laser;
  fig.range = range;

  const std::string dir = *a.get("--out");
  OutputFiles files;
  files.make_dir(dir, "--out");
  if (cells > 0) files.add(dir + "/map_saliency.csv", map_csv);
  files.add(dir + "/laser_saliency.csv", laser_csv);
  files.add(dir + "/saliency.json", j.dump(2) + "\n");
  files.add(dir + "/saliency.png", renderer().saliency_png(fig));
  files.commit();
  if (!replaced.empty())
    std::printf("the scenario's policy '%s' is not learned: deepmnavigate drives every agent\n", replaced.c_str());
  std::printf("agent %lld at t = %.2f s: mean (v, w) = (%.4f, %.4f), value %.4f; %s/%ssaliency.json, saliency.png\n",
              agent, scene.time(), static_cast<double>(base[0]), static_cast<double>(base[1]),
              static_cast<double>(base[2]), dir.c_str(),
              cells > 0 ? "map_saliency.csv, laser_saliency.csv, " : "laser_saliency.csv, ");
  return 0;
}

#endif

}  // namespace mnav::app
