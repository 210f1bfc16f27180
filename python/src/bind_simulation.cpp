// _mnav.Simulation, AgentEvent and run_episode: the episode runner with
// its live changes (docs/embedding.md), from Python.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/metrics.hpp"
#include "mnav/core/simulation.hpp"

namespace mnav::python {

namespace {

RunOptions run_options(const py::object& policy, const py::object& params, const py::object& seed,
                       std::size_t threads, bool record, const py::object& step_timeout) {
  if (threads < 1 || threads > 256) throw Error("", "threads", "must be in 1..256");
  RunOptions o;
  if (!step_timeout.is_none()) {
    const double t = py::isinstance<py::bool_>(step_timeout) ? -1.0 : py::float_(step_timeout).cast<double>();
    if (!(t > 0.0 && t <= 1e6)) throw Error("", "step_timeout", "expected seconds in (0, 1e6] or None");
    o.step_timeout = t;
  }
  o.threads = threads;
  o.record = record;
  if (!policy.is_none()) {
    const PolicySpec spec = policy_spec(policy, py::none(), "policy");
    o.policy = spec.type;
    o.params = spec.params;
  }
  for (const auto& [k, v] : param_texts(params, "params")) o.params[k] = v;
  if (!seed.is_none()) {
    if (!py::isinstance<py::int_>(seed) || py::isinstance<py::bool_>(seed) || seed < py::int_(0) ||
        seed >= py::int_(py::reinterpret_steal<py::object>(PyLong_FromUnsignedLongLong(~0ull))) + py::int_(1))
      throw Error("", "seed", "expected an integer in [0, 2^64)");
    o.seed = seed.cast<std::uint64_t>();
  }
  return o;
}

// Simulation with what Python needs beside it. Every method goes through
// use(): while step() or run() runs (the GIL released, or Python event
// handlers called from it), a call from another thread raises ValueError
// ("in use by another thread"); the handlers' own thread may make the live
// changes they are for.
struct PySimulation {
  Scenario scenario;  // the Simulation reads it only while being built; kept for repr
  std::unique_ptr<Simulation> sim;
  ViewGuard views;
  bool has_handlers = false;
  bool busy = false;               // step() or run() is running
  unsigned long busy_thread = 0;   // the thread running it
  Simulation& use() {
    if (busy && busy_thread != PyThread_get_thread_ident())
      throw Error("", "Simulation", "in use by another thread (one call at a time per simulation)");
    return *sim;
  }
  // Runs f marked busy: with the GIL released, or with it held when Python
  // handlers will be called.
  template <class F>
  void running(F&& f) {
    use();
    const unsigned long before = busy_thread;
    busy_thread = PyThread_get_thread_ident();
    BusyScope scope(busy, &sim->scene());
    struct Restore {
      unsigned long& t;
      unsigned long v;
      ~Restore() { t = v; }
    } restore{busy_thread, before};
    if (has_handlers) {
      f();
      return;
    }
    py::gil_scoped_release nogil;
    f();
  }
};

}  // namespace

void bind_simulation(py::module_& m) {
  py::class_<AgentEvent>(m, "AgentEvent")
      .def_readonly("status", &AgentEvent::status)
      .def_readonly("agent", &AgentEvent::agent)
      .def_readonly("time", &AgentEvent::time);

  py::class_<PySimulation>(m, "Simulation", "The episode runner with its live changes (docs/embedding.md)")
      .def(py::init([](const Scenario& sc, py::object policy, py::object params, py::object seed, std::size_t threads,
                       bool record, py::object step_timeout) {
             validate_scenario(sc);  // files are checked when read; scenarios built in code here
             auto s = std::make_unique<PySimulation>();
             s->scenario = sc;
             s->sim = std::make_unique<Simulation>(s->scenario, registries(),
                                                   run_options(policy, params, seed, threads, record, step_timeout));
             return s;
           }),
           py::arg("scenario"), py::arg("policy") = py::none(), py::arg("params") = py::none(),
           py::arg("seed") = py::none(), py::arg("threads") = 1, py::arg("record") = false,
           py::arg("step_timeout") = py::none())
      .def("step", [](PySimulation& s) {
        StepReport r;
        s.running([&] { r = s.sim->step(); });  // handlers are Python: then with the GIL
        py::dict d;
        d["arrived"] = r.arrived;
        d["collided"] = r.collided;
        d["stuck"] = r.stuck;
        d["active"] = r.active;
        return d;
      }, "one step (sense, act, integrate); what changed")
      .def("run", [](PySimulation& s) { s.running([&] { s.sim->run(); }); }, "steps until every agent has arrived, collided or got stuck")
      .def_property_readonly("scene", [](PySimulation& s) -> const Scene& { return s.use().scene(); },
                             py::return_value_policy::reference_internal)
      .def("state", [](py::object self) {
        auto& s = self.cast<PySimulation&>();
        return state_views(s.use().scene(), s.views.token(self));
      }, "read-only numpy views of the per-agent state: x, y, theta, v, w, vx, vy, goal_x, goal_y, status "
         "(uint8, AgentStatus values); valid until the next add_agent, which refuses while they are alive")
      .def_property_readonly("seed", [](PySimulation& s) { return s.use().seed(); })
      .def_property_readonly("wall_seconds", [](PySimulation& s) { return s.use().wall_seconds(); },
                             "Wall-clock seconds spent in step() so far (a measurement).")
      .def_property_readonly("policy_label", [](PySimulation& s) { return s.use().policy_label(); })
      .def_property_readonly("warnings", [](PySimulation& s) { return s.use().warnings(); })
      .def("metrics", [](PySimulation& s) { return compute_metrics(s.use().scene()); })
      .def("trajectory", [](PySimulation& s) {
        const Trajectory& tr = s.use().trajectory();
        const py::ssize_t ns = static_cast<py::ssize_t>(tr.samples()), n = static_cast<py::ssize_t>(tr.agents);
        py::dict d;
        d["t"] = py::array_t<double>(ns, tr.t.data());
        auto grid = [&](const std::vector<float>& v) { return py::array_t<float>({ns, n}, v.data()); };
        d["x"] = grid(tr.x);
        d["y"] = grid(tr.y);
        d["theta"] = grid(tr.theta);
        d["v"] = grid(tr.v);
        d["w"] = grid(tr.w);
        d["status"] = py::array_t<std::uint8_t>({ns, n}, reinterpret_cast<const std::uint8_t*>(tr.status.data()));
        return d;
      }, "the recorded run (record=True): t (samples), x, y, theta, v, w, status (samples x agents), copies")
      .def("set_goal", [](PySimulation& s, py::object i, py::object g) { s.use().set_goal(agent_id(i, "agent"), to_vec2(g, "goal")); },
           py::arg("agent"), py::arg("goal"))
      .def("set_pose", [](PySimulation& s, py::object i, py::object p, double th) {
        s.use().set_pose(agent_id(i, "agent"), to_vec2(p, "position"), th);
      }, py::arg("agent"), py::arg("position"), py::arg("theta"))
      .def("set_velocity", [](PySimulation& s, py::object i, double v, double w) { s.use().set_velocity(agent_id(i, "agent"), v, w); },
           py::arg("agent"), py::arg("v"), py::arg("w"))
      .def("set_params", [](PySimulation& s, py::object i, const AgentParams& p) { s.use().set_params(agent_id(i, "agent"), p); },
           py::arg("agent"), py::arg("params"))
      .def("add_agent", [](PySimulation& s, py::object start, py::object goal, double theta,
                           std::optional<AgentParams> params, py::object policy) {
        s.use();
        s.views.check_no_views("add_agent");
        AgentSpec a;
        a.start = to_vec2(start, "start");
        a.goal = to_vec2(goal, "goal");
        a.theta = theta;
        a.params = params ? *params : s.scenario.robot;
        if (!policy.is_none()) a.policy = policy_spec(policy, py::none(), "policy");
        return s.use().add_agent(a);
      }, py::arg("start"), py::arg("goal"), py::arg("theta") = 0.0, py::arg("params") = py::none(),
         py::arg("policy") = py::none(), "a new agent (the scenario's robot parameters by default); its id")
      .def("remove_agent", [](PySimulation& s, py::object i) { s.use().remove_agent(agent_id(i, "agent")); }, py::arg("agent"))
      .def("set_policy", [](PySimulation& s, py::object i, py::object policy, py::object params) {
        s.use().set_policy(agent_id(i, "agent"), policy_spec(policy, params, "policy"));
      }, py::arg("agent"), py::arg("policy"), py::arg("params") = py::none())
      .def("on_event", [](PySimulation& s, py::function f) {
        s.use();
        s.has_handlers = true;
        s.sim->on_event([f](const AgentEvent& e) { f(e); });
      }, py::arg("handler"), "handler(event) after each step for each agent that stopped being active");

  m.def("run_episode", [](const Scenario& sc, py::object policy, py::object params, py::object seed,
                          std::size_t threads, py::object step_timeout) {
    validate_scenario(sc);
    Simulation sim(sc, registries(), run_options(policy, params, seed, threads, false, step_timeout));
    {
      py::gil_scoped_release nogil;
      sim.run();
    }
    return compute_metrics(sim.scene());
  }, py::arg("scenario"), py::arg("policy") = py::none(), py::arg("params") = py::none(),
        py::arg("seed") = py::none(), py::arg("threads") = 1, py::arg("step_timeout") = py::none(),
        "runs one episode to its end (the GIL released: episodes run side by side in threads); its metrics");

}

}  // namespace mnav::python
