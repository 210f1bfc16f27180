// _mnav's Scene: a scene's state, queries and picture, each call refused
// while the scene's owner runs in another thread (docs/python.md).
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/render/render.hpp"

namespace mnav::python {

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
