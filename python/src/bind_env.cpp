// _mnav.Environment and _mnav.Observer: the C++ side of mnav.parallel_env
// and mnav.BatchEnv (mnav/env.py).
#include <cstring>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "mnav/core/error.hpp"
#include "mnav/policies/environment.hpp"
#include "mnav/policies/observer.hpp"

namespace mnav::python {

namespace {

using FloatOut = py::array;

struct PyEnvironment {
  policies::Environment env;
  ViewGuard views;
  bool started = false;
  explicit PyEnvironment(const policies::EnvironmentOptions& o) : env(o) {}
  void check_started(const char* what) const {
    if (!started) throw Error("", what, "call reset(scenario) first");
  }
};

// Checks that `a` is a C-contiguous float32 array of `rows` x `per_row`
// values (any shape with that many values per leading row).
float* out_rows(FloatOut& a, std::size_t rows, std::size_t per_row, const char* name) {
  const bool layout = a.dtype().is(py::dtype::of<float>()) && (a.flags() & py::array::c_style) &&
                      a.writeable();
  if (!layout || a.ndim() < 1 || static_cast<std::size_t>(a.shape(0)) != rows ||
      static_cast<std::size_t>(a.size()) != rows * per_row)
    throw Error("", name, "expected a writable C-contiguous float32 array of " + std::to_string(rows) + " rows of " +
                              std::to_string(per_row) + " values");
  return static_cast<float*>(a.mutable_data());
}

policies::RewardConfig reward_config(const py::object& reward) {
  policies::RewardConfig r;
  if (reward.is_none()) return r;
  if (!py::isinstance<py::dict>(reward)) throw Error("", "reward", "expected a dict");
  for (auto [k, v] : reward.cast<py::dict>()) {
    const std::string key = py::str(k).cast<std::string>();
    double* slot = key == "arrival"            ? &r.arrival
                   : key == "collision"        ? &r.collision
                   : key == "approaching"      ? &r.approaching
                   : key == "smooth"           ? &r.smooth
                   : key == "smooth_threshold" ? &r.smooth_threshold
                                               : nullptr;
    if (!slot)
      throw Error("", "reward." + key,
                  "unknown reward term (arrival, collision, approaching, smooth, smooth_threshold)");
    try {
      *slot = v.cast<double>();
    } catch (const py::cast_error&) {
      throw Error("", "reward." + key, "expected a number");
    }
  }
  return r;
}

}  // namespace

void bind_env(py::module_& m) {
  py::class_<PyEnvironment>(m, "Environment",
                            "One scene as a multi-agent environment: observations as the learned policies see "
                            "them, the paper's reward, privileged experts (mnav/policies/environment.hpp)")
      .def(py::init([](const std::string& observation, py::object params, py::object reward) {
             policies::EnvironmentOptions o;
             o.observation = observation;
             o.params = param_texts(params, "params");
             o.reward = reward_config(reward);
             return std::make_unique<PyEnvironment>(o);
           }),
           py::arg("observation") = "local-drl", py::arg("params") = py::none(), py::arg("reward") = py::none())
      .def("reset", [](PyEnvironment& e, const Scenario& sc) {
        e.views.check_no_views("reset");
        e.env.reset(sc);
        e.started = true;
      }, py::arg("scenario"))
      .def("step", [](PyEnvironment& e, py::array_t<double, py::array::c_style | py::array::forcecast> actions,
                      FloatOut rewards) {
        e.check_started("step");
        const std::size_t n = e.env.num_agents();
        if (actions.ndim() != 2 || static_cast<std::size_t>(actions.shape(0)) != n || actions.shape(1) != 2)
          throw Error("", "actions", "expected shape (" + std::to_string(n) + ", 2), one (v, w) per robot");
        float* r = out_rows(rewards, n, 1, "rewards");
        std::vector<Action> a(n);
        const double* p = actions.data();
        for (std::size_t i = 0; i < n; ++i) a[i] = {p[2 * i], p[2 * i + 1]};
        StepReport rep;
        {
          py::gil_scoped_release nogil;
          rep = e.env.step(a, {r, n});
        }
        return py::make_tuple(rep.arrived, rep.collided, rep.stuck, rep.active);
      }, py::arg("actions"), py::arg("rewards").noconvert(),
         "one step; writes the rewards into `rewards` (float32, one per robot); (arrived, collided, stuck, active)")
      .def("observe", [](PyEnvironment& e, FloatOut scan, FloatOut goal, FloatOut velocity, std::optional<FloatOut> map,
                         std::optional<py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>> rows) {
        e.check_started("observe");
        const auto& ob = e.env.observer();
        const std::size_t n = e.env.num_agents(), vs = ob.vec_size(), ss = vs - 4, ms = ob.map_size();
        // Which robots, in which order: `rows` (robot indices), or all.
        std::vector<std::size_t> which;
        if (rows) {
          if (rows->ndim() != 1) throw Error("", "rows", "expected a 1-D array of robot indices");
          const std::int64_t* r = rows->data();
          for (py::ssize_t k = 0; k < rows->shape(0); ++k) {
            if (r[k] < 0 || static_cast<std::size_t>(r[k]) >= n)
              throw Error("", "rows[" + std::to_string(k) + "]", "no robot " + std::to_string(r[k]));
            which.push_back(static_cast<std::size_t>(r[k]));
          }
        } else {
          which.resize(n);
          for (std::size_t i = 0; i < n; ++i) which[i] = i;
        }
        const std::size_t k = which.size();
        float* s = out_rows(scan, k, ss, "scan");
        float* g = out_rows(goal, k, 2, "goal");
        float* v = out_rows(velocity, k, 2, "velocity");
        float* mp = nullptr;
        if (map && ms) mp = out_rows(*map, k, ms, "map");
        const float* raw = e.env.raw().data();
        const float* maps = e.env.maps().data();
        py::gil_scoped_release nogil;
        for (std::size_t j = 0; j < k; ++j) {
          const float* row = raw + which[j] * vs;
          std::memcpy(s + j * ss, row, ss * sizeof(float));
          g[2 * j] = row[ss];
          g[2 * j + 1] = row[ss + 1];
          v[2 * j] = row[ss + 2];
          v[2 * j + 1] = row[ss + 3];
          if (mp) std::memcpy(mp + j * ms, maps + which[j] * ms, ms * sizeof(float));
        }
      }, py::arg("scan").noconvert(), py::arg("goal").noconvert(), py::arg("velocity").noconvert(),
         py::arg("map").noconvert() = py::none(), py::arg("rows") = py::none(),
         "copies the observation sensed at the last reset/step into the given float32 arrays: row j is robot "
         "rows[j] (default: every robot in order)")
      .def("status", [](PyEnvironment& e) {
        e.check_started("status");
        const auto st = e.env.scene().status();
        py::array_t<std::uint8_t> out(static_cast<py::ssize_t>(st.size()));
        std::memcpy(out.mutable_data(), st.data(), st.size());
        return out;
      }, "every robot's AgentStatus value now (uint8, a copy)")
      .def("raw", [](PyEnvironment& e) {
        e.check_started("raw");
        const std::size_t n = e.env.num_agents(), vs = e.env.observer().vec_size();
        return py::array_t<float>({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(vs)}, e.env.raw().data());
      }, "the observation vector as the networks' input before normalisation (a copy)")
      .def("expert_actions", [](PyEnvironment& e, py::object policy, py::object params) {
        e.check_started("expert_actions");
        const PolicySpec spec = policy_spec(policy, params, "policy");
        const std::size_t n = e.env.num_agents();
        std::vector<Action> a(n);
        {
          py::gil_scoped_release nogil;
          e.env.expert_actions(spec, registries(), a);
        }
        py::array_t<double> out({static_cast<py::ssize_t>(n), py::ssize_t{2}});
        double* p = out.mutable_data();
        for (std::size_t i = 0; i < n; ++i) { p[2 * i] = a[i].a; p[2 * i + 1] = a[i].b; }
        return out;
      }, py::arg("policy"), py::arg("params") = py::none(),
         "the commands a registered policy gives every robot now (n, 2); ask every step for policies with history")
      .def("state", [](py::object self) {
        auto& e = self.cast<PyEnvironment&>();
        e.check_started("state");
        return state_views(e.env.scene(), e.views.token(self));
      }, "read-only numpy views of the per-agent state (see Simulation.state); valid until the next reset")
      .def_property_readonly("scene", [](PyEnvironment& e) -> const Scene& {
        e.check_started("scene");
        return e.env.scene();
      }, py::return_value_policy::reference_internal)
      .def_property_readonly("num_agents", [](PyEnvironment& e) { return e.started ? e.env.num_agents() : 0; })
      .def_property_readonly("frames", [](PyEnvironment& e) { return e.env.observer().laser_frames(); })
      .def_property_readonly("beams", [](PyEnvironment& e) { return e.env.observer().laser_beams(); })
      .def_property_readonly("laser_range", [](PyEnvironment& e) { return e.env.observer().laser_range(); })
      .def_property_readonly("laser_fov", [](PyEnvironment& e) { return e.env.observer().laser_fov(); })
      .def_property_readonly("map_cells", [](PyEnvironment& e) { return e.env.observer().map_cells(); })
      .def_property_readonly("map_channels", [](PyEnvironment& e) { return e.env.observer().map_channels(); });

  py::class_<policies::Observer>(m, "Observer",
                                 "What local-drl / deepmnavigate feed their networks (mnav/policies/observer.hpp)")
      .def(py::init([](const std::string& network, py::object params) {
             return std::make_unique<policies::Observer>(network, param_texts(params, "params"));
           }),
           py::arg("network"), py::arg("params") = py::none())
      .def_property_readonly("vec_size", &policies::Observer::vec_size)
      .def_property_readonly("map_size", &policies::Observer::map_size)
      .def_property_readonly("map_cells", &policies::Observer::map_cells)
      .def_property_readonly("map_channels", &policies::Observer::map_channels)
      .def("reset", [](policies::Observer& o, const Scene& s) {
        std::vector<AgentId> ids(s.num_agents());
        for (AgentId i = 0; i < ids.size(); ++i) ids[i] = i;
        o.reset(s, ids);
      }, py::arg("scene"))
      .def("observe", [](policies::Observer& o, const Scene& s) {
        std::vector<AgentId> ids(s.num_agents());
        for (AgentId i = 0; i < ids.size(); ++i) ids[i] = i;
        std::vector<float> raw, input, maps;
        o.observe(s, ids, raw, input, o.map_size() ? &maps : nullptr);
        const auto n = static_cast<py::ssize_t>(ids.size());
        py::dict d;
        d["raw"] = py::array_t<float>({n, static_cast<py::ssize_t>(o.vec_size())}, raw.data());
        d["input"] = py::array_t<float>({n, static_cast<py::ssize_t>(o.vec_size())}, input.data());
        if (o.map_size())
          d["map"] = py::array_t<float>({n, static_cast<py::ssize_t>(o.map_channels()),
                                         static_cast<py::ssize_t>(o.map_cells()),
                                         static_cast<py::ssize_t>(o.map_cells())},
                                        maps.data());
        return d;
      }, py::arg("scene"), "one step's observation of every agent: raw, input (normalised), map");
}

}  // namespace mnav::python
