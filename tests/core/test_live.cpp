// The live simulation: goals, poses, agents and policies changed
// between steps, events, and what every consumer makes of a removed agent.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <unistd.h>

#include "mnav/baselines/baselines.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"
#include "mnav/core/io.hpp"
#include "mnav/core/limits.hpp"
#include "mnav/core/metrics.hpp"
#include "mnav/core/policy.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/sensors/laser2d.hpp"

using namespace mnav;

namespace {

// Records every on_change call, drives straight at the goal.
struct Recorder final : Policy {
  std::vector<std::pair<SceneChange::Kind, AgentId>>* log;
  std::vector<std::size_t>* sizes;
  explicit Recorder(std::vector<std::pair<SceneChange::Kind, AgentId>>* l, std::vector<std::size_t>* s)
      : log(l), sizes(s) {}
  void act(const StepContext& ctx, std::span<const AgentId> agents, std::span<Action> actions) override {
    for (std::size_t k = 0; k < agents.size(); ++k) {
      const Vec2 d = ctx.scene.goal(agents[k]) - ctx.scene.position(agents[k]);
      actions[k] = Action::velocity(d * std::min(1.0, 1.0 / std::max(norm(d), 1e-9)));
    }
  }
  void on_change(const Scene&, std::span<const AgentId> agents, const SceneChange& c) override {
    log->push_back({c.kind, c.agent});
    sizes->push_back(agents.size());
  }
};

std::vector<std::pair<SceneChange::Kind, AgentId>> g_log;
std::vector<std::size_t> g_sizes;

Registries& reg() {
  static Registries r;
  static const bool r_once = [](Registries& x) {
    baselines::register_baselines(x);
    x.policies.add({"recorder", "records on_change", {},
                    [](const Params&) -> std::unique_ptr<Policy> { return std::make_unique<Recorder>(&g_log, &g_sizes); }});
    return true;
  }(r);
  (void)r_once;
  return r;
}

Scenario holonomic(int n, const std::string& policy) {
  Scenario sc;
  sc.robot.kinematics = Kinematics::Holonomic;
  sc.policy = {policy, {}};
  sc.config.time_limit = 60.0;
  for (int i = 0; i < n; ++i) sc.agents.push_back({{0.0, 2.0 * i}, 0.0, {3.0, 2.0 * i}, sc.robot, {}});
  return sc;
}

}  // namespace

// Waypoint chains: on arrival the next goal; the agent is active again
// and arrives at the last one. Events come once per arrival, at its time.
TEST(Live, WaypointChainThroughEvents) {
  Simulation sim(holonomic(1, "straight"), reg());
  const std::vector<Vec2> chain = {{3, 3}, {0, 3}};
  std::size_t next = 0;
  std::vector<AgentEvent> events;
  sim.on_event([&](const AgentEvent& e) {
    events.push_back(e);
    if (e.status == AgentStatus::Arrived && next < chain.size()) sim.set_goal(e.agent, chain[next++]);
  });
  sim.run();
  ASSERT_EQ(events.size(), 3u);
  for (const auto& e : events) EXPECT_EQ(e.status, AgentStatus::Arrived);
  EXPECT_EQ(sim.scene().status(0), AgentStatus::Arrived);
  EXPECT_LT(norm(sim.scene().position(0) - Vec2{0, 3}), sim.scene().config().goal_tolerance);
  // 3 m legs at 1 m/s: each arrival ~3 s after the previous.
  EXPECT_NEAR(events[0].time, 3.0, 0.15);
  EXPECT_NEAR(events[1].time, 6.0, 0.25);
  EXPECT_NEAR(events[2].time, 9.0, 0.35);
  EXPECT_DOUBLE_EQ(sim.scene().end_time(0), events[2].time);
}

// Poses and placements are checked; a refused change changes nothing.
TEST(Live, PoseIsValidated) {
  Scenario sc = holonomic(2, "straight");
  sc.obstacles.push_back(normalize_polygon({{5, -1}, {6, -1}, {6, 1}, {5, 1}}, "t"));
  Simulation sim(sc, reg());
  sim.step();
  const std::uint64_t before = sim.scene().state_hash();
  EXPECT_THROW(sim.set_pose(0, {5.5, 0.0}, 0.0), Error);  // inside the box
  EXPECT_THROW(sim.set_pose(0, {4.95, 0.0}, 0.0), Error);  // the disc meets it
  EXPECT_THROW(sim.set_pose(0, sim.scene().position(1) + Vec2{0.1, 0}, 0.0), Error);  // on agent 1
  EXPECT_THROW(sim.set_pose(0, {NAN, 0}, 0.0), Error);
  EXPECT_THROW(sim.set_goal(0, {INFINITY, 0}), Error);
  EXPECT_THROW(sim.set_goal(7, {0, 0}), Error);
  AgentParams big = sc.robot;
  big.radius = 2.0;  // would overlap agent 1, 2 m away
  EXPECT_THROW(sim.set_params(0, big), Error);
  EXPECT_EQ(sim.scene().state_hash(), before);
  sim.set_pose(0, {1.0, -3.0}, 0.5);
  EXPECT_EQ(sim.scene().position(0).y, -3.0);
  EXPECT_DOUBLE_EQ(sim.scene().theta()[0], 0.5);
}

// Agents join mid-run and leave; the policy is told, with its group as it
// is after the change; a removed agent is gone for everything that looks.
TEST(Live, AddRemoveAndPolicyHooks) {
  g_log.clear();
  g_sizes.clear();
  Simulation sim(holonomic(2, "recorder"), reg());
  for (int k = 0; k < 5; ++k) sim.step();
  AgentSpec a{{0.0, -2.0}, 0.0, {3.0, -2.0}, {}, {}};
  a.params.kinematics = Kinematics::Holonomic;
  const AgentId added = sim.add_agent(a);
  EXPECT_EQ(added, 2u);
  sim.remove_agent(1);
  sim.set_pose(0, {0.5, 0.0}, 0.0);
  sim.set_goal(0, {3.0, 0.5});
  ASSERT_EQ(g_log.size(), 4u);
  EXPECT_EQ(g_log[0], std::make_pair(SceneChange::Kind::Joined, AgentId{2}));
  EXPECT_EQ(g_sizes[0], 3u);
  EXPECT_EQ(g_log[1], std::make_pair(SceneChange::Kind::Left, AgentId{1}));
  EXPECT_EQ(g_sizes[1], 2u);
  EXPECT_EQ(g_log[2].first, SceneChange::Kind::Moved);
  EXPECT_EQ(g_log[3].first, SceneChange::Kind::Goal);
  sim.run();
  const Scene& s = sim.scene();
  EXPECT_EQ(s.status(1), AgentStatus::Removed);
  EXPECT_EQ(s.status(0), AgentStatus::Arrived);
  EXPECT_EQ(s.status(2), AgentStatus::Arrived);
  const Metrics m = compute_metrics(s);
  EXPECT_EQ(m.agents, 2u);  // the removed agent is not in the rates
  EXPECT_DOUBLE_EQ(m.success_rate, 1.0);
  // Queries, contacts and the laser do not see it.
  const Vec2 p1 = s.position(1);
  for (AgentId j : s.agents_within(p1, 0.5)) EXPECT_NE(j, 1u);
  EXPECT_NE(s.ray_cast(p1 - Vec2{1, 0}, {1, 0}, 2.0).kind, Scene::RayHit::Kind::Agent);
  // Its place is free for a new agent, and the new one is seen there.
  const AgentId again = sim.add_agent(AgentSpec{p1, 0.0, p1, a.params, {}});
  EXPECT_EQ(s.agents_within(p1, 0.01), std::vector<AgentId>{again});
  EXPECT_THROW(sim.add_agent(AgentSpec{p1, 0.0, p1, a.params, {}}), Error);  // on top of it
}

// A removed agent vanishes from the laser and from contacts.
TEST(Live, RemovedAgentIsNotSensedNorCollided) {
  Scenario sc = holonomic(1, "straight");
  sc.agents.push_back({{1.0, 0.0}, 0.0, {1.0, 5.0}, sc.robot, {}});  // 1 m ahead of agent 0
  Simulation sim(sc, reg());
  sensors::Laser2D laser;
  std::vector<double> r(laser.config().beams);
  const auto ahead = [&] {
    laser.scan(sim.scene(), 0, r);
    return r[r.size() / 2];
  };
  EXPECT_NEAR(ahead(), 1.0 - sc.robot.radius, 1e-4);  // the middle beam is 0.18 degrees off the axis
  sim.remove_agent(1);
  EXPECT_EQ(ahead(), laser.config().range);
  // Agent 0 drives through where agent 1 stands: no collision.
  sim.run();
  EXPECT_EQ(sim.scene().status(0), AgentStatus::Arrived);
}

// Moving an agent to another policy: a new group, reset; the old one told.
TEST(Live, SetPolicyMovesBetweenGroups) {
  g_log.clear();
  g_sizes.clear();
  Simulation sim(holonomic(2, "straight"), reg());
  sim.step();
  sim.set_policy(1, {"recorder", {}});
  ASSERT_EQ(g_log.size(), 1u);
  EXPECT_EQ(g_log[0], std::make_pair(SceneChange::Kind::Joined, AgentId{1}));
  EXPECT_EQ(sim.policy_label(), "straight+recorder");
  EXPECT_THROW(sim.set_policy(0, {"warp", {}}), Error);
  sim.run();
  EXPECT_EQ(sim.scene().status(1), AgentStatus::Arrived);
}

// A scripted sequence of changes is deterministic at any thread count, with
// the baselines that keep per-group state (ORCA, NH-ORCA).
TEST(Live, ScriptedChangesAreDeterministic) {
  for (const char* policy : {"orca", "nh-orca"}) {
    std::uint64_t hashes[2];
    for (int t = 0; t < 2; ++t) {
      Scenario sc = holonomic(4, policy);
      if (std::string(policy) == "nh-orca")
        for (auto& a : sc.agents) a.params.kinematics = Kinematics::Differential;
      RunOptions opt;
      opt.threads = t + 1;
      Simulation sim(sc, reg(), opt);
      for (int k = 0; k < 300 && !sim.scene().done(); ++k) {
        if (k == 10) sim.set_goal(0, {0.0, 7.0});
        if (k == 20) sim.remove_agent(2);
        if (k == 25) sim.add_agent({{-3.0, 3.0}, 0.0, {4.0, 3.0}, sc.agents[0].params, {}});
        if (k == 30) sim.set_pose(1, {1.0, 1.0}, 1.0);
        sim.step();
      }
      hashes[t] = sim.scene().state_hash();
      EXPECT_TRUE(sim.scene().done()) << policy;
      for (AgentId i = 0; i < sim.scene().num_agents(); ++i)
        EXPECT_NE(sim.scene().status(i), AgentStatus::Collided) << policy << " agent " << i;
    }
    EXPECT_EQ(hashes[0], hashes[1]) << policy;
  }
}

// A removed agent can no longer be changed; removing it again is a no-op.
TEST(Live, RemovedAgentsAreFinal) {
  Simulation sim(holonomic(2, "straight"), reg());
  sim.remove_agent(1);
  sim.remove_agent(1);
  EXPECT_THROW(sim.set_goal(1, {0, 0}), Error);
  EXPECT_THROW(sim.set_pose(1, {9, 9}, 0), Error);
  EXPECT_THROW(sim.set_policy(1, {"orca", {}}), Error);
  EXPECT_THROW(sim.remove_agent(5), Error);
  sim.run();
  EXPECT_EQ(compute_metrics(sim.scene()).agents, 1u);
}

// A handler may register another while it runs; the new one hears the
// events of later steps only.
TEST(Live, HandlerRegisteringAHandler) {
  Scenario sc = holonomic(2, "straight");
  sc.agents[1].goal = {6.0, 2.0};  // arrives later than agent 0
  Simulation sim(sc, reg());
  std::vector<AgentId> first, second;
  sim.on_event([&](const AgentEvent& e) {
    if (first.empty()) sim.on_event([&](const AgentEvent& f) { second.push_back(f.agent); });
    first.push_back(e.agent);
  });
  sim.run();
  EXPECT_EQ(first, (std::vector<AgentId>{0, 1}));
  EXPECT_EQ(second, std::vector<AgentId>{1});
}

// The live API holds the limits scenario files hold (mnav/core/limits.hpp),
// before and after the first step, and a refused call changes nothing. Far
// coordinates used to reach FCL's tree and crash it.
TEST(Live, LimitsOfEveryWayIn) {
  for (const bool stepped : {false, true}) {
    Simulation sim(holonomic(3, "straight"), reg());
    if (stepped) sim.step();
    const std::uint64_t before = sim.scene().state_hash();
    const std::size_t n = sim.scene().num_agents();
    const double fars[] = {1e300, -1e300, limits::kMaxCoordinate * 1.5, HUGE_VAL, std::nan("")};
    for (const double far : fars) {
      EXPECT_THROW(sim.set_pose(0, {far, 0.0}, 0.0), Error) << far;
      EXPECT_THROW(sim.set_pose(0, {0.0, far}, 0.0), Error) << far;
      EXPECT_THROW(sim.set_goal(0, {far, 0.0}), Error) << far;
      EXPECT_THROW(sim.set_goal(0, {1.0, far}), Error) << far;
      AgentSpec a{{far, far}, 0.0, {0.0, 0.0}, holonomic(1, "straight").robot, {}};
      EXPECT_THROW(sim.add_agent(a), Error) << far;
      a = AgentSpec{{20.0, 20.0}, 0.0, {far, 0.0}, a.params, {}};
      EXPECT_THROW(sim.add_agent(a), Error) << far;
      a = AgentSpec{{20.0, 20.0}, far, {21.0, 20.0}, a.params, {}};
      EXPECT_THROW(sim.add_agent(a), Error) << far;  // a heading of inf used to give the state NaN
    }
    AgentParams huge = holonomic(1, "straight").robot;
    huge.radius = 1e300;
    EXPECT_THROW(sim.add_agent(AgentSpec{{50.0, 50.0}, 0.0, {51.0, 50.0}, huge, {}}), Error);
    EXPECT_THROW(sim.set_pose(0, {0.0, 0.0}, INFINITY), Error);
    EXPECT_EQ(sim.scene().num_agents(), n);
    EXPECT_EQ(sim.scene().state_hash(), before);
    // At the edge itself: accepted, and the scene still steps and is measured.
    sim.set_goal(0, {limits::kMaxCoordinate, -limits::kMaxCoordinate});
    sim.set_pose(1, {limits::kMaxCoordinate, limits::kMaxCoordinate}, limits::kMaxAngle);
    sim.step();
    EXPECT_TRUE(std::isfinite(sim.scene().theta()[1]));
    EXPECT_TRUE(sim.scene().contacts().agent_agent.empty());
  }
}

// One agent limit for files and the live API: kMaxAgents, removed ones
// counted (their ids stay).
TEST(Live, AgentLimitHoldsForAddAgent) {
  Scene scene;
  AgentParams p;
  for (std::size_t i = 0; i < limits::kMaxAgents; ++i)
    scene.add_agent(p, {static_cast<double>(i % 1000), static_cast<double>(i / 1000)}, 0.0, {0.0, 0.0});
  try {
    scene.add_agent(p, {-5.0, -5.0}, 0.0, {0.0, 0.0});
    FAIL() << "the agent past the limit was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("at most 1000000"), std::string::npos) << e.what();
  }
  EXPECT_EQ(scene.num_agents(), limits::kMaxAgents);
}

namespace {
struct Throws final : Policy {
  void act(const StepContext&, std::span<const AgentId>, std::span<Action>) override { throw std::bad_alloc(); }
};
}  // namespace

// Out of memory in a plugin's act() names the policy and the step, as every
// other failure does.
TEST(Live, BadAllocInActNamesPolicyAndStep) {
  static Registries r;
  static const bool once = [] {
    r.policies.add({"oom", "throws bad_alloc", {}, [](const Params&) -> std::unique_ptr<Policy> {
                      return std::make_unique<Throws>();
                    }});
    return true;
  }();
  (void)once;
  Simulation sim(holonomic(2, "oom"), r);
  try {
    sim.step();
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("policy 'oom'"), std::string::npos) << w;
    EXPECT_NE(w.find("step 1"), std::string::npos) << w;
    EXPECT_NE(w.find("out of memory"), std::string::npos) << w;
  }
}

// A goal a scenario file would refuse (its disc meets an obstacle) is
// refused live too, by set_goal and add_agent, and changes nothing.
TEST(Live, GoalInsideAnObstacleIsRefused) {
  Scenario sc = holonomic(2, "straight");
  sc.obstacles.push_back(normalize_polygon({{5, -1}, {6, -1}, {6, 1}, {5, 1}}, "t"));
  for (const bool stepped : {false, true}) {
    Simulation sim(sc, reg());
    if (stepped) sim.step();
    const std::uint64_t before = sim.scene().state_hash();
    EXPECT_THROW(sim.set_goal(0, {5.5, 0.0}), Error);   // inside
    EXPECT_THROW(sim.set_goal(0, {4.95, 0.0}), Error);  // the disc meets its side
    EXPECT_THROW(sim.add_agent(AgentSpec{{0.0, -4.0}, 0.0, {5.5, 0.5}, sc.robot, {}}), Error);
    EXPECT_EQ(sim.scene().state_hash(), before);
    EXPECT_EQ(sim.scene().num_agents(), 2u);
    sim.set_goal(0, {4.8, 0.0});  // clear by 8 cm
    EXPECT_EQ(sim.scene().goal(0).x, 4.8);
  }
}

// A live goal that `mnav check` would warn about is made, and reported in
// warnings(): one inside a closed box is unreachable from outside it, and
// one on another agent's goal cannot be held by both. A good goal adds none.
TEST(Live, GoalsThatCheckWarnsAboutAreReported) {
  Scenario sc = holonomic(2, "straight");  // starts (0, 0), (0, 2); goals (3, 0), (3, 2)
  for (const auto& box : std::vector<std::vector<Vec2>>{{{5, -1}, {9, -1}, {9, -0.8}, {5, -0.8}},
                                                        {{5, 0.8}, {9, 0.8}, {9, 1}, {5, 1}},
                                                        {{5, -0.8}, {5.2, -0.8}, {5.2, 0.8}, {5, 0.8}},
                                                        {{8.8, -0.8}, {9, -0.8}, {9, 0.8}, {8.8, 0.8}}})
    sc.obstacles.push_back(normalize_polygon(box, "t"));
  Simulation sim(sc, reg());
  EXPECT_TRUE(sim.warnings().empty());
  sim.set_goal(0, {3.0, 1.0});  // reachable, clear of agent 1's goal
  EXPECT_TRUE(sim.warnings().empty());
  sim.set_goal(0, {7.0, 0.0});  // inside the closed box
  ASSERT_EQ(sim.warnings().size(), 1u);
  EXPECT_NE(sim.warnings()[0].find("set_goal: agent 0: no path"), std::string::npos) << sim.warnings()[0];
  EXPECT_EQ(sim.scene().goal(0).x, 7.0);  // made all the same
  sim.set_goal(0, {3.0, 2.0});  // agent 1's goal
  ASSERT_EQ(sim.warnings().size(), 2u);
  EXPECT_NE(sim.warnings()[1].find("is agent 1's too"), std::string::npos) << sim.warnings()[1];
  sim.add_agent({{0.0, 4.0}, 0.0, {3.05, 2.0}, sc.robot, {}});
  ASSERT_EQ(sim.warnings().size(), 3u);
  EXPECT_NE(sim.warnings()[2].find("add_agent: agent 2: its goal"), std::string::npos) << sim.warnings()[2];
  // A planner that keeps setting such goals does not grow the list forever.
  for (int k = 0; k < 500; ++k) sim.set_goal(0, {k % 2 ? 7.0 : 7.5, 0.0});
  EXPECT_EQ(sim.warnings().size(), 101u);
  EXPECT_NE(sim.warnings().back().find("not listed"), std::string::npos);
}

// A streamed recording writes exactly what trajectory_csv writes of the
// whole recording, and keeps in memory every stride-th sample within its
// budget; a write that fails (here: a full /dev/full) is one error naming
// the file at close_trajectory().
TEST(Live, StreamedTrajectoryIsTheRecordingAndItsMemoryIsBounded) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("mnav-stream-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const Scenario sc = generate_scenario("circle", 12, 1);
  RunOptions full;
  full.policy = "orca";
  full.record = true;
  Simulation a(sc, reg(), full);
  a.run();
  RunOptions streamed = full;
  streamed.trajectory_file = (dir / "t.csv").string();
  streamed.trajectory_kept = 12.0 * 10;  // ten samples of the twelve agents
  Simulation b(sc, reg(), streamed);
  b.run();
  b.close_trajectory();
  std::ifstream in(streamed.trajectory_file, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, trajectory_csv(a.trajectory()));
  const Trajectory& ta = a.trajectory();
  const Trajectory& tb = b.trajectory();
  ASSERT_GT(ta.samples(), 40u);  // long enough to be thinned more than once
  EXPECT_LE(tb.samples(), 10u);
  EXPECT_GE(tb.stride, 4u);
  for (std::size_t k = 0; k < tb.samples(); ++k) {
    const std::size_t r = k * tb.stride;
    ASSERT_LT(r, ta.samples());
    EXPECT_EQ(tb.t[k], ta.t[r]);
    for (std::size_t i = 0; i < 12; ++i) EXPECT_EQ(tb.x[k * 12 + i], ta.x[r * 12 + i]);
  }
  EXPECT_EQ(b.scene().state_hash(), a.scene().state_hash());  // streaming changes nothing of the run
  if (fs::exists("/dev/full")) {
    RunOptions bad = full;
    bad.trajectory_file = "/dev/full";
    Simulation c(sc, reg(), bad);
    c.run();
    try {
      c.close_trajectory();
      ADD_FAILURE() << "a write to /dev/full went unreported";
    } catch (const Error& e) {
      EXPECT_EQ(e.file(), "/dev/full");
      EXPECT_NE(std::string(e.what()).find("write failed"), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}
