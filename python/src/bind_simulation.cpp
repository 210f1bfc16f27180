// _mnav.Simulation, AgentEvent and run_episode: the episode runner with
// its live changes (docs/embedding.md), from Python.
#include <cctype>
#include <cstdio>
#include <functional>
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
  py::class_<AgentEvent>(m, "AgentEvent",
                         "An agent stopped being active in a step: what Simulation.on_event\n"
                         "handlers receive.")
      .def_readonly("status", &AgentEvent::status, "Why: AgentStatus.ARRIVED, COLLIDED or STUCK.")
      .def_readonly("agent", &AgentEvent::agent, "The agent's id.")
      .def_readonly("time", &AgentEvent::time, "The scene's clock after the step, s.")
      .def("__repr__", [](const AgentEvent& e) {
        char t[32];
        std::snprintf(t, sizeof t, "%.6g", e.time);
        std::string st = to_string(e.status);
        for (char& c : st) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
        return "AgentEvent(agent=" + std::to_string(e.agent) + ", status=AgentStatus." + st + ", time=" + t + ")";
      });

  py::class_<PySimulation>(
      m, "Simulation",
      "An episode run step by step, with live changes between steps.\n\n"
      "    import mnav\n"
      "    sc = mnav.generate_scenario(\"circle\", 20, seed=0)\n"
      "    sim = mnav.Simulation(sc, policy=\"nh-orca\")\n"
      "    sim.on_event(print)              # AgentEvent(agent=3, status=AgentStatus.ARRIVED, time=12.3)\n"
      "    while not sim.scene.done:\n"
      "        report = sim.step()          # {'arrived': 0, 'collided': 0, 'stuck': 0, 'active': 20}\n"
      "    print(sim.metrics())             # success_rate, extra_time, ...\n\n"
      "run() steps to the end at once. Between steps, set_goal, set_pose,\n"
      "set_velocity, set_params, add_agent, remove_agent and set_policy change\n"
      "the scene; each is checked first (ValueError naming the agent's field,\n"
      "nothing changed; docs/embedding.md). The state: state() (numpy views of\n"
      "the per-agent arrays), scene (queries, render), metrics(), trajectory()\n"
      "(with record=True) and warnings. Lengths are in m, times in s, angles in\n"
      "rad.\n\n"
      "step() and run() release the GIL (they keep it while on_event handlers\n"
      "are registered), so simulations run side by side in threads. One call at\n"
      "a time per simulation: a call from another thread while one runs raises\n"
      "ValueError.")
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
           py::arg("step_timeout") = py::none(),
           "Builds the scene and its policies.\n\n"
           "policy: a name, a variant (\"orca:time_horizon=5\") or a PolicySpec that\n"
           "    replaces every agent's policy (None: the scenario's);\n"
           "params: a dict of values merged into the policy's parameters;\n"
           "seed: an integer in [0, 2^64) replacing the scenario's seed;\n"
           "threads: 1..256 workers for the act phase (results do not depend on it);\n"
           "record: keep every step's state for trajectory();\n"
           "step_timeout: seconds a policy's act() may take in one step, past which\n"
           "    the process ends with one line naming it (None: no limit).\n\n"
           "ValueError for an invalid scenario, an unknown policy or a bad\n"
           "parameter.")
      .def("step", [](PySimulation& s) {
        StepReport r;
        s.running([&] { r = s.sim->step(); });  // handlers are Python: then with the GIL
        py::dict d;
        d["arrived"] = r.arrived;
        d["collided"] = r.collided;
        d["stuck"] = r.stuck;
        d["active"] = r.active;
        return d;
      }, "One step (sense, act, integrate); returns what changed.\n\n"
         "{'arrived', 'collided', 'stuck': agents that did in this step, 'active':\n"
         "agents still active after it}. Does nothing once every agent has\n"
         "finished. A policy that fails raises ValueError naming it and the step;\n"
         "an exception in an event handler propagates at once.")
      .def("run", [](PySimulation& s) { s.running([&] { s.sim->run(); }); },
           "Steps until every agent has arrived, collided or got stuck (or was\n"
           "removed).")
      .def_property_readonly("scene", [](PySimulation& s) -> const Scene& { return s.use().scene(); },
                             py::return_value_policy::reference_internal,
                             "The Scene being run (valid while the simulation lives): clock, queries,\n"
                             "render.")
      .def("state", [](PySimulation& s) {
        // The views' token keeps this simulation alive: its Python object.
        py::object self = py::cast(&s, py::return_value_policy::reference);
        return state_views(s.use().scene(), s.views.token(self));
      }, "Read-only numpy views of the per-agent state arrays.\n\n"
         "Keys: x, y (m), theta (rad), v (m/s), w (rad/s), vx, vy (m/s, world\n"
         "frame), goal_x, goal_y (m) as float64, and status (uint8, AgentStatus\n"
         "values). Views, not copies: they show the state after later steps too.\n"
         "add_agent reallocates the arrays, so it raises ValueError while a view\n"
         "is alive; keep a copy (numpy.array(view)) across it.")
      .def_property_readonly("seed", [](PySimulation& s) { return s.use().seed(); },
                             "The episode seed in use (the scenario's, or the one given).")
      .def_property_readonly("wall_seconds", [](PySimulation& s) { return s.use().wall_seconds(); },
                             "Wall-clock seconds spent in step() so far (a measurement: the one output\n"
                             "that differs between identical runs).")
      .def_property_readonly("policy_label", [](PySimulation& s) { return s.use().policy_label(); },
                             "The policies running, as results files name them: 'orca', or\n"
                             "'orca+straight' when groups differ.")
      .def_property_readonly("warnings", [](PySimulation& s) { return s.use().warnings(); },
                             "What the run absorbed without failing, one line each: a policy's\n"
                             "non-finite command (the agent then got 0), a goal from set_goal or\n"
                             "add_agent that `mnav check` would warn about.")
      .def("metrics", [](PySimulation& s) { return compute_metrics(s.use().scene()); },
           "The paper's metrics of the scene now (compute_metrics).")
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
      }, "The recorded run (record=True), as copies: t (samples,) s, and x, y (m),\n"
         "theta (rad), v (m/s), w (rad/s) as float32 and status (uint8), each\n"
         "(samples, agents); sample 0 is the initial state.")
      .def("set_goal", [](PySimulation& s, py::object i, py::object g) { s.use().set_goal(agent_id(i, "agent"), to_vec2(g, "goal")); },
           py::arg("agent"), py::arg("goal"),
           "Gives the agent a new goal (x, y), m; an arrived agent is active again\n"
           "(waypoint chains). Collided, stuck and removed agents keep their status.\n"
           "ValueError for a goal whose disc meets an obstacle or beyond the limits.")
      .def("set_pose", [](PySimulation& s, py::object i, py::object p, double th) {
        s.use().set_pose(agent_id(i, "agent"), to_vec2(p, "position"), th);
      }, py::arg("agent"), py::arg("position"), py::arg("theta"),
         "Moves the agent to ``position`` (x, y), m, with heading ``theta``, rad\n"
         "(a teleport: the path length does not grow). ValueError when the disc\n"
         "would meet an obstacle or overlap another agent.")
      .def("set_velocity", [](PySimulation& s, py::object i, double v, double w) { s.use().set_velocity(agent_id(i, "agent"), v, w); },
           py::arg("agent"), py::arg("v"), py::arg("w"),
           "Sets the agent's current forward speed ``v`` (m/s) and turn rate ``w``\n"
           "(rad/s), within its limits (ValueError otherwise).")
      .def("set_params", [](PySimulation& s, py::object i, const AgentParams& p) { s.use().set_params(agent_id(i, "agent"), p); },
           py::arg("agent"), py::arg("params"),
           "Gives the agent a new radius and limits (AgentParams), checked like a\n"
           "scenario's; a larger disc must still fit where the agent is (ValueError\n"
           "otherwise).")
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
         py::arg("policy") = py::none(),
         "Adds an agent; returns its id (ids are never reused).\n\n"
         "``start``, ``goal``: (x, y) in m; ``theta``: heading, rad; ``params``:\n"
         "AgentParams (the scenario's robot parameters by default); ``policy``:\n"
         "its own name, variant or PolicySpec (None: the run's). ValueError when\n"
         "the start or goal is not clear, the policy is bad, the run is recording,\n"
         "or state() views are alive.")
      .def("remove_agent", [](PySimulation& s, py::object i) { s.use().remove_agent(agent_id(i, "agent")); }, py::arg("agent"),
           "Takes the agent out: its id stays, with status REMOVED; sensors,\n"
           "collisions, queries and the metrics skip it from now on.")
      .def("set_policy", [](PySimulation& s, py::object i, py::object policy, py::object params) {
        s.use().set_policy(agent_id(i, "agent"), policy_spec(policy, params, "policy"));
      }, py::arg("agent"), py::arg("policy"), py::arg("params") = py::none(),
         "Moves the agent to another policy: a name, variant or PolicySpec, with\n"
         "``params`` (a dict) merged in. ValueError for an unknown policy or a bad\n"
         "parameter (nothing changed).")
      .def("on_event", [](PySimulation& s, std::function<void(const AgentEvent&)> f) {
        s.use();
        s.has_handlers = true;
        s.sim->on_event([f](const AgentEvent& e) { f(e); });
      }, py::arg("handler"),
         "Calls ``handler(event)`` when an agent stops being active.\n\n"
         "After each step, with an AgentEvent for every agent that stopped being\n"
         "active in it, in agent order. A handler may make the live changes (e.g.\n"
         "set_goal on arrival). With handlers, step() and run() keep the GIL; an\n"
         "exception in a handler propagates out of step() at once.");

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
        "Runs one episode of ``scenario`` to its end; returns its Metrics.\n\n"
        "Arguments as Simulation's. The GIL is released while it runs, so\n"
        "episodes run side by side in threads. ValueError for an invalid\n"
        "scenario, an unknown policy or a bad parameter.");

}

}  // namespace mnav::python
