// Scenario files: parsing, round trip, generators, and bad input naming
// the right field.
#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"
#include "mnav/core/params.hpp"
#include "mnav/core/scenario.hpp"

using namespace mnav;

namespace {

const char* kGood = R"(
name: two
dt: 0.05
time_limit: 30
goal_tolerance: 0.2
robot: {radius: 0.2, max_speed: 0.8, max_angular: 1.5, kinematics: differential}
agents:
  - {start: [1.0, 0.0, 3.14159], goal: [-1.0, 0.0]}
  - {start: [0.0, 2.0], goal: [0.0, -2.0], radius: 0.3, kinematics: holonomic, policy: straight}
obstacles:
  - [[5, 5], [5, 6], [6, 6], [6, 5]]
policy: {type: straight, params: {speed: 0.5}}
seed: 42
)";

// The field named by the error, or "<no error>".
std::string error_field(const std::string& yaml) {
  try {
    parse_scenario(yaml, "bad.yaml");
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), "bad.yaml") << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    return e.field();
  }
  return "<no error>";
}

std::string with_agents(const std::string& agents, const std::string& extra = "") {
  return "agents:\n" + agents + extra;
}

}  // namespace

TEST(Scenario, ParsesEveryField) {
  const Scenario s = parse_scenario(kGood, "good.yaml");
  EXPECT_EQ(s.name, "two");
  EXPECT_DOUBLE_EQ(s.config.dt, 0.05);
  EXPECT_DOUBLE_EQ(s.config.time_limit, 30);
  EXPECT_DOUBLE_EQ(s.config.goal_tolerance, 0.2);
  EXPECT_EQ(s.seed, 42u);
  ASSERT_EQ(s.agents.size(), 2u);
  EXPECT_DOUBLE_EQ(s.agents[0].params.radius, 0.2);
  EXPECT_DOUBLE_EQ(s.agents[0].theta, 3.14159);
  EXPECT_DOUBLE_EQ(s.agents[1].params.radius, 0.3);
  EXPECT_EQ(s.agents[1].params.kinematics, Kinematics::Holonomic);
  EXPECT_DOUBLE_EQ(s.agents[1].theta, -M_PI / 2);  // no heading: faces the goal
  ASSERT_TRUE(s.agents[1].policy.has_value());
  EXPECT_EQ(s.agents[1].policy->type, "straight");
  EXPECT_EQ(s.policy.params.at("speed"), "0.5");
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_GT(signed_area(s.obstacles[0]), 0.0);  // made CCW
}

TEST(Scenario, RoundTripsThroughYaml) {
  const Scenario a = parse_scenario(kGood, "good.yaml");
  const Scenario b = parse_scenario(to_yaml(a), "again.yaml");
  EXPECT_EQ(to_yaml(a), to_yaml(b));
  ASSERT_EQ(a.agents.size(), b.agents.size());
  for (std::size_t i = 0; i < a.agents.size(); ++i) {
    EXPECT_EQ(a.agents[i].start, b.agents[i].start);
    EXPECT_EQ(a.agents[i].theta, b.agents[i].theta);
    EXPECT_EQ(a.agents[i].goal, b.agents[i].goal);
  }
}

TEST(Scenario, BadInputNamesTheField) {
  const std::string ok = "  - {start: [0, 0, 0], goal: [1, 0]}\n";
  EXPECT_EQ(error_field("agents: [\n"), "");  // syntax error: file only, with the line
  EXPECT_EQ(error_field("name: x\n"), "agents");
  EXPECT_EQ(error_field("agents: []\n"), "agents");
  EXPECT_EQ(error_field(with_agents(ok, "tme_limit: 3\n")), "tme_limit");
  EXPECT_EQ(error_field(with_agents(ok, "dt: fast\n")), "dt");
  EXPECT_EQ(error_field(with_agents(ok, "dt: .nan\n")), "dt");
  EXPECT_EQ(error_field(with_agents(ok, "dt: nan\n")), "dt");
  EXPECT_EQ(error_field(with_agents(ok, "dt: inf\n")), "dt");
  EXPECT_EQ(error_field(with_agents(ok, "dt: -0.1\n")), "dt");
  EXPECT_EQ(error_field(with_agents(ok, "dt: 0\n")), "dt");
  EXPECT_EQ(error_field(with_agents(ok, "dt: 1e-9\ntime_limit: 1e6\n")), "time_limit");
  EXPECT_EQ(error_field(with_agents(ok, "goal_tolerance: -1\n")), "goal_tolerance");
  EXPECT_EQ(error_field(with_agents(ok, "robot: {radius: 0}\n")), "robot.radius");
  EXPECT_EQ(error_field(with_agents(ok, "robot: {raduis: 0.1}\n")), "robot.raduis");
  EXPECT_EQ(error_field(with_agents(ok, "robot: {kinematics: wheels}\n")), "robot.kinematics");
  EXPECT_EQ(error_field(with_agents(ok, "robot: {radius: 1e300}\n")), "robot.radius");
  EXPECT_EQ(error_field(with_agents(ok, "seed: -3\n")), "seed");
  EXPECT_EQ(error_field(with_agents(ok, "policy: {params: {a: 1}}\n")), "policy.type");
  EXPECT_EQ(error_field(with_agents(ok, "policy: {type: straight, parms: {}}\n")), "policy.parms");
  EXPECT_EQ(error_field(with_agents(ok, "name: a\nname: b\n")), "name");
  EXPECT_EQ(error_field(with_agents("  - {start: [0, 0, 0]}\n")), "agents[0].goal");
  EXPECT_EQ(error_field(with_agents("  - {start: [0, 0, 0], goal: [1]}\n")), "agents[0].goal");
  EXPECT_EQ(error_field(with_agents("  - {start: [0, x, 0], goal: [1, 0]}\n")), "agents[0].start[1]");
  EXPECT_EQ(error_field(with_agents("  - {start: [0, 1e12, 0], goal: [1, 0]}\n")), "agents[0].start[1]");
  EXPECT_EQ(error_field(with_agents("  - {start: 5, goal: [1, 0]}\n")), "agents[0].start");
  EXPECT_EQ(error_field(with_agents("  - {start: [0, 0, 0], goal: [1, 0], speed: 2}\n")), "agents[0].speed");
  EXPECT_EQ(error_field(with_agents(ok + "  - {start: [0.1, 0, 0], goal: [3, 0]}\n")), "agents[1].start");
  EXPECT_EQ(error_field(with_agents(ok, "obstacles: [[[0,0],[1,1],[1,0],[0,1]]]\n")), "obstacles[0]");
  EXPECT_EQ(error_field(with_agents(ok, "obstacles: [[[5,5],[6,6]]]\n")), "obstacles[0]");
  EXPECT_EQ(error_field(with_agents(ok, "obstacles: [[[5,5],[6,6],[7,7]]]\n")), "obstacles[0]");
  EXPECT_EQ(error_field(with_agents(ok, "obstacles: [[[5,5],[6,5],[6,nan]]]\n")), "obstacles[0][2][1]");
  EXPECT_EQ(error_field(with_agents(ok, "obstacles: [[[-1,-1],[1,-1],[1,1],[-1,1]]]\n")), "agents[0].start");
  EXPECT_EQ(error_field(with_agents(ok, "obstacles: [[[0.5,-1],[1.5,-1],[1.5,1],[0.5,1]]]\n")), "agents[0].goal");
  EXPECT_EQ(error_field("- 1\n- 2\n"), "");
  EXPECT_EQ(error_field(with_agents(ok, "obstacles: 3\n")), "obstacles");
  // Duplicate policy parameters, and a document marker mid-file
  // that would silently drop the rest.
  EXPECT_EQ(error_field(with_agents(ok, "policy: {type: orca, params: {time_horizon: 1, time_horizon: 9}}\n")),
            "policy.params.time_horizon");
  EXPECT_EQ(error_field("agents:\n" + ok + "...\n  - {start: [0,1,0], goal: [.nan,1]}\nbogus: 1\n"), "");
  EXPECT_EQ(error_field("agents:\n" + ok + "---\nbogus: 1\n"), "");
  // One number grammar, no lax forms; quoted numbers are strings.
  for (const char* lax : {"0x10", "+5", "\" 2\"", "\"2\"", "'2'", "!!str 2", "1e", "0.1.2", "1,5", "INF", "0b1"})
    EXPECT_EQ(error_field(with_agents(ok, std::string("time_limit: ") + lax + "\n")), "time_limit") << lax;
  EXPECT_EQ(error_field(with_agents(ok, "seed: +5\n")), "seed");
  // Seeds stop where --seed does (2^62), so that a run's seed + k never wraps.
  EXPECT_EQ(error_field(with_agents(ok, "seed: 18446744073709551615\n")), "seed");
  EXPECT_EQ(error_field(with_agents(ok, "seed: 4611686018427387905\n")), "seed");
  EXPECT_EQ(error_field(with_agents(ok, "seed: 4611686018427387904\n")), "<no error>");
  EXPECT_EQ(error_field(with_agents(ok, "seed: \"5\"\n")), "seed");
  EXPECT_EQ(error_field(with_agents(ok, "time_limit: !!float 30\nseed: !!int 4\ndt: .05\n")), "<no error>");
  // Inputs yaml-cpp 0.7 loops on forever (found by fuzz_scenario): refused.
  for (const char* hang : {",'", ",a", "[a]\n,'b'", "--- ,'a'", "agents: ,x\n", "!,.1{", "&a ,x", "!!str ,x", "'a'\n,'b'", "[1] ,x", "'a'!,x"})
    EXPECT_EQ(error_field(hang), "") << hang;
  EXPECT_EQ(error_field(std::string("\0,%YAML 1.2'", 12)), "");  // control bytes: not YAML
  EXPECT_EQ(error_field(with_agents(ok, "name: a\x01b\n")), "");
  // Not UTF-8: a stray byte, an overlong '/', a surrogate, past U+10FFFF, a
  // sequence cut by the file's end; the file and the line named. Text in
  // UTF-8 (2, 3 and 4 bytes) loads.
  auto message = [](const std::string& yaml) {
    try {
      parse_scenario(yaml, "bad.yaml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  for (const char* bad : {"\xff\xfe", "a\xc0\xaf", "a\xed\xa0\x80", "\xf4\x90\x80\x80", "\xe2\x82", "\x80"}) {
    EXPECT_EQ(error_field(with_agents(ok, std::string("name: ") + bad + "\n")), "") << bad;
    EXPECT_NE(message(with_agents(ok, std::string("name: ") + bad + "\n")).find("not UTF-8 text"), std::string::npos);
  }
  EXPECT_NE(message("agents:\n" + ok + "name: a\xff\n").find("at line 3"), std::string::npos);
  EXPECT_EQ(error_field(with_agents(ok, "name: \"caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80\"\n")), "<no error>");
  // A file that ends inside a quoted scalar (yaml-cpp took it as an empty
  // name); a quote inside a flow scalar opens nothing.
  EXPECT_NE(message("agents:\n" + ok + "name: '").find("ends inside a quoted scalar"), std::string::npos);
  EXPECT_NE(message("agents:\n" + ok + "name: \"abc").find("ends inside a quoted scalar"), std::string::npos);
  EXPECT_EQ(error_field(with_agents(ok, "name: [b'c, d]\n")), "name");
  EXPECT_EQ(error_field(with_agents(ok, "name: it's\n")), "<no error>");
  // A quote that begins a plain scalar's next line (block or flow) is text;
  // so is one in a CRLF block scalar after a blank line.
  EXPECT_EQ(error_field(with_agents(ok, "description: The robot\n  \"fast one\nseed: 3\n")), "<no error>");
  EXPECT_EQ(error_field(with_agents(ok, "description: The robot\n  and\n\n  'its twin\nseed: 3\n")), "<no error>");
  EXPECT_EQ(error_field(with_agents(ok, "obstacles: []\ndescription: [first\n  'second]\n")), "<no error>");
  EXPECT_EQ(error_field(with_agents(ok, "description: |\r\n  first\r\n\r\n  \"second\r\nseed: 3\r\n")), "<no error>");
  // ... while one that opens a value still counts: yaml-cpp took the rest
  // of the file as the name and dropped the seed.
  EXPECT_NE(message("agents:\n" + ok + "name: '\nseed: 3\n").find("ends inside a quoted scalar"), std::string::npos);
  // ... while commas where YAML allows them still load.
  EXPECT_EQ(error_field(with_agents(ok, "name: 'a, b'\ndescription: |\n  ,starts with a comma\n  x, y\n")), "<no error>");
  EXPECT_EQ(error_field(with_agents(ok, "name: a ,b # c, d\nobstacles: [[[5, 5],\n  [6, 5], [6, 6]]]\n")), "<no error>");
}

// The shared number grammar against a hand-made list: a
// subnormal or underflowing value is a number, an overflowing one is not.
TEST(Numbers, OneGrammarForEveryInput) {
  double v = 0;
  for (const char* good : {"0", "-0", "12", "1.5", "-.5", "5.", "1e3", "1E-3", "2.5e+2", "007", "1e-310", "1e-400"})
    EXPECT_TRUE(parse_number(good, v)) << good;
  EXPECT_TRUE(parse_number("1e-310", v));
  EXPECT_GT(v, 0.0);
  EXPECT_LT(v, 1e-300);
  EXPECT_TRUE(parse_number("2.5e+2", v));
  EXPECT_EQ(v, 250.0);
  for (const char* bad : {"", "-", ".", "+5", " 2", "2 ", "0x10", "1e", "e5", "1e+", "inf", "nan", "1e400", "1_000",
                          "1.2.3", "--1", "5e3.2", "\xef\xbc\x95"})
    EXPECT_FALSE(parse_number(bad, v)) << bad;
  long long k = 0;
  EXPECT_TRUE(parse_integer("-42", k));
  EXPECT_EQ(k, -42);
  EXPECT_TRUE(parse_integer("9223372036854775807", k));
  for (const char* bad : {"", "-", "+1", "1.0", "1e3", "9223372036854775808", " 1", "0x1"})
    EXPECT_FALSE(parse_integer(bad, k)) << bad;
}

TEST(Scenario, AbsurdlyDeepAndLargeInputsAreRefused) {
  std::string deep = "agents: " + std::string(100000, '[') + std::string(100000, ']') + "\n";
  EXPECT_THROW(parse_scenario(deep, "deep.yaml"), Error);
  ScenarioLimits lim;
  lim.max_file_bytes = 1000;
  EXPECT_THROW(parse_scenario(std::string(2000, ' '), "big.yaml", lim), Error);
  lim = {};
  lim.max_agents = 3;
  std::string many = "agents:\n";
  for (int i = 0; i < 4; ++i) many += "  - {start: [" + std::to_string(i) + ", 0, 0], goal: [0, 5]}\n";
  try {
    parse_scenario(many, "many.yaml", lim);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.field(), "agents");
  }
}

class Families : public ::testing::TestWithParam<std::string> {};

TEST_P(Families, PaperCountsAreValidAndReproducible) {
  for (int n : paper_agent_counts(GetParam())) {
    for (std::uint64_t seed : {0ull, 1ull, 2ull}) {
      const Scenario a = generate_scenario(GetParam(), n, seed);
      EXPECT_EQ(a.agents.size(), static_cast<std::size_t>(n));
      EXPECT_NO_THROW(validate_scenario(a));
      // Same seed, same file; and the file reads back to the same file.
      EXPECT_EQ(to_yaml(a), to_yaml(generate_scenario(GetParam(), n, seed)));
      EXPECT_EQ(to_yaml(parse_scenario(to_yaml(a), "gen.yaml")), to_yaml(a));
      for (const auto& ag : a.agents) EXPECT_GT(norm(ag.goal - ag.start), a.config.goal_tolerance);
    }
    EXPECT_NE(to_yaml(generate_scenario(GetParam(), n, 1)), to_yaml(generate_scenario(GetParam(), n, 2)));
  }
}

INSTANTIATE_TEST_SUITE_P(All, Families,
                         ::testing::Values("circle", "corridor", "room", "random", "evacuation", "free", "passage", "passages", "swap",
                                           "hallway", "junction", "doorway", "clutter", "groups", "bottleneck"));

TEST(Families, CircleRadiusFollowsThePaper) {
  const Scenario c70 = generate_scenario("circle", 70, 0);
  const Scenario c80 = generate_scenario("circle", 80, 0);
  EXPECT_NEAR(norm(c70.agents[0].start), 8.0, 1e-12);
  EXPECT_NEAR(norm(c80.agents[0].start), 12.0, 1e-12);
  for (const auto& a : c80.agents) EXPECT_NEAR(norm(a.goal + a.start), 0.0, 1e-12);  // opposite
}

TEST(Families, UnknownFamilyAndBadCounts) {
  EXPECT_THROW(generate_scenario("maze", 10, 0), Error);
  EXPECT_THROW(generate_scenario("corridor", 1000, 0), Error);
  EXPECT_THROW(generate_scenario("circle", 0, 0), Error);
}

// The compact form loads as the generator's scene, agent for agent and
// obstacle for obstacle, and round-trips through to_yaml_generated.
TEST(Scenario, GeneratedFormIsTheGeneratorsScene) {
  for (const auto& [family, n, seed] : {std::tuple{"circle", 50, 3}, std::tuple{"corridor", 12, 1},
                                        std::tuple{"room", 10, 2}}) {
    const Scenario want = generate_scenario(family, n, seed);
    const Scenario got =
        parse_scenario(to_yaml_generated(want, family, n, static_cast<std::uint64_t>(seed)), "gen.yaml");
    EXPECT_EQ(got.name, want.name);
    EXPECT_EQ(got.config.time_limit, want.config.time_limit);
    ASSERT_EQ(got.agents.size(), want.agents.size()) << family;
    for (std::size_t i = 0; i < got.agents.size(); ++i) {
      EXPECT_EQ(got.agents[i].start.x, want.agents[i].start.x);
      EXPECT_EQ(got.agents[i].start.y, want.agents[i].start.y);
      EXPECT_EQ(got.agents[i].goal.x, want.agents[i].goal.x);
      EXPECT_EQ(got.agents[i].theta, want.agents[i].theta);
      EXPECT_EQ(got.agents[i].params.radius, want.agents[i].params.radius);
    }
    EXPECT_EQ(got.obstacles, want.obstacles) << family;
  }
  // The file's keys override the generator's: name, timing, robot, policy.
  const Scenario s = parse_scenario(
      "name: big\ntime_limit: 5\nrobot: {kinematics: holonomic, radius: 0.1}\npolicy: orca\n"
      "generate: {family: circle, agents: 20, seed: 4}\n",
      "gen.yaml");
  EXPECT_EQ(s.name, "big");
  EXPECT_EQ(s.config.time_limit, 5.0);
  EXPECT_EQ(s.policy.type, "orca");
  ASSERT_EQ(s.agents.size(), 20u);
  for (const auto& a : s.agents) {
    EXPECT_EQ(a.params.kinematics, Kinematics::Holonomic);
    EXPECT_EQ(a.params.radius, 0.1);
  }
  // A million agents on a circle: the geometry allows any count.
  EXPECT_EQ(generate_scenario("circle", 1000000, 0).agents.size(), 1000000u);
}

TEST(Scenario, GeneratedFormBadInputNamesTheField) {
  EXPECT_EQ(error_field("generate: {family: circle, agents: 8}\nagents: []\n"), "agents");
  EXPECT_EQ(error_field("generate: {family: circle, agents: 8}\nobstacles: []\n"), "obstacles");
  EXPECT_EQ(error_field("generate: {family: maze, agents: 8}\n"), "generate.family");
  EXPECT_EQ(error_field("generate: {agents: 8}\n"), "generate.family");
  EXPECT_EQ(error_field("generate: {family: circle}\n"), "generate.agents");
  EXPECT_EQ(error_field("generate: {family: circle, agents: 0}\n"), "generate.agents");
  EXPECT_EQ(error_field("generate: {family: circle, agents: 2000000}\n"), "generate.agents");
  EXPECT_EQ(error_field("generate: {family: corridor, agents: 5000}\n"), "generate.agents");
  EXPECT_EQ(error_field("generate: {family: circle, agents: 8, sede: 1}\n"), "generate.sede");
  EXPECT_EQ(error_field("generate: {family: circle, agents: 8, seed: -1}\n"), "generate.seed");
  EXPECT_EQ(error_field("generate: circle\n"), "generate");
}
