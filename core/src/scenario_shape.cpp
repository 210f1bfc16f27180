// The event-stream shape check of scenario files (scenario_shape.hpp).
#include "scenario_shape.hpp"

#include <algorithm>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include "mnav/core/error.hpp"

namespace mnav {

namespace {

// The shape of a scenario file, checked on yaml-cpp's event stream before
// any node is built (yaml-cpp's node tree costs about 470 bytes per node, so
// a 64 MiB file of "0," elements would need tens of GB): unknown fields at
// every level, more documents than one, a top level that is not a mapping,
// sequences longer than the format allows (start, goal, points; agents,
// obstacles and vertices beyond the limits) and large collections where a
// single value belongs are refused here, naming the field and line, at the
// cost of the text alone. What passes has the format's shape and is read
// by the tree reader, which reports everything else.
class ShapeCheck final : public YAML::EventHandler {
 public:
  ShapeCheck(const std::string& source, const ScenarioLimits& lim) : source_(source), lim_(lim) {}

  void OnDocumentStart(const YAML::Mark&) override {
    if (++documents_ > 1)
      throw Error(source_, "", "the file holds more than one YAML document (a '---' or '...' line ends the first); "
                               "a scenario is one");
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { leaf(m, "", true); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { leaf(m, "", false); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t, const std::string& v) override {
    leaf(m, v, true);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(m, false);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(m, true);
  }
  void OnMapEnd() override { close(); }

 private:
  enum class Kind { Root, Robot, Agents, Agent, Start, Goal, Policy, Params, Obstacles, Polygon, Point, Leaf };
  struct Frame {
    Kind kind = Kind::Root;
    bool map = false;
    std::string field;
    std::size_t count = 0;     // entries (a map's keys, a sequence's elements)
    bool want_key = true;      // a map: the next node is a key
    std::string key;           // a map: the key whose value comes next
    std::size_t nodes = 0;     // nodes below a Leaf's collection
  };

  [[noreturn]] void fail(const std::string& field, const std::string& msg, const YAML::Mark& m) const {
    throw Error(source_, field, msg + " (line " + std::to_string(m.line + 1) + ")");
  }

  static const std::vector<std::string>& known(Kind k) {
    static const std::vector<std::string> root = {"name",  "description", "dt",     "time_limit", "goal_tolerance",
                                                  "collision_tolerance", "robot", "agents", "obstacles", "policy",
                                                  "seed", "generate"},
                                          robot = {"radius", "max_speed", "max_angular", "kinematics"},
                                          agent = {"start", "goal", "radius", "max_speed", "max_angular",
                                                   "kinematics", "policy"},
                                          policy = {"type", "params"}, none = {};
    switch (k) {
      case Kind::Root: return root;
      case Kind::Robot: return robot;
      case Kind::Agent: return agent;
      case Kind::Policy: return policy;
      default: return none;
    }
  }

  // The kind of the node that starts now, below the innermost frame; counts
  // it and checks the parent's limits. `key_text` for a scalar key.
  Kind place(const YAML::Mark& m, bool scalar, const std::string& key_text, std::string& field) {
    if (stack_.empty()) {
      field = "";
      return Kind::Root;
    }
    Frame& f = stack_.back();
    if (f.kind == Kind::Leaf) {
      // Inside a collection where one value belongs: small ones are left to
      // the reader's message, large ones refused here.
      if (++stack_[leaf_base_].nodes > 64) fail(stack_[leaf_base_].field, "expected a single value, got a large collection", m);
      field = f.field;
      return Kind::Leaf;
    }
    if (f.map && f.want_key) {
      if (!scalar) fail(f.field, "keys must be plain names", m);
      const auto& k = known(f.kind);
      const std::string sub = f.field.empty() ? key_text : f.field + "." + key_text;
      if (!k.empty() && std::find(k.begin(), k.end(), key_text) == k.end()) {
        std::string list;
        for (const auto& x : k) list += (list.empty() ? "" : ", ") + x;
        throw Error(source_, sub, "unknown field (line " + std::to_string(m.line + 1) + ") (known: " + list + ")");
      }
      if (f.kind == Kind::Params && ++f.count > 256) fail(f.field, "more than 256 parameters", m);
      f.key = key_text;
      f.want_key = false;
      field = sub;
      return Kind::Leaf;  // the key itself
    }
    if (f.map) {
      f.want_key = true;
      field = f.field.empty() ? f.key : f.field + "." + f.key;
      switch (f.kind) {
        case Kind::Root:
          return f.key == "robot" ? Kind::Robot : f.key == "agents" ? Kind::Agents
                 : f.key == "obstacles" ? Kind::Obstacles : f.key == "policy" ? Kind::Policy : Kind::Leaf;
        case Kind::Agent:
          return f.key == "start" ? Kind::Start : f.key == "goal" ? Kind::Goal
                 : f.key == "policy" ? Kind::Policy : Kind::Leaf;
        case Kind::Policy: return f.key == "params" ? Kind::Params : Kind::Leaf;
        default: return Kind::Leaf;
      }
    }
    const std::size_t i = f.count++;
    field = f.field + "[" + std::to_string(i) + "]";
    switch (f.kind) {
      case Kind::Agents:
        if (i >= lim_.max_agents)
          fail("agents", "more than " + std::to_string(lim_.max_agents) + " agents is absurd", m);
        return Kind::Agent;
      case Kind::Start:
        if (i >= 3) fail(f.field, "expected [x, y] or [x, y, theta], got more than 3 values", m);
        return Kind::Leaf;
      case Kind::Goal:
        if (i >= 2) fail(f.field, "expected [x, y], got more than 2 values", m);
        return Kind::Leaf;
      case Kind::Obstacles:
        if (i >= lim_.max_obstacles)
          fail("obstacles", "more than " + std::to_string(lim_.max_obstacles) + " obstacles is absurd", m);
        return Kind::Polygon;
      case Kind::Polygon:
        if (++vertices_ > lim_.max_vertices) fail(f.field, "too many obstacle vertices in total (absurd file)", m);
        return Kind::Point;
      case Kind::Point:
        if (i >= 2) fail(f.field, "expected [x, y], got more than 2 values", m);
        return Kind::Leaf;
      default: return Kind::Leaf;
    }
  }

  void leaf(const YAML::Mark& m, const std::string& v, bool scalar) {
    std::string field;
    const Kind k = place(m, scalar, v, field);
    if (stack_.empty() && k == Kind::Root)
      fail("", std::string("a scenario is a mapping at top level, got ") + (v.empty() ? "nothing" : "a scalar"), m);
  }

  void open(const YAML::Mark& m, bool map) {
    std::string field;
    Kind k = place(m, false, "", field);
    if (k == Kind::Root && !map) fail("", "a scenario is a mapping at top level, got a sequence", m);
    if (k == Kind::Leaf && (stack_.empty() || stack_.back().kind != Kind::Leaf)) leaf_base_ = stack_.size();
    Frame f;
    f.kind = k;
    f.map = map;
    f.field = field;
    stack_.push_back(std::move(f));
  }

  void close() { stack_.pop_back(); }

  const std::string& source_;
  const ScenarioLimits& lim_;
  std::vector<Frame> stack_;
  std::size_t leaf_base_ = 0;
  std::size_t vertices_ = 0;
  int documents_ = 0;
};

}  // namespace

void check_scenario_shape(std::istream& in, const std::string& source, const ScenarioLimits& lim) {
  YAML::Parser parser(in);
  ShapeCheck check(source, lim);
  while (parser.HandleNextDocument(check)) {
  }
}

}  // namespace mnav
