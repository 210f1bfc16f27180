// Shared between the translation units of the _mnav extension.
#pragma once

#include <map>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "mnav/core/registry.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/scene.hpp"

namespace mnav::python {

namespace py = pybind11;

/// The process's registries: every built-in, plus the plugins of
/// MNAV_PLUGIN_PATH (loaded on first use) and those given to load_plugin.
Registries& registries();

/// A Python value given for a parameter as the text the registries parse
/// (bool -> true/false, int, float with 17 significant digits, str).
std::string param_text(const py::handle& v, const std::string& field);
std::map<std::string, std::string> param_texts(const py::object& dict, const std::string& field);
/// "orca", "orca:time_horizon=5:neighbor_dist=10" (the CLI's variant
/// syntax) or a PolicySpec; `params` merged in (the variant's values win).
PolicySpec policy_spec(const py::object& policy, const py::object& params, const std::string& field);

/// Read-only numpy views of a scene's per-agent arrays, valid while the
/// agent set does not grow. The views share one token (their numpy base),
/// which keeps `owner` alive; the owner keeps a weak reference to it, so it
/// can tell whether any view is still alive (`views_alive`) and refuse a
/// change that would reallocate the arrays under them.
struct ViewToken {
  py::object owner;
};
struct ViewGuard {
  py::object token_ref;  // weakref or None
  py::object token(const py::object& owner);
  bool views_alive() const;
  /// Throws ValueError naming `what` (and why it reallocates) when views are alive.
  void check_no_views(const std::string& what,
                      const std::string& why = "adding an agent reallocates the arrays under them") const;
};
py::dict state_views(const Scene& scene, const py::object& token);

/// Marks an object busy while one of its calls runs with the GIL released
/// (declare it before the py::gil_scoped_release: the flag is set and
/// cleared with the GIL held), so that another thread's call is refused.
/// With `scene`, that scene is marked busy too: the Scene objects Python
/// holds (`Simulation.scene`, `Environment.scene`) refuse every call from
/// another thread while their owner runs (scene_idle()); the running
/// thread itself (an event handler) may still read it.
class BusyScope {
 public:
  explicit BusyScope(bool& flag, const Scene* scene = nullptr);
  ~BusyScope();
  BusyScope(const BusyScope&) = delete;
  BusyScope& operator=(const BusyScope&) = delete;

 private:
  bool& flag_;
  bool was_;
  const Scene* scene_;
  bool inserted_;
};
/// Throws mnav::Error (ValueError) when `s` belongs to an owner whose call
/// is running in another thread. Call with the GIL held.
const Scene& scene_idle(const Scene& s);

/// (x, y) from any sequence of two numbers; mnav::Error naming `field` else.
Vec2 to_vec2(const py::handle& h, const std::string& field);
/// A sequence of (x, y) points; errors name `field[k]`.
std::vector<Vec2> to_points(const py::handle& h, const std::string& field);
/// The scene drawn as an RGB array (height, width, 3).
py::array_t<std::uint8_t> frame_array(const Scene& scene, int width, int height);
py::tuple from_vec2(Vec2 v);
/// An agent id from a Python integer (numpy integers too); mnav::Error
/// (ValueError) naming `field` for a negative, huge or non-integer value.
AgentId agent_id(const py::handle& h, const std::string& field);

void bind_env(py::module_& m);
void bind_scene(py::module_& m);
void bind_scenario(py::module_& m);
/// Simulation, AgentEvent and run_episode (bind_simulation.cpp).
void bind_simulation(py::module_& m);
/// Policies written in Python: mnav._register_policy (bind_policy.cpp).
void bind_policy(py::module_& m);

}  // namespace mnav::python
