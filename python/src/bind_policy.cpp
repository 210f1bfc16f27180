// Policies written in Python (docs/python.md, "Policies in Python"): a
// registry entry whose instances call back into Python, with the GIL taken
// only around the call. Registered once, they run wherever a registry
// policy runs: Simulation, run_episode, bench, per-agent policies in files.
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/params.hpp"
#include "mnav/core/policy.hpp"

namespace mnav::python {

namespace {

// What was registered under each name: a class (one instance per policy
// group) or an object to call (shared). Read and written with the GIL held.
struct PyEntry {
  py::object target;
  bool is_class = false;
};
std::map<std::string, PyEntry>& py_entries() {
  static auto* m = new std::map<std::string, PyEntry>;  // never destroyed: outlives the interpreter's objects
  return *m;
}

// "TypeName: message" of a Python exception (no traceback: one line).
std::string one_line(const py::error_already_set& e) {
  std::string type = "exception";
  if (e.type()) type = py::str(e.type().attr("__name__")).cast<std::string>();
  std::string msg = e.value() ? py::str(e.value()).cast<std::string>() : std::string();
  for (char& c : msg)
    if (c == '\n') c = ' ';
  return msg.empty() ? type : type + ": " + msg;
}

// The one parameter every Python entry declares: which registration it is.
// (A registry factory is a plain function; the name reaches it this way.)
constexpr const char* kKey = "python";

class PyPolicy final : public Policy {
 public:
  PyPolicy(std::string name, py::object obj) : name_(std::move(name)), obj_(std::move(obj)) {
    call_ = py::hasattr(obj_, "act") ? obj_.attr("act") : obj_;
  }
  ~PyPolicy() override {
    py::gil_scoped_acquire gil;
    call_ = py::object();
    obj_ = py::object();
  }

  void reset(const Scene&, std::span<const AgentId> agents, std::uint64_t seed) override {
    py::gil_scoped_acquire gil;
    if (!py::hasattr(obj_, "reset")) return;
    guarded("reset()", [&] { obj_.attr("reset")(py::arg("seed") = seed, py::arg("agents") = ids(agents)); });
  }

  void act(const StepContext& ctx, std::span<const AgentId> agents, std::span<Action> actions) override {
    py::gil_scoped_acquire gil;
    const Scene& s = ctx.scene;
    const std::size_t n = agents.size();
    py::array_t<double> pos({n, std::size_t{2}}), vel({n, std::size_t{2}}), goal({n, std::size_t{2}});
    py::array_t<double> heading(n), radius(n), max_speed(n), max_angular(n);
    py::array_t<bool> holonomic(n), active(n);
    auto P = pos.mutable_unchecked<2>(), V = vel.mutable_unchecked<2>(), G = goal.mutable_unchecked<2>();
    auto H = heading.mutable_unchecked<1>(), R = radius.mutable_unchecked<1>(), S = max_speed.mutable_unchecked<1>(),
         W = max_angular.mutable_unchecked<1>();
    auto K = holonomic.mutable_unchecked<1>(), A = active.mutable_unchecked<1>();
    for (std::size_t k = 0; k < n; ++k) {
      const AgentId i = agents[k];
      const AgentParams& p = s.params(i);
      P(k, 0) = s.px()[i], P(k, 1) = s.py()[i];
      V(k, 0) = s.vx()[i], V(k, 1) = s.vy()[i];
      G(k, 0) = s.goal_x()[i], G(k, 1) = s.goal_y()[i];
      H(k) = s.theta()[i], R(k) = p.radius, S(k) = p.max_speed, W(k) = p.max_angular;
      K(k) = p.kinematics == Kinematics::Holonomic;
      A(k) = s.status(i) == AgentStatus::Active;
    }
    py::dict obs;
    obs["agents"] = ids(agents);
    obs["position"] = pos;
    obs["velocity"] = vel;
    obs["heading"] = heading;
    obs["goal"] = goal;
    obs["radius"] = radius;
    obs["max_speed"] = max_speed;
    obs["max_angular"] = max_angular;
    obs["holonomic"] = holonomic;
    obs["active"] = active;
    obs["time"] = s.time();
    obs["dt"] = s.config().dt;
    obs["step"] = s.steps();
    obs["seed"] = ctx.seed;
    guarded("act()", [&] {
      py::object out = call_(obs);
      py::array_t<double, py::array::c_style | py::array::forcecast> a;
      // Numbers only: an object array (None, strings) would be cast to NaN
      // or fail later, far from the policy that returned it.
      bool numeric = false;
      try {
        // ensure() gives a null array (its error cleared) for what numpy
        // cannot convert, a ragged list for one.
        const py::array arr = py::array::ensure(out);
        const char kind = arr ? arr.dtype().kind() : 'O';
        numeric = kind == 'b' || kind == 'i' || kind == 'u' || kind == 'f';
        if (numeric) a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(out);
      } catch (const py::error_already_set&) {
      }
      if (!numeric || !a || a.ndim() != 2 || static_cast<std::size_t>(a.shape(0)) != n || a.shape(1) != 2)
        throw Error("", "policy '" + name_ + "'",
                    "act() must return one (v, w) or (vx, vy) pair per agent, an array of shape (" +
                        std::to_string(n) + ", 2); got " + py::str(py::repr(out)).cast<std::string>().substr(0, 80));
      const auto r = a.unchecked<2>();
      for (std::size_t k = 0; k < n; ++k) actions[k] = Action{r(k, 0), r(k, 1)};
    });
  }

 private:
  static py::list ids(std::span<const AgentId> agents) {
    py::list l;
    for (AgentId i : agents) l.append(i);
    return l;
  }
  // A Python exception becomes an mnav::Error here, with the GIL still
  // held (its text read now), so nothing of Python's leaves this call.
  template <class F>
  void guarded(const char* what, F&& f) {
    try {
      f();
    } catch (py::error_already_set& e) {
      throw Error("", "policy '" + name_ + "'", std::string(what) + " raised " + one_line(e));
    }
  }

  std::string name_;
  py::object obj_, call_;
};

std::unique_ptr<Policy> make_py_policy(const Params& p) {
  const std::string& name = p.get_string(kKey);
  py::gil_scoped_acquire gil;
  const auto it = py_entries().find(name);
  if (it == py_entries().end()) throw Error("", name, "no Python policy of that name is registered");
  py::object obj = it->second.target;
  if (it->second.is_class) {
    try {
      obj = obj();
    } catch (py::error_already_set& e) {
      throw Error("", "policy '" + name + "'", "its class could not be instantiated: " + one_line(e));
    }
  }
  return std::make_unique<PyPolicy>(name, std::move(obj));
}

}  // namespace

void bind_policy(py::module_& m) {
  m.def("_register_policy", [](const std::string& name, py::object target, bool is_class, const std::string& description) {
    if (name.empty()) throw Error("", "name", "empty policy name");
    if (name.find_first_of(":=, ") != std::string::npos)
      throw Error("", "name", "'" + name + "': a policy name cannot hold ':', '=', ',' or spaces");
    Registries& reg = registries();
    if (reg.policies.contains(name))
      throw Error("", "name", "a policy named '" + name + "' is already registered (from " +
                                  reg.policies.at(name).origin + ")");
    py_entries()[name] = {target, is_class};
    reg.policies.set_origin("python");
    try {
      reg.policies.add({name, description.empty() ? "a policy written in Python" : description,
                        {ParamSpec::text(kKey, name, {name}, "the Python registration (set by mnav.register_policy)")},
                        &make_py_policy});
    } catch (...) {
      reg.policies.set_origin("built-in");
      py_entries().erase(name);
      throw;
    }
    reg.policies.set_origin("built-in");
  }, py::arg("name"), py::arg("target"), py::arg("is_class"), py::arg("description") = "",
        "Registers a Python policy as a registry entry (mnav.register_policy\n"
        "checks its arguments and calls this). ValueError for an empty, malformed\n"
        "or taken name.");
}

}  // namespace mnav::python
