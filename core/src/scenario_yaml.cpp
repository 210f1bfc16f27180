// Scenario files: YAML in, validated Scenario out, and back to YAML.
// Every error names the file and the field path (e.g. agents[3].start[1]).
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <streambuf>

#include <yaml-cpp/yaml.h>

#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"
#include "mnav/core/parallel.hpp"
#include "mnav/core/params.hpp"
#include "mnav/core/scenario.hpp"
#include "scenario_shape.hpp"

namespace mnav {

namespace {

// YAML::LoadAll under a deadline (yaml-cpp 0.7 loops forever on some
// malformed inputs that check_yaml_text does not catch; fuzzing found
// several): 5 s plus 2 s per MiB.
// An istream over a string without copying it.
struct StringViewBuf : std::streambuf {
  explicit StringViewBuf(const std::string& s) {
    char* p = const_cast<char*>(s.data());
    setg(p, p, p + s.size());
  }
};

std::vector<YAML::Node> load_yaml_all(const std::string& text, const std::string& source,
                                      const ScenarioLimits* shape = nullptr) {
  auto job = std::make_shared<std::pair<std::string, std::vector<YAML::Node>>>(text, std::vector<YAML::Node>{});
  std::exception_ptr err;
  const double budget = (5.0 + 2.0 * static_cast<double>(text.size()) / (1 << 20)) * deadline_scale();
  // The job owns copies of what it reads: on a timeout it is left running.
  std::shared_ptr<const ScenarioLimits> lim = shape ? std::make_shared<ScenarioLimits>(*shape) : nullptr;
  auto src = std::make_shared<std::string>(source);
  if (!run_with_deadline(
          [job, lim, src] {
            if (lim) {
              StringViewBuf buf(job->first);
              std::istream in(&buf);
              check_scenario_shape(in, *src, *lim);
            }
            job->second = YAML::LoadAll(job->first);
          },
          budget, err))
    throw Error(source, "", "not valid YAML: the YAML parser did not finish in " + std::to_string(static_cast<int>(budget)) +
                                " s (yaml-cpp 0.7 loops on some malformed inputs)");
  if (err) std::rethrow_exception(err);
  return std::move(job->second);
}

const char* node_kind(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null: return "nothing";
    case YAML::NodeType::Scalar: return "a scalar";
    case YAML::NodeType::Sequence: return "a sequence";
    case YAML::NodeType::Map: return "a mapping";
    default: return "an undefined node";
  }
}

std::string line_of(const YAML::Node& n) {
  const auto m = n.Mark();
  if (m.line < 0) return "";
  return " (line " + std::to_string(m.line + 1) + ")";
}

// " (line N)" of the agent or obstacle a validation error names
// ("agents[3].start", "obstacles[1]"), for the errors found after reading.
std::string line_of_field(const YAML::Node& root, const std::string& field) {
  for (const char* list : {"agents", "obstacles"}) {
    const std::string head = std::string(list) + "[";
    if (field.rfind(head, 0) != 0) continue;
    std::size_t k = 0, at = head.size();
    if (at >= field.size() || !std::isdigit(static_cast<unsigned char>(field[at]))) return "";
    while (at < field.size() && std::isdigit(static_cast<unsigned char>(field[at])) && k < (1u << 30))
      k = 10 * k + static_cast<std::size_t>(field[at++] - '0');
    if (!root.IsMap() || !root[list] || !root[list].IsSequence() || k >= root[list].size()) return "";
    return line_of(root[list][k]);
  }
  return "";
}

// Walks one YAML tree, recording the field path for messages.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& msg) const {
    throw Error(source_, field, msg);
  }

  void expect_map(const YAML::Node& n, const std::string& field) const {
    if (!n.IsMap()) fail(field, std::string("expected a mapping, got ") + node_kind(n) + line_of(n));
  }
  void expect_seq(const YAML::Node& n, const std::string& field) const {
    if (!n.IsSequence())
      fail(field, std::string("expected a sequence, got ") + node_kind(n) + line_of(n));
  }

  // Refuses keys outside `known` (a typo must not pass silently).
  void check_keys(const YAML::Node& n, const std::string& field,
                  std::initializer_list<const char*> known) const {
    std::set<std::string> seen;
    for (const auto& kv : n) {
      if (!kv.first.IsScalar()) fail(field, "keys must be plain names" + line_of(kv.first));
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) fail(join(field, key), "given twice" + line_of(kv.first));
      bool ok = false;
      for (const char* k : known) ok = ok || key == k;
      if (!ok) {
        std::string list;
        for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
        fail(join(field, key), "unknown field" + line_of(kv.first) + " (known: " + list + ")");
      }
    }
  }

  double number(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) fail(field, std::string("expected a number, got ") + node_kind(n) + line_of(n));
    const std::string& t = n.Scalar();
    if (!numeric_tag(n)) fail(field, "expected a number, got the string '" + t + "'" + line_of(n));
    double v = 0;
    if (!parse_number(t, v)) fail(field, "expected a finite decimal number, got '" + t + "'" + line_of(n));
    return v;
  }

  // A plain scalar or one tagged !!int / !!float; not quoted, not !!str.
  static bool numeric_tag(const YAML::Node& n) {
    const std::string& g = n.Tag();
    return g == "?" || g == "tag:yaml.org,2002:int" || g == "tag:yaml.org,2002:float";
  }

  double positive(const YAML::Node& n, const std::string& field, double max) const {
    const double v = number(n, field);
    if (!(v > 0.0)) fail(field, "must be > 0, got " + n.Scalar());
    if (v > max) fail(field, "absurdly large: " + n.Scalar() + " (at most " + fmt(max) + ")");
    return v;
  }

  std::string text(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) fail(field, std::string("expected a string, got ") + node_kind(n) + line_of(n));
    return n.Scalar();
  }

  // A seed: at most limits::kMaxSeed, as --seed and --first-seed.
  std::uint64_t seed(const YAML::Node& n, const std::string& field) const {
    const std::uint64_t v = unsigned_int(n, field);
    if (v > limits::kMaxSeed) fail(field, "at most 2^62 = 4611686018427387904 (as --seed), got " + n.Scalar());
    return v;
  }
  std::uint64_t unsigned_int(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) fail(field, std::string("expected an integer, got ") + node_kind(n));
    const std::string& t = n.Scalar();
    bool ok = numeric_tag(n) && !t.empty() && t.size() <= 20;
    for (char c : t) ok = ok && c >= '0' && c <= '9';
    errno = 0;
    char* end = nullptr;
    const unsigned long long v = ok ? std::strtoull(t.c_str(), &end, 10) : 0;
    if (!ok || errno == ERANGE) fail(field, "expected a non-negative integer, got '" + t + "'" + line_of(n));
    return v;
  }

  Vec2 point(const YAML::Node& n, const std::string& field, double max_coord) const {
    expect_seq(n, field);
    if (n.size() != 2) fail(field, "expected [x, y], got " + std::to_string(n.size()) + " values");
    Vec2 p{number(n[0], field + "[0]"), number(n[1], field + "[1]")};
    check_coord(p.x, field + "[0]", max_coord);
    check_coord(p.y, field + "[1]", max_coord);
    return p;
  }

  void check_coord(double v, const std::string& field, double max_coord) const {
    if (std::abs(v) > max_coord) fail(field, "coordinate " + fmt(v) + " is absurdly far (|x| <= " + fmt(max_coord) + ")");
  }

  static std::string join(const std::string& a, const std::string& b) {
    return a.empty() ? b : a + "." + b;
  }
  static std::string fmt(double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  }
  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

Kinematics read_kinematics(const Reader& r, const YAML::Node& n, const std::string& field) {
  const std::string k = r.text(n, field);
  if (k == "differential") return Kinematics::Differential;
  if (k == "holonomic") return Kinematics::Holonomic;
  r.fail(field, "expected differential or holonomic, got '" + k + "'");
}

// Reads radius/max_speed/max_angular/kinematics present in `n` into `p`.
void read_robot_fields(const Reader& r, const YAML::Node& n, const std::string& field,
                       AgentParams& p) {
  if (n["radius"]) p.radius = r.positive(n["radius"], field + ".radius", 1000.0);
  if (n["max_speed"]) p.max_speed = r.positive(n["max_speed"], field + ".max_speed", 1000.0);
  if (n["max_angular"]) p.max_angular = r.positive(n["max_angular"], field + ".max_angular", 1000.0);
  if (n["kinematics"]) p.kinematics = read_kinematics(r, n["kinematics"], field + ".kinematics");
}

PolicySpec read_policy(const Reader& r, const YAML::Node& n, const std::string& field) {
  PolicySpec spec;
  if (n.IsScalar()) {
    spec.type = n.Scalar();
  } else {
    r.expect_map(n, field);
    r.check_keys(n, field, {"type", "params"});
    if (!n["type"]) r.fail(field + ".type", "missing (the policy's registry name)");
    spec.type = r.text(n["type"], field + ".type");
    if (n["params"]) {
      const YAML::Node& ps = n["params"];
      if (!ps.IsNull()) {
        r.expect_map(ps, field + ".params");
        for (const auto& kv : ps) {
          const std::string key = r.text(kv.first, field + ".params");
          if (spec.params.count(key)) r.fail(field + ".params." + key, "given twice" + line_of(kv.first));
          spec.params[key] = r.text(kv.second, field + ".params." + key);
        }
      }
    }
  }
  if (spec.type.empty()) r.fail(field + ".type", "empty policy name");
  return spec;
}

Scenario read_scenario(const Reader& r, const YAML::Node& root, const ScenarioLimits& lim) {
  Scenario s;
  s.source = r.source();
  if (!root.IsMap()) r.fail("", std::string("a scenario is a mapping at top level, got ") + node_kind(root));
  r.check_keys(root, "", {"name", "description", "dt", "time_limit", "goal_tolerance", "collision_tolerance", "robot",
                          "agents", "obstacles", "policy", "seed", "generate"});
  // The compact form: a family's generator places the agents and obstacles
  // (docs/scenario-format.md, "Generated scenes"); the file's other keys
  // override what the generator set.
  const bool generated = static_cast<bool>(root["generate"]);
  AgentParams generated_robot;
  if (generated) {
    const YAML::Node& g = root["generate"];
    r.expect_map(g, "generate");
    r.check_keys(g, "generate", {"family", "agents", "seed"});
    for (const char* list : {"agents", "obstacles"})
      if (root[list]) r.fail(list, "cannot be given with generate: (the generator places the agents and obstacles)");
    if (!g["family"]) r.fail("generate.family", "missing (a scenario family: mnav scenario lists them)");
    if (!g["agents"]) r.fail("generate.agents", "missing (number of agents)");
    const std::string family = r.text(g["family"], "generate.family");
    const std::uint64_t n = r.unsigned_int(g["agents"], "generate.agents");
    if (n < 1 || n > lim.max_agents)
      r.fail("generate.agents", std::to_string(n) + " agents: expected 1 to " + std::to_string(lim.max_agents));
    const std::uint64_t seed = g["seed"] ? r.seed(g["seed"], "generate.seed") : 0;
    try {
      s = generate_scenario(family, static_cast<int>(n), seed);
    } catch (const Error& e) {
      r.fail(e.field() == "--agents" ? "generate.agents" : "generate.family", e.message());
    }
    s.source = r.source();
    generated_robot = s.robot;
  }
  if (root["name"]) s.name = r.text(root["name"], "name");
  if (root["dt"]) s.config.dt = r.positive(root["dt"], "dt", 10.0);
  if (root["time_limit"]) s.config.time_limit = r.positive(root["time_limit"], "time_limit", 1.0e7);
  if (s.config.time_limit / s.config.dt > lim.max_steps)
    r.fail("time_limit", "time_limit / dt = " + Reader::fmt(s.config.time_limit / s.config.dt) +
                             " steps is absurd (at most " + Reader::fmt(lim.max_steps) + ")");
  if (root["goal_tolerance"])
    s.config.goal_tolerance = r.positive(root["goal_tolerance"], "goal_tolerance", 1000.0);
  if (root["collision_tolerance"]) {
    const double v = r.number(root["collision_tolerance"], "collision_tolerance");
    if (v < 0.0 || v > 1000.0) r.fail("collision_tolerance", "must be in [0, 1000] m");
    s.config.collision_tolerance = v;
  }
  if (root["seed"]) s.seed = r.seed(root["seed"], "seed");
  if (root["robot"]) {
    const YAML::Node& rb = root["robot"];
    r.expect_map(rb, "robot");
    r.check_keys(rb, "robot", {"radius", "max_speed", "max_angular", "kinematics"});
    read_robot_fields(r, rb, "robot", s.robot);
  }
  if (root["policy"]) s.policy = read_policy(r, root["policy"], "policy");
  if (generated) {
    // A robot given in the file replaces the generator's wherever an agent
    // has the generator's value.
    for (auto& a : s.agents) {
      auto& p = a.params;
      if (p.radius == generated_robot.radius) p.radius = s.robot.radius;
      if (p.max_speed == generated_robot.max_speed) p.max_speed = s.robot.max_speed;
      if (p.max_angular == generated_robot.max_angular) p.max_angular = s.robot.max_angular;
      if (p.kinematics == generated_robot.kinematics) p.kinematics = s.robot.kinematics;
    }
    return s;
  }

  if (!root["agents"]) r.fail("agents", "missing (a sequence of {start: [x, y, theta], goal: [x, y]})");
  const YAML::Node& agents = root["agents"];
  r.expect_seq(agents, "agents");
  if (agents.size() == 0) r.fail("agents", "empty: a scenario needs at least one agent");
  if (agents.size() > lim.max_agents)
    r.fail("agents", std::to_string(agents.size()) + " agents is absurd (at most " +
                         std::to_string(lim.max_agents) + ")");
  s.agents.reserve(agents.size());
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const std::string f = "agents[" + std::to_string(i) + "]";
    const YAML::Node& a = agents[i];
    r.expect_map(a, f);
    r.check_keys(a, f, {"start", "goal", "radius", "max_speed", "max_angular", "kinematics", "policy"});
    AgentSpec spec;
    spec.params = s.robot;
    if (!a["start"]) r.fail(f + ".start", "missing ([x, y, theta])");
    if (!a["goal"]) r.fail(f + ".goal", "missing ([x, y])");
    const YAML::Node& st = a["start"];
    r.expect_seq(st, f + ".start");
    if (st.size() != 3 && st.size() != 2)
      r.fail(f + ".start", "expected [x, y, theta] or [x, y], got " + std::to_string(st.size()) + " values");
    spec.start = {r.number(st[0], f + ".start[0]"), r.number(st[1], f + ".start[1]")};
    r.check_coord(spec.start.x, f + ".start[0]", lim.max_coordinate);
    r.check_coord(spec.start.y, f + ".start[1]", lim.max_coordinate);
    spec.goal = r.point(a["goal"], f + ".goal", lim.max_coordinate);
    if (st.size() == 3) {
      spec.theta = r.number(st[2], f + ".start[2]");
      if (std::abs(spec.theta) > 1.0e4) r.fail(f + ".start[2]", "heading is absurd (radians expected)");
    } else {
      // No heading given: face the goal.
      spec.theta = std::atan2(spec.goal.y - spec.start.y, spec.goal.x - spec.start.x);
    }
    read_robot_fields(r, a, f, spec.params);
    if (a["policy"]) spec.policy = read_policy(r, a["policy"], f + ".policy");
    s.agents.push_back(std::move(spec));
  }

  if (root["obstacles"] && !root["obstacles"].IsNull()) {
    const YAML::Node& obs = root["obstacles"];
    r.expect_seq(obs, "obstacles");
    if (obs.size() > lim.max_obstacles)
      r.fail("obstacles", std::to_string(obs.size()) + " obstacles is absurd");
    std::size_t vertices = 0;
    for (std::size_t k = 0; k < obs.size(); ++k) {
      const std::string f = "obstacles[" + std::to_string(k) + "]";
      r.expect_seq(obs[k], f);
      vertices += obs[k].size();
      if (vertices > lim.max_vertices) r.fail(f, "too many obstacle vertices in total (absurd file)");
      std::vector<Vec2> pts;
      for (std::size_t j = 0; j < obs[k].size(); ++j)
        pts.push_back(r.point(obs[k][j], f + "[" + std::to_string(j) + "]", lim.max_coordinate));
      try {
        s.obstacles.push_back(normalize_polygon(pts, f));
      } catch (const Error& e) {
        throw Error(r.source(), e.field(), e.message() + line_of(obs[k]));
      }
    }
  }
  return s;
}

std::string agent_name(std::size_t i) { return "agents[" + std::to_string(i) + "]"; }

}  // namespace

void validate_scenario(const Scenario& s, const ScenarioLimits& lim) {
  const std::string& src = s.source;
  auto fail = [&](const std::string& field, const std::string& msg) { throw Error(src, field, msg); };
  const auto& c = s.config;
  if (!(c.dt > 0.0) || !std::isfinite(c.dt)) fail("dt", "must be a finite number > 0");
  if (!(c.time_limit > 0.0) || !std::isfinite(c.time_limit)) fail("time_limit", "must be a finite number > 0");
  if (!(c.goal_tolerance > 0.0) || !std::isfinite(c.goal_tolerance))
    fail("goal_tolerance", "must be a finite number > 0");
  if (c.time_limit / c.dt > lim.max_steps) fail("time_limit", "time_limit / dt is absurd");
  if (!(c.collision_tolerance >= 0.0) || !std::isfinite(c.collision_tolerance))
    fail("collision_tolerance", "must be a finite number >= 0");
  if (s.agents.empty()) fail("agents", "empty: a scenario needs at least one agent");
  if (s.agents.size() > lim.max_agents) fail("agents", "too many agents");
  for (std::size_t i = 0; i < s.agents.size(); ++i) {
    const auto& a = s.agents[i];
    const auto& p = a.params;
    for (double v : {a.start.x, a.start.y, a.goal.x, a.goal.y, a.theta})
      if (!std::isfinite(v) || std::abs(v) > lim.max_coordinate)
        fail(agent_name(i), "start, heading and goal must be finite and not absurdly far");
    try {
      limits::check_agent_params(p, agent_name(i));
    } catch (const Error& e) {
      throw e.in_file(src);
    }
  }

  // Overlapping starts and starts in obstacles: FCL on the initial scene;
  // goals in obstacles: the same with every agent placed on its goal.
  Scene start = make_scene(s);
  const auto c0 = start.contacts();
  if (!c0.agent_agent.empty()) {
    const auto [i, j] = c0.agent_agent.front();
    fail(agent_name(j) + ".start", "overlaps the start of " + agent_name(i));
  }
  if (!c0.agent_obstacle.empty()) {
    const auto [i, k] = c0.agent_obstacle.front();
    fail(agent_name(i) + ".start", "the disc at the start meets obstacles[" + std::to_string(k) + "]");
  }
  if (!s.obstacles.empty()) {
    Scenario at_goal = s;
    for (auto& a : at_goal.agents) a.start = a.goal;
    Scene g = make_scene(at_goal);
    const auto c1 = g.contacts();
    if (!c1.agent_obstacle.empty()) {
      const auto [i, k] = c1.agent_obstacle.front();
      fail(agent_name(i) + ".goal", "the disc at the goal meets obstacles[" + std::to_string(k) + "]");
    }
  }
}

Scenario parse_scenario(const std::string& yaml, const std::string& source, const ScenarioLimits& lim) {
  if (yaml.size() > lim.max_file_bytes)
    throw Error(source, "", "file is absurdly large (" + std::to_string(yaml.size()) + " bytes)");
  YAML::Node root;
  try {
    // One document per file: a '---' or '...' line in the middle would
    // otherwise end the scenario there and drop the rest unread.
    check_yaml_text(yaml, source);
    const std::vector<YAML::Node> docs = load_yaml_all(yaml, source, &lim);
    if (docs.size() > 1)
      throw Error(source, "", "the file holds " + std::to_string(docs.size()) +
                                  " YAML documents (a '---' or '...' line ends the first); a scenario is one");
    if (!docs.empty()) root = docs.front();
  } catch (const YAML::Exception& e) {
    std::string msg = e.msg;
    if (e.mark.line >= 0)
      msg = "YAML syntax error at line " + std::to_string(e.mark.line + 1) + ", column " +
            std::to_string(e.mark.column + 1) + ": " + e.msg;
    throw Error(source, "", msg);
  }
  Reader r(source);
  Scenario s;
  try {
    s = read_scenario(r, root, lim);
  } catch (const YAML::Exception& e) {
    throw Error(source, "", std::string("malformed scenario: ") + e.msg);
  }
  if (s.name.empty()) s.name = "scenario";
  try {
    validate_scenario(s, lim);
  } catch (const Error& e) {
    throw Error(e.file(), e.field(), e.message() + line_of_field(root, e.field()));
  }
  return s;
}

Scenario load_scenario(const std::string& path, const ScenarioLimits& lim) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path, "", "cannot read scenario: it is a directory");
  // Not a pipe or a device (/dev/stdin, <(...), a FIFO, which would block):
  // the results' provenance hashes the file and their rerun line names it.
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw Error(path, "", "not a regular file (a pipe or a device); a scenario is read from a file, whose hash "
                          "and name the results record");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "", "cannot open scenario file");
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::size_t>(std::max<std::streamoff>(0, in.tellg()));
  if (size > lim.max_file_bytes)
    throw Error(path, "", "file is absurdly large (" + std::to_string(size) + " bytes)");
  in.seekg(0);
  std::string text(size, '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (!in) throw Error(path, "", "cannot read scenario file");
  return parse_scenario(text, path, lim);
}

Scene make_scene(const Scenario& s) {
  Scene scene(s.config);
  for (const auto& a : s.agents) scene.add_agent(a.params, a.start, a.theta, a.goal);
  for (const auto& o : s.obstacles) scene.add_obstacle(o);
  return scene;
}

}  // namespace mnav
