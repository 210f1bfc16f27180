// _mnav: the library from Python (docs/python.md). This file: the shared
// helpers (registries, parameters, busy guards, numpy views, conversions),
// metrics, the registries and plugins; the rest is in bind_*.cpp.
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

std::vector<Vec2> to_points(const py::handle& h, const std::string& field) {
  std::vector<Vec2> pts;
  std::size_t k = 0;
  for (auto p : h) pts.push_back(to_vec2(p, field + "[" + std::to_string(k++) + "]"));
  return pts;
}

py::array_t<std::uint8_t> frame_array(const Scene& scene, int width, int height) {
  auto rgb = render_frame(scene, width, height);
  py::array_t<std::uint8_t> a({height, width, 3});
  std::memcpy(a.mutable_data(), rgb.data(), rgb.size());
  return a;
}

namespace {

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

  bind_scenario(m);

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
