// _mnav's scenario types: statuses and kinematics, agent parameters, the
// scene's settings, policy and agent specs, Scenario, and the scenario
// functions (load, parse, generate, the families).
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"
#include "mnav/core/io.hpp"
#include "mnav/core/limits.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/render/render.hpp"

namespace mnav::python {

void bind_scenario(py::module_& m) {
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
      .def("save",
           [](const Scenario& s, const std::string& path) {
             validate_scenario(s);  // a file the loader would refuse is not written
             if (s.seed > limits::kMaxSeed)
               throw Error(s.source, "seed", "a file's seed is at most 2^62 = 4611686018427387904 (as --seed); "
                                             "run larger seeds from Python");
             write_file_atomic(path, to_yaml(s));
           },
           py::arg("path"), "Checks it (validate()) and writes to_yaml() to the file ``path``\n"
                            "(atomically: a reader never sees half a file). ValueError naming the\n"
                            "field, and nothing written, for a scenario the loader would refuse.")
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
}

}  // namespace mnav::python
