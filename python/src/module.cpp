// _mnav: the library from Python (docs/python.md). Scenarios,
// the simulation with its live changes, scene state as numpy views,
// metrics, the registries and plugins, the episode runner.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>
#include <limits>
#include <unordered_map>

#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "mnav/baselines/baselines.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"
#include "mnav/core/io.hpp"
#include "mnav/core/metrics.hpp"
#include "mnav/core/plugin_loader.hpp"
#include "mnav/core/policy.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/maps/maps.hpp"
#include "mnav/policies/policies.hpp"
#include "mnav/render/render.hpp"
#include "mnav/sensors/sensors.hpp"

namespace mnav::python {

Registries& registries() {
  static Registries* reg = [] {
    auto* r = new Registries;  // lives as long as the process: plugins' code stays mapped
    baselines::register_baselines(*r);
    sensors::register_sensors(*r);
    maps::register_maps(*r);
    policies::register_policies(*r);
    return r;
  }();
  static bool plugin_path_loaded = false;
  if (!plugin_path_loaded) {
    plugin_path_loaded = true;  // once, even when it fails (the error is reported then)
    if (const char* env = std::getenv("MNAV_PLUGIN_PATH")) load_plugin_path(env, *reg);
  }
  return *reg;
}

std::string param_text(const py::handle& v, const std::string& field) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  if (py::isinstance<py::float_>(v)) {
    const double d = v.cast<double>();
    if (!std::isfinite(d)) return py::str(v).cast<std::string>();  // refused by the parser, naming the field
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", d);
    return buf;
  }
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  // numpy scalars and other numbers: through their Python value.
  if (py::hasattr(v, "item")) return param_text(v.attr("item")(), field);
  throw Error("", field, "expected a bool, int, float or str, got " +
                             py::str(py::type::handle_of(v).attr("__name__")).cast<std::string>());
}

std::map<std::string, std::string> param_texts(const py::object& dict, const std::string& field) {
  std::map<std::string, std::string> out;
  if (dict.is_none()) return out;
  if (!py::isinstance<py::dict>(dict)) throw Error("", field, "expected a dict of parameter values");
  for (auto [k, v] : dict.cast<py::dict>()) {
    const std::string key = py::str(k).cast<std::string>();
    out[key] = param_text(v, field + "." + key);
  }
  return out;
}

PolicySpec policy_spec(const py::object& policy, const py::object& params, const std::string& field) {
  PolicySpec spec;
  if (py::isinstance<PolicySpec>(policy)) {
    spec = policy.cast<PolicySpec>();
  } else {
    // NAME or NAME:K=V[:K=V], as on the command line.
    const std::string text = py::str(policy).cast<std::string>();
    std::size_t pos = text.find(':');
    spec.type = text.substr(0, pos);
    while (pos != std::string::npos) {
      const std::size_t next = text.find(':', pos + 1);
      const std::string item = text.substr(pos + 1, next == std::string::npos ? std::string::npos : next - pos - 1);
      const std::size_t eq = item.find('=');
      if (eq == std::string::npos || eq == 0)
        throw Error("", field, "'" + text + "': expected NAME or NAME:KEY=VALUE[:KEY=VALUE...]");
      spec.params[item.substr(0, eq)] = item.substr(eq + 1);
      pos = next;
    }
    if (spec.type.empty()) throw Error("", field, "empty policy name");
  }
  for (const auto& [k, v] : param_texts(params, "params")) spec.params.emplace(k, v);
  return spec;
}

namespace {
// Scenes whose owner is running a call, and the thread running it; read and
// written only with the GIL held.
std::unordered_map<const Scene*, unsigned long>& busy_scenes() {
  static std::unordered_map<const Scene*, unsigned long> s;
  return s;
}
}  // namespace

BusyScope::BusyScope(bool& flag, const Scene* scene)
    : flag_(flag), was_(flag), scene_(scene), inserted_(false) {
  if (scene_) inserted_ = busy_scenes().emplace(scene_, PyThread_get_thread_ident()).second;
  flag_ = true;
}
BusyScope::~BusyScope() {
  flag_ = was_;
  if (inserted_) busy_scenes().erase(scene_);
}

const Scene& scene_idle(const Scene& s) {
  const auto it = busy_scenes().find(&s);
  if (it != busy_scenes().end() && it->second != PyThread_get_thread_ident())
    throw Error("", "Scene", "in use by another thread (its simulation or environment is running; one call at a time)");
  return s;
}

py::object ViewGuard::token(const py::object& owner) {
  if (views_alive()) return token_ref();
  py::object t = py::cast(ViewToken{owner});
  token_ref = py::weakref(t);
  return t;
}

bool ViewGuard::views_alive() const { return token_ref && !token_ref.is_none() && !token_ref().is_none(); }

void ViewGuard::check_no_views(const std::string& what, const std::string& why) const {
  if (views_alive())
    throw py::value_error(what + ": numpy views of the scene state (state()) are still alive, and " + why +
                          "; delete them or keep copies (numpy.array(view))");
}

py::dict state_views(const Scene& s, const py::object& token) {
  const py::ssize_t n = static_cast<py::ssize_t>(s.num_agents());
  auto ro = [](py::array a) {
    a.attr("setflags")(py::arg("write") = false);
    return a;
  };
  auto view = [&](std::span<const double> v) {
    return ro(py::array_t<double>({n}, {static_cast<py::ssize_t>(sizeof(double))}, v.data(), token));
  };
  py::dict d;
  d["x"] = view(s.px());
  d["y"] = view(s.py());
  d["theta"] = view(s.theta());
  d["v"] = view(s.v());
  d["w"] = view(s.w());
  d["vx"] = view(s.vx());
  d["vy"] = view(s.vy());
  d["goal_x"] = view(s.goal_x());
  d["goal_y"] = view(s.goal_y());
  static_assert(sizeof(AgentStatus) == 1);
  d["status"] = ro(py::array_t<std::uint8_t>({n}, {py::ssize_t{1}},
                                             reinterpret_cast<const std::uint8_t*>(s.status().data()), token));
  return d;
}

Vec2 to_vec2(const py::handle& h, const std::string& field) {
  try {
    auto seq = h.cast<std::vector<double>>();
    if (seq.size() == 2) return {seq[0], seq[1]};
  } catch (const py::cast_error&) {
  }
  throw Error("", field, "expected a point (x, y)");
}

py::tuple from_vec2(Vec2 v) { return py::make_tuple(v.x, v.y); }

AgentId agent_id(const py::handle& h, const std::string& field) {
  // Python ints and anything with __index__ (numpy integers), not bool or float.
  if (!py::isinstance<py::bool_>(h) && PyIndex_Check(h.ptr())) {
    const py::int_ v = py::reinterpret_steal<py::int_>(PyNumber_Index(h.ptr()));
    if (v && v >= py::int_(0) && v < py::int_(std::numeric_limits<AgentId>::max()))
      return static_cast<AgentId>(v.cast<unsigned long long>());
    PyErr_Clear();
    throw Error("", field, "no agent " + py::repr(h).cast<std::string>() + " (an id is an integer >= 0)");
  }
  throw Error("", field, "expected an agent id (an integer >= 0), got " +
                             py::str(py::type::handle_of(h).attr("__name__")).cast<std::string>());
}

namespace {

AgentId checked(const Scene& s, const py::handle& h) {
  scene_idle(s);
  const AgentId i = agent_id(h, "agent");
  if (i >= s.num_agents())
    throw Error("", "agent", "no agent " + std::to_string(i) + " (the scene has " + std::to_string(s.num_agents()) + ")");
  return i;
}

std::optional<AgentId> optional_agent(const Scene& s, const py::handle& h) {
  if (h.is_none()) return std::nullopt;
  return checked(s, h);
}

std::vector<Vec2> to_points(const py::handle& h, const std::string& field) {
  std::vector<Vec2> pts;
  std::size_t k = 0;
  for (auto p : h) pts.push_back(to_vec2(p, field + "[" + std::to_string(k++) + "]"));
  return pts;
}

py::dict metrics_dict(const Metrics& m) {
  py::dict d;
  d["agents"] = m.agents;
  d["steps"] = m.steps;
  d["success_rate"] = m.success_rate;
  d["collision_rate"] = m.collision_rate;
  d["stuck_rate"] = m.stuck_rate;
  d["extra_time"] = m.extra_time;
  d["average_speed"] = m.average_speed;
  d["makespan"] = m.makespan;
  d["sim_time"] = m.sim_time;
  return d;
}

py::array_t<std::uint8_t> frame_array(const Scene& scene, int width, int height) {
  auto rgb = render_frame(scene, width, height);
  py::array_t<std::uint8_t> a({height, width, 3});
  std::memcpy(a.mutable_data(), rgb.data(), rgb.size());
  return a;
}

py::list param_specs(const std::vector<ParamSpec>& specs) {
  py::list out;
  for (const auto& p : specs) {
    py::dict d;
    d["name"] = p.name;
    d["type"] = to_string(p.type);
    d["default"] = std::visit([](const auto& v) { return py::cast(v); }, p.default_value);
    if (p.type == ParamType::Int || p.type == ParamType::Double) {
      d["min"] = p.min;
      d["max"] = p.max;
    }
    d["unit"] = p.unit;
    d["description"] = p.description;
    if (!p.choices.empty()) d["choices"] = p.choices;
    out.append(d);
  }
  return out;
}

template <class T>
py::list entries(const Registry<T>& r) {
  py::list out;
  for (const auto* e : r.entries()) {
    py::dict d;
    d["name"] = e->name;
    d["description"] = e->description;
    d["origin"] = e->origin;
    d["params"] = param_specs(e->params);
    out.append(d);
  }
  return out;
}

}  // namespace

void bind_scene(py::module_& m) {
  // Every call first checks that the scene's owner is not running in another
  // thread (scene_idle): a read during a step would race with its writes.
  py::class_<Scene>(m, "Scene",
                    "A scene's state (owned by a Simulation or Environment; valid while its owner lives).")
      .def_property_readonly("num_agents", [](const Scene& s) { return scene_idle(s).num_agents(); })
      .def_property_readonly("time", [](const Scene& s) { return scene_idle(s).time(); })
      .def_property_readonly("steps", [](const Scene& s) { return scene_idle(s).steps(); })
      .def_property_readonly("done", [](const Scene& s) { return scene_idle(s).done(); })
      .def_property_readonly("active_count", [](const Scene& s) { return scene_idle(s).active_count(); })
      .def_property_readonly("dt", [](const Scene& s) { return scene_idle(s).config().dt; })
      .def_property_readonly("time_limit", [](const Scene& s) { return scene_idle(s).config().time_limit; })
      .def_property_readonly("obstacles", [](const Scene& s) {
        py::list out;
        for (const auto& o : scene_idle(s).obstacles()) {
          py::list poly;
          for (const auto& v : o) poly.append(from_vec2(v));
          out.append(poly);
        }
        return out;
      })
      .def("positions", [](const Scene& s) {
        scene_idle(s);
        py::array_t<double> a({static_cast<py::ssize_t>(s.num_agents()), py::ssize_t{2}});
        auto r = a.mutable_unchecked<2>();
        for (AgentId i = 0; i < s.num_agents(); ++i) { r(i, 0) = s.px()[i]; r(i, 1) = s.py()[i]; }
        return a;
      }, "(n, 2) positions, m (a copy: x and y are stored apart)")
      .def("radius", [](const Scene& s, py::object i) { return s.radius(checked(s, i)); }, py::arg("agent"))
      .def("params", [](const Scene& s, py::object i) { return s.params(checked(s, i)); }, py::arg("agent"))
      .def("status_name", [](const Scene& s, py::object i) {
        return std::string(to_string(s.status(checked(s, i))));
      }, py::arg("agent"))
      .def("path_length", [](const Scene& s, py::object i) { return s.path_length(checked(s, i)); }, py::arg("agent"))
      .def("end_time", [](const Scene& s, py::object i) { return s.end_time(checked(s, i)); }, py::arg("agent"))
      .def("state_hash", [](const Scene& s) { return scene_idle(s).state_hash(); })
      .def("contacts", [](const Scene& s) {
        const auto c = scene_idle(s).contacts();
        return py::make_tuple(c.agent_agent, c.agent_obstacle);
      }, "(agent-agent pairs, agent-obstacle pairs) touching now")
      .def("agents_within", [](const Scene& s, py::object p, double r, py::object ex) {
        return scene_idle(s).agents_within(to_vec2(p, "point"), r, optional_agent(s, ex));
      }, py::arg("point"), py::arg("radius"), py::arg("exclude") = py::none())
      .def("nearest_agents", [](const Scene& s, py::object p, std::size_t k, py::object ex) {
        return scene_idle(s).nearest_agents(to_vec2(p, "point"), k, optional_agent(s, ex));
      }, py::arg("point"), py::arg("k"), py::arg("exclude") = py::none())
      .def("ray_cast", [](const Scene& s, py::object o, py::object d, double range, py::object ex) {
        const auto h = scene_idle(s).ray_cast(to_vec2(o, "origin"), to_vec2(d, "direction"), range, optional_agent(s, ex));
        const char* kind = h.kind == Scene::RayHit::Kind::Agent ? "agent"
                           : h.kind == Scene::RayHit::Kind::Obstacle ? "obstacle" : "none";
        return py::make_tuple(kind, h.index, h.distance);
      }, py::arg("origin"), py::arg("direction"), py::arg("max_range"), py::arg("exclude") = py::none(),
         "('agent' | 'obstacle' | 'none', index, distance)")
      .def("render", [](const Scene& s, int width, int height) { return frame_array(scene_idle(s), width, height); },
           py::arg("width") = 600, py::arg("height") = 600, "the scene as an (h, w, 3) uint8 RGB image");
}

}  // namespace mnav::python

using namespace mnav;
using namespace mnav::python;

PYBIND11_MODULE(_mnav, m) {
  m.doc() = "mnav: multi-robot navigation (DeepMNavigate, local DRL, ORCA, NH-ORCA) -- the C++ core";

  // One clear line, as the command line prints it: mnav::Error -> ValueError.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  py::enum_<AgentStatus>(m, "AgentStatus")
      .value("ACTIVE", AgentStatus::Active)
      .value("ARRIVED", AgentStatus::Arrived)
      .value("COLLIDED", AgentStatus::Collided)
      .value("STUCK", AgentStatus::Stuck)
      .value("REMOVED", AgentStatus::Removed);
  py::enum_<Kinematics>(m, "Kinematics")
      .value("DIFFERENTIAL", Kinematics::Differential)
      .value("HOLONOMIC", Kinematics::Holonomic);

  py::class_<AgentParams>(m, "AgentParams")
      .def(py::init([](double radius, double max_speed, double max_angular, Kinematics k) {
             return AgentParams{radius, max_speed, max_angular, k};
           }),
           py::arg("radius") = 0.12, py::arg("max_speed") = 1.0, py::arg("max_angular") = 1.0,
           py::arg("kinematics") = Kinematics::Differential)
      .def_readwrite("radius", &AgentParams::radius)
      .def_readwrite("max_speed", &AgentParams::max_speed)
      .def_readwrite("max_angular", &AgentParams::max_angular)
      .def_readwrite("kinematics", &AgentParams::kinematics)
      .def("__repr__", [](const AgentParams& p) {
        return "AgentParams(radius=" + std::to_string(p.radius) + ", max_speed=" + std::to_string(p.max_speed) +
               ", max_angular=" + std::to_string(p.max_angular) + ", kinematics=" + to_string(p.kinematics) + ")";
      });

  py::class_<SceneConfig>(m, "SceneConfig")
      .def(py::init([](double dt, double time_limit, double goal_tolerance, double collision_tolerance) {
             return SceneConfig{dt, time_limit, goal_tolerance, collision_tolerance};
           }),
           py::arg("dt") = 0.1, py::arg("time_limit") = 100.0, py::arg("goal_tolerance") = 0.1,
           py::arg("collision_tolerance") = 0.0)
      .def_readwrite("dt", &SceneConfig::dt)
      .def_readwrite("time_limit", &SceneConfig::time_limit)
      .def_readwrite("goal_tolerance", &SceneConfig::goal_tolerance)
      .def_readwrite("collision_tolerance", &SceneConfig::collision_tolerance);

  py::class_<PolicySpec>(m, "PolicySpec", "A policy by registry name with its parameters as text")
      .def(py::init([](const std::string& type, py::object params) {
             return policy_spec(py::str(type), params, "policy");
           }),
           py::arg("type"), py::arg("params") = py::none())
      .def_readwrite("type", &PolicySpec::type)
      .def_readwrite("params", &PolicySpec::params)
      .def("__eq__", [](const PolicySpec& a, const PolicySpec& b) { return a == b; })
      .def("__repr__", [](const PolicySpec& p) {
        std::string s = p.type;
        for (const auto& [k, v] : p.params) s += ":" + k + "=" + v;
        return "PolicySpec('" + s + "')";
      });

  py::class_<AgentSpec>(m, "AgentSpec")
      .def(py::init([](py::object start, py::object goal, double theta, std::optional<AgentParams> params,
                       py::object policy) {
             AgentSpec a;
             a.start = to_vec2(start, "start");
             a.goal = to_vec2(goal, "goal");
             a.theta = theta;
             if (params) a.params = *params;
             if (!policy.is_none()) a.policy = policy_spec(policy, py::none(), "policy");
             return a;
           }),
           py::arg("start"), py::arg("goal"), py::arg("theta") = 0.0, py::arg("params") = py::none(),
           py::arg("policy") = py::none())
      .def_property("start", [](const AgentSpec& a) { return from_vec2(a.start); },
                    [](AgentSpec& a, py::object v) { a.start = to_vec2(v, "start"); })
      .def_property("goal", [](const AgentSpec& a) { return from_vec2(a.goal); },
                    [](AgentSpec& a, py::object v) { a.goal = to_vec2(v, "goal"); })
      .def_readwrite("theta", &AgentSpec::theta)
      .def_readwrite("params", &AgentSpec::params)
      .def_readwrite("policy", &AgentSpec::policy);

  py::class_<Scenario>(m, "Scenario",
                       "A scenario: scene settings, robots, obstacles, policy, seed. Lists (agents, obstacles) "
                       "are returned as copies: change them with add_agent/add_obstacle or by assigning a list.")
      .def(py::init([](const std::string& name, std::optional<SceneConfig> config, std::optional<AgentParams> robot,
                       py::object policy, std::uint64_t seed) {
             Scenario s;
             s.name = name;
             if (config) s.config = *config;
             if (robot) s.robot = *robot;
             if (!policy.is_none()) s.policy = policy_spec(policy, py::none(), "policy");
             s.seed = seed;
             return s;
           }),
           py::arg("name") = "scenario", py::arg("config") = py::none(), py::arg("robot") = py::none(),
           py::arg("policy") = py::none(), py::arg("seed") = 0)
      .def_readwrite("name", &Scenario::name)
      .def_readonly("source", &Scenario::source)
      .def_readwrite("config", &Scenario::config)
      .def_readwrite("robot", &Scenario::robot)
      .def_readwrite("agents", &Scenario::agents)
      .def_readwrite("policy", &Scenario::policy)
      .def_readwrite("seed", &Scenario::seed)
      .def_property("obstacles",
                    [](const Scenario& s) {
                      py::list out;
                      for (const auto& o : s.obstacles) {
                        py::list poly;
                        for (const auto& v : o) poly.append(from_vec2(v));
                        out.append(poly);
                      }
                      return out;
                    },
                    [](Scenario& s, py::object polys) {
                      std::vector<Polygon> out;
                      std::size_t k = 0;
                      for (auto p : polys) {
                        const std::string f = "obstacles[" + std::to_string(k++) + "]";
                        out.push_back(normalize_polygon(to_points(p, f), f));
                      }
                      s.obstacles = std::move(out);
                    })
      .def("add_agent",
           [](Scenario& s, py::object start, py::object goal, double theta, std::optional<AgentParams> params,
              py::object policy) {
             AgentSpec a;
             const std::string f = "agents[" + std::to_string(s.agents.size()) + "]";
             a.start = to_vec2(start, f + ".start");
             a.goal = to_vec2(goal, f + ".goal");
             a.theta = theta;
             a.params = params ? *params : s.robot;
             if (!policy.is_none()) a.policy = policy_spec(policy, py::none(), f + ".policy");
             s.agents.push_back(a);
             return s.agents.size() - 1;
           },
           py::arg("start"), py::arg("goal"), py::arg("theta") = 0.0, py::arg("params") = py::none(),
           py::arg("policy") = py::none(), "adds a robot (the scenario's robot parameters by default); its index")
      .def("add_obstacle",
           [](Scenario& s, py::object points) {
             const std::string f = "obstacles[" + std::to_string(s.obstacles.size()) + "]";
             s.obstacles.push_back(normalize_polygon(to_points(points, f), f));
           },
           py::arg("points"), "adds a simple polygon (any orientation; normalised, checked)")
      .def("validate", [](const Scenario& s) { validate_scenario(s); },
           "checks it as scenario files are checked (ValueError naming the field)")
      .def("to_yaml", [](const Scenario& s) { return to_yaml(s); })
      .def("save", [](const Scenario& s, const std::string& path) { write_file_atomic(path, to_yaml(s)); },
           py::arg("path"))
      .def("__repr__", [](const Scenario& s) {
        return "Scenario('" + s.name + "', " + std::to_string(s.agents.size()) + " agents, " +
               std::to_string(s.obstacles.size()) + " obstacles, policy " + s.policy.type + ", seed " +
               std::to_string(s.seed) + ")";
      });

  m.def("load_scenario", [](const std::string& path) { return load_scenario(path); }, py::arg("path"),
        "reads a scenario YAML file (docs/scenario-format.md)");
  m.def("parse_scenario", [](const std::string& text, const std::string& source) { return parse_scenario(text, source); },
        py::arg("text"), py::arg("source") = "<string>");
  m.def("generate_scenario", [](const std::string& family, int agents, std::uint64_t seed) {
    return generate_scenario(family, agents, seed);
  }, py::arg("family"), py::arg("agents"), py::arg("seed") = 0,
        "a member of a benchmark or training family (same arguments, same scenario)");
  m.def("scenario_families", &scenario_families, "the paper's five benchmark families");
  m.def("training_families", &training_families);
  m.def("paper_agent_counts", &paper_agent_counts, py::arg("family"));

  bind_scene(m);

  py::class_<ViewToken>(m, "_StateViews");

  py::class_<Metrics>(m, "Metrics")
      .def_readonly("agents", &Metrics::agents)
      .def_readonly("steps", &Metrics::steps)
      .def_readonly("success_rate", &Metrics::success_rate)
      .def_readonly("collision_rate", &Metrics::collision_rate)
      .def_readonly("stuck_rate", &Metrics::stuck_rate)
      .def_readonly("extra_time", &Metrics::extra_time)
      .def_readonly("average_speed", &Metrics::average_speed)
      .def_readonly("makespan", &Metrics::makespan)
      .def_readonly("sim_time", &Metrics::sim_time)
      .def("to_dict", &metrics_dict)
      .def("__repr__", [](const Metrics& x) {
        auto f = [](double v) {
          char b[32];
          std::snprintf(b, sizeof b, "%.6g", v);
          return std::string(b);
        };
        return "Metrics(agents=" + std::to_string(x.agents) + ", steps=" + std::to_string(x.steps) +
               ", success_rate=" + f(x.success_rate) + ", collision_rate=" + f(x.collision_rate) +
               ", stuck_rate=" + f(x.stuck_rate) + ", extra_time=" + f(x.extra_time) +
               ", average_speed=" + f(x.average_speed) + ", makespan=" + f(x.makespan) +
               ", sim_time=" + f(x.sim_time) + ")";
      });
  m.def("compute_metrics", &compute_metrics, py::arg("scene"));

  bind_simulation(m);
  bind_policy(m);

  // ---- registries and plugins ----------------------------------------------
  m.def("policies", [] { return entries(registries().policies); },
        "every registered policy: name, description, origin, declared params");
  m.def("map_encoders", [] { return entries(registries().maps); });
  m.def("sensors", [] { return entries(registries().sensors); });
  m.def("load_plugin", [](const std::string& path) { load_plugin(path, registries()); }, py::arg("path"));
  m.def("load_plugin_path", [](const std::string& paths) { return load_plugin_path(paths, registries()); },
        py::arg("paths"));
  m.def("_check_policy", [](const PolicySpec& spec) {
    // Validates name and parameters as the command line does, without running.
    const auto& entry = registries().policies.at(spec.type, "policy");
    std::string label = spec.type;
    for (const auto& [k, v] : spec.params) label += ":" + k + "=" + v;
    for (const auto& [k, v] : spec.params)
      if (std::none_of(entry.params.begin(), entry.params.end(), [&](const ParamSpec& p) { return p.name == k; }))
        throw Error("", "policy", "'" + label + "': policy '" + spec.type + "' has no parameter '" + k + "'");
    Params::resolve(entry.params, spec.params, "policy[" + label + "].");
  });
  m.def("default_weights", &policies::default_weights, py::arg("network"));
  m.def("render_frame", [](const Scene& s, int w, int h) { return frame_array(s, w, h); }, py::arg("scene"),
        py::arg("width") = 600, py::arg("height") = 600);

  bind_env(m);
}
