// _mnav.Environment and _mnav.Observer: the C++ side of mnav.parallel_env
// and mnav.BatchEnv (mnav/env.py).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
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
  py::object out_raw, out_maps;  // caller memory the last observation was sensed into, kept alive
  bool busy = false;             // a call is running with the GIL released
  void check_idle() const {
    if (busy) throw Error("", "Environment", "in use by another thread (one call at a time per environment)");
  }
  explicit PyEnvironment(const policies::EnvironmentOptions& o) : env(o) {}
  void check_started(const char* what) const {
    check_idle();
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


// ---- the dict side of parallel_env, in C: per robot, a dict of views --------

// A float32 view of `data` (shape `dims`, C order) whose base is `base`.
PyObject* float_view(PyObject* base, int nd, const Py_intptr_t* dims, void* data) {
  auto& api = py::detail::npy_api::get();
  Py_intptr_t strides[4];
  Py_intptr_t st = sizeof(float);
  for (int d = nd - 1; d >= 0; --d) {
    strides[d] = st;
    st *= dims[d];
  }
  static PyObject* descr = api.PyArray_DescrFromType_(py::detail::npy_api::NPY_FLOAT_);  // kept for the process
  Py_INCREF(descr);
  PyObject* a = api.PyArray_NewFromDescr_(api.PyArray_Type_, descr, nd, dims, strides, data,
                                          py::detail::npy_api::NPY_ARRAY_WRITEABLE_, nullptr);
  if (!a) throw py::error_already_set();
  Py_INCREF(base);
  if (api.PyArray_SetBaseObject_(a, base) < 0) {
    Py_DECREF(a);
    throw py::error_already_set();
  }
  return a;
}

// (n, 2) float64 commands from {name: (v, w)}; names not live (live[i] == 0)
// are skipped. Returns None when some command is not two numbers (the
// caller then names the robot); raises ValueError for an unknown name or a
// non-finite command of a live robot.
py::object parse_commands(const py::dict& actions, const py::dict& index,
                          py::array_t<bool, py::array::c_style | py::array::forcecast> live) {
  const py::ssize_t n = live.shape(0);
  py::array_t<double> cmd({n, py::ssize_t{2}});
  double* c = cmd.mutable_data();
  std::fill(c, c + 2 * n, 0.0);
  const bool* alive = live.data();
  PyObject *key, *val;
  Py_ssize_t pos = 0;
  while (PyDict_Next(actions.ptr(), &pos, &key, &val)) {
    PyObject* ix = PyDict_GetItemWithError(index.ptr(), key);
    if (!ix) {
      if (PyErr_Occurred()) throw py::error_already_set();
      throw Error("", "actions", "unknown agent " + py::repr(key).cast<std::string>());
    }
    const Py_ssize_t i = PyLong_Check(ix) ? PyLong_AsSsize_t(ix) : -1;
    if (i < 0 || i >= n) {
      PyErr_Clear();
      throw Error("", "actions", "agent " + py::repr(key).cast<std::string>() + " has no robot index");
    }
    double v, w;
    py::handle h(val);
    if (py::isinstance<py::array>(h)) {
      auto a = py::reinterpret_borrow<py::array>(h);
      if (a.size() != 2) return py::none();
      const auto item = a.itemsize();
      const bool contiguous = a.ndim() == 1 ? a.strides(0) == item : (a.flags() & py::array::c_style) != 0;
      // Native float32 / float64 only (a byte-swapped one goes the general way).
      if (a.dtype().is(py::dtype::of<float>()) && contiguous) {
        v = static_cast<const float*>(a.data())[0];
        w = static_cast<const float*>(a.data())[1];
      } else if (a.dtype().is(py::dtype::of<double>()) && contiguous) {
        v = static_cast<const double*>(a.data())[0];
        w = static_cast<const double*>(a.data())[1];
      } else {
        return py::none();
      }
    } else if ((PyTuple_Check(val) || PyList_Check(val)) && PySequence_Fast_GET_SIZE(val) == 2) {
      PyObject* a = PySequence_Fast_GET_ITEM(val, 0);
      PyObject* b = PySequence_Fast_GET_ITEM(val, 1);
      // Python floats and ints only here; anything else the general way.
      if (!(PyFloat_Check(a) || PyLong_Check(a)) || !(PyFloat_Check(b) || PyLong_Check(b)) || PyBool_Check(a) ||
          PyBool_Check(b))
        return py::none();
      v = PyFloat_AsDouble(a);
      w = PyFloat_AsDouble(b);
      if (PyErr_Occurred()) {
        PyErr_Clear();
        return py::none();
      }
    } else {
      return py::none();
    }
    if (!alive[i]) continue;  // a finished robot's command is not used
    if (!std::isfinite(v) || !std::isfinite(w)) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "not a finite command (%g, %g)", v, w);
      throw Error("", "actions[" + py::repr(key).cast<std::string>() + "]", buf);
    }
    c[2 * i] = v;
    c[2 * i + 1] = w;
  }
  return cmd;
}


// {names[j]: {"scan": (frames, beams), "goal": (2,), "velocity": (2,)[, "map": (C, h, w)]}}, views of row
// rows[j] of `raw` (robots x vec_size: scan, goal, velocity) and `maps`.
py::dict raw_observation_dicts(const py::list& names,
                               py::array_t<std::int64_t, py::array::c_style | py::array::forcecast> rows, py::array raw,
                               std::optional<py::array> maps, int frames, int beams, int channels, int cells) {
  static PyObject* k_scan = PyUnicode_InternFromString("scan");
  static PyObject* k_goal = PyUnicode_InternFromString("goal");
  static PyObject* k_velocity = PyUnicode_InternFromString("velocity");
  static PyObject* k_map = PyUnicode_InternFromString("map");
  const std::size_t ss = static_cast<std::size_t>(frames) * beams, vs = ss + 4;
  const std::size_t ms = maps ? static_cast<std::size_t>(channels) * cells * cells : 0;
  const py::ssize_t k = static_cast<py::ssize_t>(names.size());
  if (rows.ndim() != 1 || rows.shape(0) != k) throw Error("", "rows", "expected one robot index per name");
  if (!raw.dtype().is(py::dtype::of<float>()) || !(raw.flags() & py::array::c_style) || !raw.writeable() ||
      static_cast<std::size_t>(raw.size()) % vs != 0)
    throw Error("", "raw", "expected a C-contiguous float32 array of robots x " + std::to_string(vs));
  const std::size_t n = static_cast<std::size_t>(raw.size()) / vs;
  if (maps && (!maps->dtype().is(py::dtype::of<float>()) || !(maps->flags() & py::array::c_style) || !maps->writeable() ||
               static_cast<std::size_t>(maps->size()) != n * ms))
    throw Error("", "maps", "expected a C-contiguous float32 array of robots x " + std::to_string(ms));
  float* base = static_cast<float*>(raw.mutable_data());
  float* mbase = maps ? static_cast<float*>(maps->mutable_data()) : nullptr;
  const Py_intptr_t scan_dims[2] = {frames, beams}, two[1] = {2}, map_dims[3] = {channels, cells, cells};
  const std::int64_t* r = rows.data();
  py::dict out;
  for (py::ssize_t j = 0; j < k; ++j) {
    if (r[j] < 0 || static_cast<std::size_t>(r[j]) >= n) throw Error("", "rows", "no robot " + std::to_string(r[j]));
    float* row = base + static_cast<std::size_t>(r[j]) * vs;
    py::object d = py::reinterpret_steal<py::object>(PyDict_New());  // released on every path
    if (!d) throw py::error_already_set();
    auto put = [&](PyObject* key, PyObject* v) {
      const int rc = PyDict_SetItem(d.ptr(), key, v);
      Py_DECREF(v);
      if (rc < 0) throw py::error_already_set();
    };
    put(k_scan, float_view(raw.ptr(), 2, scan_dims, row));
    put(k_goal, float_view(raw.ptr(), 1, two, row + ss));
    put(k_velocity, float_view(raw.ptr(), 1, two, row + ss + 2));
    if (mbase) put(k_map, float_view(maps->ptr(), 3, map_dims, mbase + static_cast<std::size_t>(r[j]) * ms));
    if (PyDict_SetItem(out.ptr(), PyList_GET_ITEM(names.ptr(), j), d.ptr()) < 0) throw py::error_already_set();
  }
  return out;
}

// The per-robot dicts of a parallel_env step for the robots rows[j] named
// names[j]: rewards (float), terminations (arrived or collided), truncations
// (stuck), infos ({"status": name}); and which of them are still active.
py::tuple step_dicts(const py::list& names, py::array_t<std::int64_t, py::array::c_style | py::array::forcecast> rows,
                     py::array_t<float, py::array::c_style | py::array::forcecast> rewards,
                     py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast> status) {
  static PyObject* k_status = PyUnicode_InternFromString("status");
  static PyObject* status_names[5] = {
      PyUnicode_InternFromString("active"), PyUnicode_InternFromString("arrived"),
      PyUnicode_InternFromString("collided"), PyUnicode_InternFromString("stuck"),
      PyUnicode_InternFromString("removed")};
  const py::ssize_t k = static_cast<py::ssize_t>(names.size());
  if (rows.ndim() != 1 || rows.shape(0) != k) throw Error("", "rows", "expected one robot index per name");
  const std::int64_t* r = rows.data();
  const float* rw = rewards.data();
  const std::uint8_t* st = status.data();
  const py::ssize_t n = status.shape(0);
  py::dict rew, term, trunc, infos;
  py::array_t<bool> still(k);
  bool* sv = still.mutable_data();
  for (py::ssize_t j = 0; j < k; ++j) {
    if (r[j] < 0 || r[j] >= n || rewards.shape(0) != n) throw Error("", "rows", "no robot " + std::to_string(r[j]));
    PyObject* name = PyList_GET_ITEM(names.ptr(), j);
    const std::uint8_t s = st[r[j]] < 5 ? st[r[j]] : 4;
    auto set = [](PyObject* dict, PyObject* key, PyObject* v) {
      if (PyDict_SetItem(dict, key, v) < 0) throw py::error_already_set();
    };
    py::object f = py::reinterpret_steal<py::object>(PyFloat_FromDouble(static_cast<double>(rw[r[j]])));
    if (!f) throw py::error_already_set();
    set(rew.ptr(), name, f.ptr());
    const bool done = s == static_cast<std::uint8_t>(AgentStatus::Arrived) ||
                      s == static_cast<std::uint8_t>(AgentStatus::Collided);
    set(term.ptr(), name, done ? Py_True : Py_False);
    set(trunc.ptr(), name, s == static_cast<std::uint8_t>(AgentStatus::Stuck) ? Py_True : Py_False);
    py::object info = py::reinterpret_steal<py::object>(PyDict_New());
    if (!info) throw py::error_already_set();
    set(info.ptr(), k_status, status_names[s]);
    set(infos.ptr(), name, info.ptr());
    sv[j] = s == static_cast<std::uint8_t>(AgentStatus::Active);
  }
  return py::make_tuple(rew, term, trunc, infos, still);
}

}  // namespace

void bind_env(py::module_& m) {
  m.def("_raw_observation_dicts", &raw_observation_dicts, py::arg("names"), py::arg("rows"), py::arg("raw"),
        py::arg("maps"), py::arg("frames"), py::arg("beams"), py::arg("channels"), py::arg("cells"),
        "ParallelEnv's observations: per robot a dict of views of its row of\n"
        "``raw`` (and ``maps``).");
  m.def("_step_dicts", &step_dicts, py::arg("names"), py::arg("rows"), py::arg("rewards"), py::arg("status"),
        "ParallelEnv's per-robot step dicts: (rewards, terminations, truncations,\n"
        "infos, still active).");
  m.def("_parse_commands", &parse_commands, py::arg("actions"), py::arg("index"), py::arg("live"),
        "ParallelEnv's (n, 2) float64 commands from {robot: (v, w)}, or None when\n"
        "one needs the general path.");
  py::class_<PyEnvironment>(m, "Environment",
                            "One scene as a multi-agent environment (mnav/policies/environment.hpp).\n\n"
                            "Observations as the learned policies see them, the paper's reward,\n"
                            "privileged experts. The C++ side of mnav.parallel_env, mnav.gym_env and\n"
                            "mnav.BatchEnv, which are the ones to use; this is for arrays of all\n"
                            "robots at once. Rows are robots, in scenario order. One call at a time\n"
                            "per environment: a call from another thread while one runs raises\n"
                            "ValueError.")
      .def(py::init([](const std::string& observation, py::object params, py::object reward) {
             policies::EnvironmentOptions o;
             o.observation = observation;
             o.params = param_texts(params, "params");
             o.reward = reward_config(reward);
             o.registries = &registries();  // a plugin's laser or map encoder the weights name
             return std::make_unique<PyEnvironment>(o);
           }),
           py::arg("observation") = "local-drl", py::arg("params") = py::none(), py::arg("reward") = py::none(),
           "``observation``: 'local-drl' (laser scans, goal, velocity) or\n"
           "'deepmnavigate' (also the map); ``params``: the plugin's observation\n"
           "parameters (weights, guide, ...), a dict; ``reward``: a dict overriding\n"
           "the paper's terms (arrival 15, collision -15, approaching 2.5, smooth\n"
           "-0.1, smooth_threshold 0.7). ValueError for an unknown observation, term\n"
           "or parameter, or a bad weights file.")
      .def("reset", [](PyEnvironment& e, const Scenario& sc, std::optional<FloatOut> raw, std::optional<FloatOut> maps) {
        e.check_idle();
        e.views.check_no_views("reset", "starting an episode replaces the scene");
        if (raw) {
          const std::size_t n = sc.agents.size(), ms = e.env.observer().map_size();
          float* r = out_rows(*raw, n, e.env.observer().vec_size(), "raw");
          if (ms && !maps) throw Error("", "maps", "needed with raw for an observation with a map");
          float* mp = ms ? out_rows(*maps, n, ms, "maps") : nullptr;
          e.env.reset(sc, {r, n * e.env.observer().vec_size()}, {mp, mp ? n * ms : 0});
          e.out_raw = *raw;
          e.out_maps = maps ? py::object(*maps) : py::object(py::none());
        } else {
          e.env.reset(sc);
          e.out_raw = e.out_maps = py::none();
        }
        e.started = true;
      }, py::arg("scenario"), py::arg("raw").noconvert() = py::none(), py::arg("maps").noconvert() = py::none(),
         "Starts an episode on ``scenario`` and senses the first observation.\n\n"
         "The scenario is validated as files are. With ``raw`` (robots x vec_size)\n"
         "and, for an observation with a map, ``maps`` (robots x map_size),\n"
         "writable C-contiguous float32 arrays, it senses into those. ValueError\n"
         "for a bad scenario or array, or while state() views are alive.")
      .def("step", [](PyEnvironment& e, py::array_t<double, py::array::c_style | py::array::forcecast> actions,
                      FloatOut rewards, std::optional<FloatOut> raw, std::optional<FloatOut> maps) {
        e.check_started("step");
        const std::size_t n = e.env.num_agents(), vs = e.env.observer().vec_size(), ms = e.env.observer().map_size();
        if (actions.ndim() != 2 || static_cast<std::size_t>(actions.shape(0)) != n || actions.shape(1) != 2)
          throw Error("", "actions", "expected shape (" + std::to_string(n) + ", 2), one (v, w) per robot");
        float* r = out_rows(rewards, n, 1, "rewards");
        float* ro = raw ? out_rows(*raw, n, vs, "raw") : nullptr;
        if (raw && ms && !maps) throw Error("", "maps", "needed with raw for an observation with a map");
        float* mo = raw && ms ? out_rows(*maps, n, ms, "maps") : nullptr;
        std::vector<Action> a(n);
        const double* p = actions.data();
        for (std::size_t i = 0; i < n; ++i) a[i] = {p[2 * i], p[2 * i + 1]};
        StepReport rep;
        {
          BusyScope busy(e.busy, &e.env.scene());
          py::gil_scoped_release nogil;
          rep = ro ? e.env.step(a, {r, n}, {ro, n * vs}, {mo, mo ? n * ms : 0}) : e.env.step(a, {r, n});
        }
        if (ro) {
          e.out_raw = *raw;
          e.out_maps = maps ? py::object(*maps) : py::object(py::none());
        } else {
          e.out_raw = e.out_maps = py::none();
        }
        return py::make_tuple(rep.arrived, rep.collided, rep.stuck, rep.active);
      }, py::arg("actions"), py::arg("rewards").noconvert(), py::arg("raw").noconvert() = py::none(),
         py::arg("maps").noconvert() = py::none(),
         "One step with ``actions``: (n, 2) commands, one (v, w) per robot.\n\n"
         "Writes each robot's reward into ``rewards`` (float32, n; 0 for robots\n"
         "not active before the step) and, with ``raw`` (and ``maps``), senses the\n"
         "next observation into those arrays. Returns (arrived, collided, stuck,\n"
         "active): robots that did in this step, and those still active.\n"
         "ValueError for a wrong shape or a non-finite command of an active robot\n"
         "(before anything moves).")
      .def_property_readonly("vec_size", [](PyEnvironment& e) { return e.env.observer().vec_size(); },
                             "Floats per robot of the vector observation: frames x beams scan values,\n"
                             "goal distance and bearing, speed and turn rate.")
      .def_property_readonly("map_size", [](PyEnvironment& e) { return e.env.observer().map_size(); },
                             "Floats per robot of the map: channels x cells x cells (0 without a map).")
      .def("observe", [](PyEnvironment& e, FloatOut scan, FloatOut goal, FloatOut velocity, std::optional<FloatOut> map) {
        e.check_started("observe");
        const auto& ob = e.env.observer();
        const std::size_t n = e.env.num_agents(), vs = ob.vec_size(), ss = vs - 4, ms = ob.map_size();
        float* s = out_rows(scan, n, ss, "scan");
        float* g = out_rows(goal, n, 2, "goal");
        float* v = out_rows(velocity, n, 2, "velocity");
        float* mp = map && ms ? out_rows(*map, n, ms, "map") : nullptr;
        const float* raw = e.env.raw().data();
        for (std::size_t i = 0; i < n; ++i) {
          const float* row = raw + i * vs;
          std::memcpy(s + i * ss, row, ss * sizeof(float));
          g[2 * i] = row[ss];
          g[2 * i + 1] = row[ss + 1];
          v[2 * i] = row[ss + 2];
          v[2 * i + 1] = row[ss + 3];
        }
        if (mp) std::memcpy(mp, e.env.maps().data(), n * ms * sizeof(float));
      }, py::arg("scan").noconvert(), py::arg("goal").noconvert(), py::arg("velocity").noconvert(),
         py::arg("map").noconvert() = py::none(),
         "Copies the last sensed observation into the given arrays.\n\n"
         "The observation sensed at the last reset or step, into writable\n"
         "C-contiguous float32 arrays with one row per robot: ``scan`` (frames x\n"
         "beams values, range / max range, oldest frame first), ``goal`` (distance\n"
         "m, bearing rad), ``velocity`` (v m/s, w rad/s) and, for an observation\n"
         "with a map, ``map`` (channels x cells x cells). ValueError for a wrong\n"
         "array.")
      .def("status", [](PyEnvironment& e) {
        e.check_started("status");
        const auto st = e.env.scene().status();
        py::array_t<std::uint8_t> out(static_cast<py::ssize_t>(st.size()));
        std::memcpy(out.mutable_data(), st.data(), st.size());
        return out;
      }, "Every robot's AgentStatus value now, a uint8 array (a copy).")
      .def("raw", [](PyEnvironment& e) {
        e.check_started("raw");
        const std::size_t n = e.env.num_agents(), vs = e.env.observer().vec_size();
        return py::array_t<float>({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(vs)}, e.env.raw().data());
      }, "The vector observation of every robot as sensed, (n, vec_size) float32,\n"
         "before the networks' normalisation (a copy).")
      .def("expert_actions", [](PyEnvironment& e, py::object policy, py::object params) {
        e.check_started("expert_actions");
        const PolicySpec spec = policy_spec(policy, params, "policy");
        const std::size_t n = e.env.num_agents();
        std::vector<Action> a(n);
        const Registries& reg = registries();  // first use may load plugins: with the GIL
        {
          BusyScope busy(e.busy, &e.env.scene());
          py::gil_scoped_release nogil;
          e.env.expert_actions(spec, reg, a);
        }
        py::array_t<double> out({static_cast<py::ssize_t>(n), py::ssize_t{2}});
        double* p = out.mutable_data();
        for (std::size_t i = 0; i < n; ++i) { p[2 * i] = a[i].a; p[2 * i + 1] = a[i].b; }
        return out;
      }, py::arg("policy"), py::arg("params") = py::none(),
         "The commands a registered policy gives every robot now, (n, 2).\n\n"
         "A float64 array. ``policy``: a name, variant or PolicySpec; ``params``:\n"
         "a dict merged in. A privileged expert (imitation): each expert keeps its\n"
         "state through the episode, so ask policies with a history (the learned\n"
         "ones) every step; at most 16 different experts per episode. ValueError\n"
         "for an unknown policy or a bad parameter.")
      .def("state", [](PyEnvironment& e) {
        e.check_started("state");
        // The views' token keeps this environment alive: its Python object.
        py::object self = py::cast(&e, py::return_value_policy::reference);
        return state_views(e.env.scene(), e.views.token(self));
      }, "Read-only numpy views of the per-agent state (keys as Simulation.state),\n"
         "valid until the next reset (which raises ValueError while they are\n"
         "alive).")
      .def_property_readonly("scene", [](PyEnvironment& e) -> const Scene& {
        e.check_started("scene");
        return e.env.scene();
      }, py::return_value_policy::reference_internal,
         "The scene of the current episode (ValueError before the first reset).")
      .def_property_readonly("num_agents", [](PyEnvironment& e) { return e.started ? e.env.num_agents() : 0; },
                             "Robots in the current episode (0 before the first reset).")
      .def_property_readonly("frames", [](PyEnvironment& e) { return e.env.observer().laser_frames(); },
                             "Laser frames kept per observation (the scan's rows).")
      .def_property_readonly("beams", [](PyEnvironment& e) { return e.env.observer().laser_beams(); },
                             "Laser beams per frame.")
      .def_property_readonly("laser_range", [](PyEnvironment& e) { return e.env.observer().laser_range(); },
                             "The laser's range, m (scan values are range / this).")
      .def_property_readonly("laser_fov", [](PyEnvironment& e) { return e.env.observer().laser_fov(); },
                             "The laser's field of view, rad, centred on the heading.")
      .def_property_readonly("map_cells", [](PyEnvironment& e) { return e.env.observer().map_cells(); },
                             "The map's side in cells (0 without a map).")
      .def_property_readonly("map_channels", [](PyEnvironment& e) { return e.env.observer().map_channels(); },
                             "The map's channels (0 without a map).");

  py::class_<policies::Observer>(m, "Observer",
                                 "What local-drl and deepmnavigate feed their networks.\n\n"
                                 "The laser frames, goal, velocity and map, normalised with a weights\n"
                                 "file's statistics (mnav/policies/observer.hpp), for an embedder's own\n"
                                 "model. Call reset(scene) once per episode, then observe(scene) once per\n"
                                 "step.")
      .def(py::init([](const std::string& network, py::object params) {
             return std::make_unique<policies::Observer>(network, param_texts(params, "params"));
           }),
           py::arg("network"), py::arg("params") = py::none(),
           "The observation of learned plugin ``network`` ('local-drl' or\n"
           "'deepmnavigate') with ``params`` (a dict, the plugin's: weights, the\n"
           "shipped model by default; guide, ...). ValueError for an unknown\n"
           "network, a bad parameter or weights file.")
      .def_property_readonly("vec_size", &policies::Observer::vec_size,
                             "Floats per agent of the vector input: frames x beams scan values, goal\n"
                             "distance (m) and bearing (rad), speed (m/s) and turn rate (rad/s).")
      .def_property_readonly("map_size", &policies::Observer::map_size,
                             "Floats per agent of the map input: channels x cells x cells (0 without a\n"
                             "map).")
      .def_property_readonly("map_cells", &policies::Observer::map_cells, "The map's side in cells (0 without a map).")
      .def_property_readonly("map_channels", &policies::Observer::map_channels, "The map's channels (0 without a map).")
      .def("reset", [](policies::Observer& o, const Scene& s) {
        std::vector<AgentId> ids(s.num_agents());
        for (AgentId i = 0; i < ids.size(); ++i) ids[i] = i;
        o.reset(s, ids);
      }, py::arg("scene"), "Starts an episode for every agent of ``scene``: clears the laser frame\n"
                           "history.")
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
      }, py::arg("scene"),
         "One step's observation of every agent of ``scene``, once per step: a\n"
         "dict of float32 arrays, raw (n, vec_size) as sensed, input (n, vec_size)\n"
         "normalised as the network is given it, and with a map map (n, channels,\n"
         "cells, cells).");
}

}  // namespace mnav::python
