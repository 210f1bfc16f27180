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
                    "A scene's state: agents as discs, static polygon obstacles, the clock.\n\n"
                    "Not made directly: ``Simulation.scene``, ``Environment.scene`` and the\n"
                    "environments' ``scene`` give the one their owner runs, valid while the\n"
                    "owner lives. Agent ids are integers 0 .. num_agents - 1 (numpy integers\n"
                    "too); a bad one raises ValueError. Lengths are in m, times in s, angles\n"
                    "in rad. Every call raises ValueError while the owner is running a call\n"
                    "in another thread.")
      .def_property_readonly("num_agents", [](const Scene& s) { return scene_idle(s).num_agents(); },
                             "Number of agents, removed ones included (ids are never reused).")
      .def_property_readonly("time", [](const Scene& s) { return scene_idle(s).time(); },
                             "The clock, s: steps * dt.")
      .def_property_readonly("steps", [](const Scene& s) { return scene_idle(s).steps(); },
                             "Steps integrated so far.")
      .def_property_readonly("done", [](const Scene& s) { return scene_idle(s).done(); },
                             "True once no agent is active (every one arrived, collided, got stuck or\n"
                             "was removed).")
      .def_property_readonly("active_count", [](const Scene& s) { return scene_idle(s).active_count(); },
                             "Number of agents still active.")
      .def_property_readonly("dt", [](const Scene& s) { return scene_idle(s).config().dt; },
                             "The integration step, s.")
      .def_property_readonly("time_limit", [](const Scene& s) { return scene_idle(s).config().time_limit; },
                             "s; agents still active then become stuck.")
      .def_property_readonly("obstacles", [](const Scene& s) {
        py::list out;
        for (const auto& o : scene_idle(s).obstacles()) {
          py::list poly;
          for (const auto& v : o) poly.append(from_vec2(v));
          out.append(poly);
        }
        return out;
      }, "The static obstacles: a list of polygons, each a list of (x, y) vertices\n"
         "in m, counter-clockwise (a copy).")
      .def("positions", [](const Scene& s) {
        scene_idle(s);
        py::array_t<double> a({static_cast<py::ssize_t>(s.num_agents()), py::ssize_t{2}});
        auto r = a.mutable_unchecked<2>();
        for (AgentId i = 0; i < s.num_agents(); ++i) { r(i, 0) = s.px()[i]; r(i, 1) = s.py()[i]; }
        return a;
      }, "Every agent's position as an (n, 2) float64 array, m.\n\n"
         "A copy (x and y are stored apart); ``Simulation.state()`` has views of\n"
         "both without copying.")
      .def("radius", [](const Scene& s, py::object i) { return s.radius(checked(s, i)); }, py::arg("agent"),
           "The agent's disc radius, m.")
      .def("params", [](const Scene& s, py::object i) { return s.params(checked(s, i)); }, py::arg("agent"),
           "The agent's AgentParams (radius, limits, kinematics), a copy.")
      .def("status_name", [](const Scene& s, py::object i) {
        return std::string(to_string(s.status(checked(s, i))));
      }, py::arg("agent"),
         "The agent's status as text: 'active', 'arrived', 'collided', 'stuck' or\n"
         "'removed' (as results files write it).")
      .def("path_length", [](const Scene& s, py::object i) { return s.path_length(checked(s, i)); }, py::arg("agent"),
           "Distance the agent has travelled so far, m (a teleport by set_pose adds\n"
           "nothing).")
      .def("end_time", [](const Scene& s, py::object i) { return s.end_time(checked(s, i)); }, py::arg("agent"),
           "When the agent stopped being active (arrived, collided, got stuck), s;\n"
           "-1 while it is active.")
      .def("state_hash", [](const Scene& s) { return scene_idle(s).state_hash(); },
           "A 64-bit hash of the complete agent state (bit patterns of positions,\n"
           "headings, velocities, statuses) and the clock: equal runs give equal\n"
           "hashes.")
      .def("contacts", [](const Scene& s) {
        const auto c = scene_idle(s).contacts();
        return py::make_tuple(c.agent_agent, c.agent_obstacle);
      }, "What touches now: (agent-agent pairs, agent-obstacle pairs).\n\n"
         "Pairs (i, j) with i < j of agents whose discs overlap or touch, and\n"
         "pairs (i, k) of agent i touching obstacle k; both sorted. Removed agents\n"
         "touch nothing.")
      .def("agents_within", [](const Scene& s, py::object p, double r, py::object ex) {
        return scene_idle(s).agents_within(to_vec2(p, "point"), r, optional_agent(s, ex));
      }, py::arg("point"), py::arg("radius"), py::arg("exclude") = py::none(),
         "Ids of the agents within ``radius`` (m) of ``point`` (x, y).\n\n"
         "Distances are between centres. Nearest first, ties by id; every agent\n"
         "counts whatever its status, except removed ones; ``exclude`` (an agent\n"
         "id, e.g. the asking agent) is left out.")
      .def("nearest_agents", [](const Scene& s, py::object p, std::size_t k, py::object ex) {
        return scene_idle(s).nearest_agents(to_vec2(p, "point"), k, optional_agent(s, ex));
      }, py::arg("point"), py::arg("k"), py::arg("exclude") = py::none(),
         "Ids of the ``k`` agents nearest to ``point`` (x, y), nearest first.\n\n"
         "Distances are between centres; fewer when the scene has fewer; ties by\n"
         "id; removed agents and ``exclude`` left out.")
      .def("ray_cast", [](const Scene& s, py::object o, py::object d, double range, py::object ex) {
        const auto h = scene_idle(s).ray_cast(to_vec2(o, "origin"), to_vec2(d, "direction"), range, optional_agent(s, ex));
        const char* kind = h.kind == Scene::RayHit::Kind::Agent ? "agent"
                           : h.kind == Scene::RayHit::Kind::Obstacle ? "obstacle" : "none";
        return py::make_tuple(kind, h.index, h.distance);
      }, py::arg("origin"), py::arg("direction"), py::arg("max_range"), py::arg("exclude") = py::none(),
         "The first thing a ray meets: (kind, index, distance).\n\n"
         "``kind`` is 'agent', 'obstacle' or 'none'. The ray starts at ``origin``\n"
         "(x, y) and runs along ``direction`` (any non-zero length) for at most\n"
         "``max_range`` m; it meets agents' discs (``exclude`` left out) and\n"
         "obstacles' edges. ``index`` is the agent id or the obstacle's index (0\n"
         "for 'none'); ``distance`` is in m, ``max_range`` when nothing was hit, 0\n"
         "from inside a disc or an obstacle.")
      .def("render", [](const Scene& s, int width, int height) { return frame_array(scene_idle(s), width, height); },
           py::arg("width") = 600, py::arg("height") = 600,
           "The scene now as an (height, width, 3) uint8 RGB image.\n\n"
           "Obstacles blue, goals grey crosses, robots as discs by status (active\n"
           "orange, arrived green, collided red, stuck grey) with a heading line.\n"
           "ValueError for a size outside 16..8192 pixels.");
}

}  // namespace mnav::python

using namespace mnav;
using namespace mnav::python;

PYBIND11_MODULE(_mnav, m) {
  m.doc() = "The C++ core of mnav, multi-robot navigation (DeepMNavigate, local DRL, ORCA,\n"
            "NH-ORCA): the package mnav re-exports its public names.";

  // One clear line, as the command line prints it: mnav::Error -> ValueError.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  py::enum_<AgentStatus>(m, "AgentStatus",
                         "Where an agent stands in its episode.\n\n"
                         "``Simulation.state()['status']`` holds these values as uint8;\n"
                         "``Scene.status_name`` gives the text.")
      .value("ACTIVE", AgentStatus::Active, "Still moving toward its goal.")
      .value("ARRIVED", AgentStatus::Arrived,
             "Within goal_tolerance of its goal; stopped, stays in the scene as an\n"
             "obstacle.")
      .value("COLLIDED", AgentStatus::Collided, "Overlapped another disc or an obstacle; stopped, stays.")
      .value("STUCK", AgentStatus::Stuck, "The time limit passed before it arrived or collided.")
      .value("REMOVED", AgentStatus::Removed,
             "Taken out (remove_agent): invisible, never collides, not in the metrics.");
  py::enum_<Kinematics>(m, "Kinematics", "An agent's kinematic model: how it reads its (a, b) command.")
      .value("DIFFERENTIAL", Kinematics::Differential,
             "Commands (v, w): forward speed in [0, max_speed] m/s and turn rate in\n"
             "[-max_angular, max_angular] rad/s.")
      .value("HOLONOMIC", Kinematics::Holonomic,
             "Commands (vx, vy): a world-frame velocity, m/s, of length at most\n"
             "max_speed.");

  py::class_<AgentParams>(m, "AgentParams",
                          "An agent's physical description: disc radius, speed limits, kinematics.\n\n"
                          "Radius, max_speed and max_angular must lie in [0.001, 1000] when used (a\n"
                          "scenario, add_agent, set_params check them; ValueError otherwise).")
      .def(py::init([](double radius, double max_speed, double max_angular, Kinematics k) {
             return AgentParams{radius, max_speed, max_angular, k};
           }),
           py::arg("radius") = 0.12, py::arg("max_speed") = 1.0, py::arg("max_angular") = 1.0,
           py::arg("kinematics") = Kinematics::Differential,
           "radius in m, max_speed in m/s, max_angular in rad/s (differential robots\n"
           "only).")
      .def_readwrite("radius", &AgentParams::radius, "Disc radius, m.")
      .def_readwrite("max_speed", &AgentParams::max_speed, "Largest speed, m/s.")
      .def_readwrite("max_angular", &AgentParams::max_angular,
                     "Largest turn rate, rad/s (differential robots; holonomic ones ignore\n"
                     "it).")
      .def_readwrite("kinematics", &AgentParams::kinematics, "DIFFERENTIAL (v, w) or HOLONOMIC (vx, vy) commands.")
      .def("__repr__", [](const AgentParams& p) {
        return "AgentParams(radius=" + std::to_string(p.radius) + ", max_speed=" + std::to_string(p.max_speed) +
               ", max_angular=" + std::to_string(p.max_angular) + ", kinematics=" + to_string(p.kinematics) + ")";
      });

  py::class_<SceneConfig>(m, "SceneConfig", "A scene's settings: the integration step, time limit and tolerances.")
      .def(py::init([](double dt, double time_limit, double goal_tolerance, double collision_tolerance) {
             return SceneConfig{dt, time_limit, goal_tolerance, collision_tolerance};
           }),
           py::arg("dt") = 0.1, py::arg("time_limit") = 100.0, py::arg("goal_tolerance") = 0.1,
           py::arg("collision_tolerance") = 0.0,
           "dt and time_limit in s, goal_tolerance and collision_tolerance in m\n"
           "(checked when the scenario is).")
      .def_readwrite("dt", &SceneConfig::dt, "The integration step, s.")
      .def_readwrite("time_limit", &SceneConfig::time_limit, "s; agents still active then become stuck.")
      .def_readwrite("goal_tolerance", &SceneConfig::goal_tolerance,
                     "m; an agent has arrived when its centre is nearer than this to its goal.")
      .def_readwrite("collision_tolerance", &SceneConfig::collision_tolerance,
                     "m, >= 0: a contact is a collision only when the overlap is deeper than\n"
                     "this; 0 (the default): any touch collides.");

  py::class_<PolicySpec>(m, "PolicySpec",
                         "A policy by registry name with its parameters as text.\n\n"
                         "Wherever a policy is asked for, a name (\"orca\") or a variant\n"
                         "(\"orca:time_horizon=5\") does too; ``mnav.make_policy`` builds a checked\n"
                         "one.")
      .def(py::init([](const std::string& type, py::object params) {
             return policy_spec(py::str(type), params, "policy");
           }),
           py::arg("type"), py::arg("params") = py::none(),
           "``type``: a registered policy's name, or a variant\n"
           "NAME:KEY=VALUE[:KEY=VALUE...]; ``params``: a dict of values (bool, int,\n"
           "float, str), merged in (the variant's values win). Not checked against\n"
           "the registry until used (ValueError then).")
      .def_readwrite("type", &PolicySpec::type, "The registered policy's name.")
      .def_readwrite("params", &PolicySpec::params,
                     "The parameters as text, {name: value} (read as a copy: assign a whole\n"
                     "dict to change it).")
      .def("__eq__", [](const PolicySpec& a, const py::object& b) {
        return py::isinstance<PolicySpec>(b) && a == b.cast<const PolicySpec&>();
      }, py::arg("other"))
      .def("__repr__", [](const PolicySpec& p) {
        std::string s = p.type;
        for (const auto& [k, v] : p.params) s += ":" + k + "=" + v;
        return "PolicySpec('" + s + "')";
      });

  py::class_<AgentSpec>(m, "AgentSpec",
                        "One robot of a scenario: start pose, goal, parameters, and optionally\n"
                        "its own policy.")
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
           py::arg("policy") = py::none(),
           "``start``, ``goal``: (x, y) in m; ``theta``: initial heading, rad;\n"
           "``params``: AgentParams (the defaults when None); ``policy``: a name,\n"
           "variant or PolicySpec, or None for the scenario's. ValueError for a\n"
           "point that is not two numbers.")
      .def_property("start", [](const AgentSpec& a) { return from_vec2(a.start); },
                    py::cpp_function([](AgentSpec& a, py::object v) { a.start = to_vec2(v, "start"); },
                                     py::arg("self"), py::arg("value")),
                    "Start position (x, y), m.")
      .def_property("goal", [](const AgentSpec& a) { return from_vec2(a.goal); },
                    py::cpp_function([](AgentSpec& a, py::object v) { a.goal = to_vec2(v, "goal"); },
                                     py::arg("self"), py::arg("value")),
                    "Goal position (x, y), m.")
      .def_readwrite("theta", &AgentSpec::theta, "Initial heading, rad.")
      .def_readwrite("params", &AgentSpec::params, "The robot's AgentParams.")
      .def_readwrite("policy", &AgentSpec::policy, "The robot's own PolicySpec, or None for the scenario's policy.");

  py::class_<Scenario>(m, "Scenario",
                       "A scenario: scene settings, robots, obstacles, policy, seed.\n\n"
                       "Read one (load_scenario, parse_scenario), generate one\n"
                       "(generate_scenario) or build one here. Lists (agents, obstacles) are\n"
                       "returned as copies: change them with add_agent/add_obstacle or by\n"
                       "assigning a list. Runners validate it first (validate()).")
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
           py::arg("policy") = py::none(), py::arg("seed") = 0,
           "An empty scenario: ``config`` a SceneConfig, ``robot`` the AgentParams\n"
           "add_agent uses by default, ``policy`` a name, variant or PolicySpec\n"
           "(default 'straight'), ``seed`` in [0, 2^64).")
      .def_readwrite("name", &Scenario::name, "The scenario's name (results files carry it).")
      .def_readonly("source", &Scenario::source,
                    "The file it was read from ('' when generated or built), used in errors.")
      .def_readwrite("config", &Scenario::config, "The SceneConfig: dt, time limit, tolerances (a copy).")
      .def_readwrite("robot", &Scenario::robot, "The default AgentParams of its robots (a copy).")
      .def_readwrite("agents", &Scenario::agents,
                     "The robots, a list of AgentSpec (a copy: assign a list to change it).")
      .def_readwrite("policy", &Scenario::policy, "The PolicySpec of every robot without a policy of its own.")
      .def_readwrite("seed", &Scenario::seed,
                     "The episode seed, in [0, 2^64): policies' and noise streams derive from\n"
                     "it.")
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
                    py::cpp_function(
                        [](Scenario& s, py::object polys) {
                          std::vector<Polygon> out;
                          std::size_t k = 0;
                          for (auto p : polys) {
                            const std::string f = "obstacles[" + std::to_string(k++) + "]";
                            out.push_back(normalize_polygon(to_points(p, f), f));
                          }
                          s.obstacles = std::move(out);
                        },
                        py::arg("self"), py::arg("value")),
                    "The static obstacles: a list of polygons, each a list of (x, y)\n"
                    "vertices, m (a copy). Assigned polygons are normalised to\n"
                    "counter-clockwise and checked (ValueError naming the polygon).")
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
           py::arg("policy") = py::none(),
           "Adds a robot; returns its index.\n\n"
           "``start``, ``goal``: (x, y) in m; ``theta``: initial heading, rad;\n"
           "``params``: AgentParams (the scenario's ``robot`` by default);\n"
           "``policy``: its own name, variant or PolicySpec. Placement is checked by\n"
           "validate() and the runners.")
      .def("add_obstacle",
           [](Scenario& s, py::object points) {
             const std::string f = "obstacles[" + std::to_string(s.obstacles.size()) + "]";
             s.obstacles.push_back(normalize_polygon(to_points(points, f), f));
           },
           py::arg("points"),
           "Adds a simple polygon, a sequence of (x, y) vertices in m, in any\n"
           "orientation (normalised to counter-clockwise; ValueError naming it when\n"
           "it is not simple).")
      .def("validate", [](const Scenario& s) { validate_scenario(s); },
           "Checks it as scenario files are checked: limits, overlapping starts,\n"
           "starts or goals in obstacles (ValueError naming the field).")
      .def("to_yaml", [](const Scenario& s) { return to_yaml(s); },
           "The scenario as YAML text that parse_scenario reads back to the same\n"
           "scenario (docs/scenario-format.md).")
      .def("save", [](const Scenario& s, const std::string& path) { write_file_atomic(path, to_yaml(s)); },
           py::arg("path"), "Writes to_yaml() to the file ``path`` (atomically: a reader never sees\n"
                            "half a file).")
      .def("__repr__", [](const Scenario& s) {
        return "Scenario('" + s.name + "', " + std::to_string(s.agents.size()) + " agents, " +
               std::to_string(s.obstacles.size()) + " obstacles, policy " + s.policy.type + ", seed " +
               std::to_string(s.seed) + ")";
      });

  m.def("load_scenario", [](const std::string& path) { return load_scenario(path); }, py::arg("path"),
        "Reads a scenario YAML file (docs/scenario-format.md).\n\n"
        "ValueError naming the file and field for an unreadable file, bad YAML,\n"
        "missing, unknown or out-of-range fields, invalid polygons, overlapping\n"
        "starts, starts or goals inside obstacles.");
  m.def("parse_scenario", [](const std::string& text, const std::string& source) { return parse_scenario(text, source); },
        py::arg("text"), py::arg("source") = "<string>",
        "Parses scenario YAML text, checked as load_scenario checks a file;\n"
        "``source`` names it in errors (ValueError).");
  m.def("generate_scenario", [](const std::string& family, int agents, std::uint64_t seed) {
    return generate_scenario(family, agents, seed);
  }, py::arg("family"), py::arg("agents"), py::arg("seed") = 0,
        "A member of a benchmark or training family with ``agents`` robots.\n\n"
        "The families are described in docs/scenarios.md. The same (family,\n"
        "agents, seed) gives the same scenario. ValueError for an unknown family\n"
        "or an agent count it cannot place.");
  m.def("scenario_families", &scenario_families,
        "The paper's five benchmark families: circle, corridor, room, random,\n"
        "evacuation.");
  m.def("training_families", &training_families,
        "The training-only families (the curriculum and tight-space situations,\n"
        "docs/scenarios.md); not part of the benchmark tables.");
  m.def("paper_agent_counts", &paper_agent_counts, py::arg("family"),
        "The paper's agent counts for a benchmark family (Tables II and III); a\n"
        "training family's default size. ValueError for an unknown family.");

  bind_scene(m);

  py::class_<ViewToken>(m, "_StateViews");

  py::class_<Metrics>(m, "Metrics",
                      "The paper's metrics of an episode (Section V-B), from compute_metrics,\n"
                      "run_episode or Simulation.metrics(). Rates are over the agents present\n"
                      "at the end.")
      .def_readonly("agents", &Metrics::agents, "Agents counted: those present at the end (removed ones are not).")
      .def_readonly("steps", &Metrics::steps, "Steps the episode ran.")
      .def_readonly("success_rate", &Metrics::success_rate, "Fraction of the agents that arrived (never collided).")
      .def_readonly("collision_rate", &Metrics::collision_rate, "Fraction of the agents that collided.")
      .def_readonly("stuck_rate", &Metrics::stuck_rate, "Fraction of the agents that neither arrived nor collided.")
      .def_readonly("extra_time", &Metrics::extra_time,
                    "Mean travel time of the arrived agents minus the mean of their lower\n"
                    "bounds |goal - start| / max_speed, s; NaN when none arrived.")
      .def_readonly("average_speed", &Metrics::average_speed,
                    "Mean over the arrived agents of path length / travel time, m/s; NaN when\n"
                    "none arrived.")
      .def_readonly("makespan", &Metrics::makespan, "When the last agent arrived, s; NaN when none arrived.")
      .def_readonly("sim_time", &Metrics::sim_time, "The clock when the episode ended, s.")
      .def("to_dict", &metrics_dict,
           "Every field as a dict {name: value} (NaN stays a float NaN).")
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
  m.def("compute_metrics", &compute_metrics, py::arg("scene"),
        "The paper's metrics of a scene as it is now (usually at the end of its\n"
        "episode).");

  bind_simulation(m);
  bind_policy(m);

  // ---- registries and plugins ----------------------------------------------
  m.def("policies", [] { return entries(registries().policies); },
        "Every registered policy, a list of dicts: name, description, origin\n"
        "('built-in', 'python' or the plugin file) and params, the declared\n"
        "parameters (name, type, default, min and max for numbers, unit,\n"
        "description, choices).");
  m.def("map_encoders", [] { return entries(registries().maps); },
        "Every registered map encoder, as policies() lists policies.");
  m.def("sensors", [] { return entries(registries().sensors); },
        "Every registered sensor, as policies() lists policies.");
  m.def("load_plugin", [](const std::string& path) { load_plugin(path, registries()); }, py::arg("path"),
        "Loads one plugin file (.so) and registers its entries for this process.\n\n"
        "Loading the same file twice does nothing. ValueError naming the file\n"
        "when it cannot be opened, is not an mnav plugin, was built for another\n"
        "ABI, or its registration fails.");
  m.def("load_plugin_path", [](const std::string& paths) { return load_plugin_path(paths, registries()); },
        py::arg("paths"),
        "Loads the plugins of a colon-separated list of directories.\n\n"
        "Every *.so file in them, as MNAV_PLUGIN_PATH is read; returns the files\n"
        "loaded or declared from their manifests. ValueError for a directory that\n"
        "does not exist or a broken file.");
  m.def("_check_policy", [](const PolicySpec& spec) {
    // Validates name and parameters as the command line does, without running.
    const auto& entry = registries().policies.at(spec.type, "policy");
    std::string label = spec.type;
    for (const auto& [k, v] : spec.params) label += ":" + k + "=" + v;
    for (const auto& [k, v] : spec.params)
      if (std::none_of(entry.params.begin(), entry.params.end(), [&](const ParamSpec& p) { return p.name == k; }))
        throw Error("", "policy", "'" + label + "': policy '" + spec.type + "' has no parameter '" + k + "'");
    Params::resolve(entry.params, spec.params, "policy[" + label + "].");
  }, py::arg("spec"), "Checks a PolicySpec's name and parameters as the command line does\n"
                      "(ValueError); runs nothing.");
  m.def("default_weights", &policies::default_weights, py::arg("network"),
        "The shipped weights file of a learned network ('local-drl' or\n"
        "'deepmnavigate'): looked for in $MNAV_MODELS_DIR,\n"
        "<prefix>/share/mnav/models, then the source tree's models/; '' when none\n"
        "exists.");
  m.def("render_frame", [](const Scene& s, int w, int h) { return frame_array(s, w, h); }, py::arg("scene"),
        py::arg("width") = 600, py::arg("height") = 600,
        "The scene as an (height, width, 3) uint8 RGB image (as Scene.render).\n"
        "ValueError for a size outside 16..8192 pixels.");

  bind_env(m);
}
