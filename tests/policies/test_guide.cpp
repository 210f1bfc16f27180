// The learned policies' global guide: the goal entries of the observation
// against hand-computed paths, the training configuration that turns it on,
// and the plugin parameter that overrides the model's choice.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "mnav/core/geometry.hpp"
#include "mnav/core/scene.hpp"
#include "observation.hpp"
#include "train_config.hpp"

using namespace mnav;
using namespace mnav::policies;
namespace fs = std::filesystem;

namespace {

// Square [-1, 1]^2; robot 0 at (-3, 0) facing +x with its goal (3, 0) behind
// the square; robot 1 at (-3, 3) facing +y with its goal (3, 3) in sight.
Scene square_scene() {
  Scene s;
  s.add_obstacle(normalize_polygon({{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}, "square"));
  s.add_agent({}, {-3, 0}, 0.0, {3, 0});
  s.add_agent({}, {-3, 3}, M_PI / 2, {3, 3});
  return s;
}

// Goal entries (distance, bearing) of robots 0 and 1 in one observation.
std::vector<float> goal_entries(const Scene& s, bool guide, double clearance, double lane = 0.0, double ahead = 0.0) {
  ObsSpec spec;
  spec.laser.beams = 32;
  spec.laser.frames = 1;
  spec.guide = guide;
  spec.guide_clearance = clearance;
  spec.guide_lane = lane;
  spec.guide_ahead = ahead;
  ObservationBuilder b(spec);
  const std::vector<AgentId> agents = {0, 1};
  b.reset(s, agents);
  std::vector<float> vec(agents.size() * spec.vec_size());
  b.build(s, agents, vec, nullptr);
  const std::size_t ss = spec.scan_size(), vs = spec.vec_size();
  return {vec[ss], vec[ss + 1], vec[vs + ss], vec[vs + ss + 1]};
}

}  // namespace

TEST(Guide, GoalEntriesAreThePathAroundTheObstacle) {
  const Scene s = square_scene();
  // Off: the paper's straight line.
  auto g = goal_entries(s, false, 0.1);
  EXPECT_NEAR(g[0], 6.0, 1e-6);
  EXPECT_NEAR(g[1], 0.0, 1e-6);
  EXPECT_NEAR(g[2], 6.0, 1e-6);
  EXPECT_NEAR(g[3], -M_PI / 2, 1e-6);
  // On, clearance 0.1 + radius 0.12: the mitred path by the corner nodes
  // (-1.22, +-1.22) and (1.22, +-1.22), by hand; its first waypoint's bearing
  // from heading 0 is +-atan2(1.22, 1.78) (either side is as short).
  const double c = 0.22;
  g = goal_entries(s, true, 0.1);
  EXPECT_NEAR(g[0], 2.0 * std::hypot(2.0 - c, 1.0 + c) + 2.0 * (1.0 + c), 1e-5);
  EXPECT_NEAR(std::fabs(g[1]), std::atan2(1.0 + c, 2.0 - c), 1e-6);
  // Robot 1 sees its goal: the straight line, as without the guide.
  EXPECT_NEAR(g[2], 6.0, 1e-6);
  EXPECT_NEAR(g[3], -M_PI / 2, 1e-6);
  // A larger clearance pushes the nodes out: a longer path.
  const auto wide = goal_entries(s, true, 0.5);
  EXPECT_GT(wide[0], g[0] + 0.5);
}

// The reward's approaching distance (reward.approach: path) is the guide's
// path length, also when an oncoming robot makes the goal input detour: the
// same hand-computed path as above, and the straight line without the guide.
// The look-ahead (guide_ahead): robot 0 at (-1.3, 1.1), heading 0, beside
// the square's corner node (-1.22, 1.22) (c = 0.1 + 0.12), which hides the
// next node (1.22, 1.22) behind the corner (-1, 1). Without the look-ahead
// the bearing is the node's, atan2(0.12, 0.08), steep across the way along
// the top; with 0.2 m it is that of the top leg's point 0.2 m away,
// (-1.14, 1.22): atan2(0.12, 0.16), by hand. The distance entry (the path's
// length) is the same; robot 1, which sees its goal, is unchanged.
TEST(Guide, LookAheadPastANearCornerNode) {
  Scene s;
  s.add_obstacle(normalize_polygon({{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}, "square"));
  s.add_agent({}, {-1.3, 1.1}, 0.0, {3, 0});
  s.add_agent({}, {-3, 3}, M_PI / 2, {3, 3});
  const double c = 0.22;
  const auto at = goal_entries(s, true, 0.1, 0.0, 0.0), ahead = goal_entries(s, true, 0.1, 0.0, 0.2);
  EXPECT_NEAR(at[1], std::atan2(0.12, 0.08), 1e-6);
  EXPECT_NEAR(ahead[1], std::atan2(0.12, 0.16), 1e-6);
  const double len = std::hypot(0.08, 0.12) + 2.0 * (1.0 + c) + std::hypot(3.0 - 1.0 - c, 1.0 + c);
  EXPECT_NEAR(at[0], len, 1e-5);
  EXPECT_EQ(ahead[0], at[0]);
  EXPECT_EQ(ahead[2], at[2]);
  EXPECT_EQ(ahead[3], at[3]);
  // Far from any node (robot 0 of the square scene) it changes nothing.
  const Scene far = square_scene();
  const auto f0 = goal_entries(far, true, 0.1, 0.0, 0.0), f1 = goal_entries(far, true, 0.1, 0.0, 0.2);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(f0[static_cast<std::size_t>(k)], f1[static_cast<std::size_t>(k)]);
}

TEST(Guide, ApproachDistanceIsThePathLength) {
  Scene s = square_scene();
  ObsSpec spec;
  spec.laser.beams = 32;
  spec.laser.frames = 1;
  spec.guide = true;
  spec.guide_clearance = 0.1;
  const std::vector<AgentId> agents = {0, 1};
  ObservationBuilder on(spec);
  on.reset(s, agents);
  const double c = 0.22;
  EXPECT_NEAR(on.goal_distance(s, 0), 2.0 * std::hypot(2.0 - c, 1.0 + c) + 2.0 * (1.0 + c), 1e-5);
  EXPECT_NEAR(on.goal_distance(s, 1), 6.0, 1e-9);
  spec.guide = false;
  ObservationBuilder off(spec);
  off.reset(s, agents);
  EXPECT_NEAR(off.goal_distance(s, 0), 6.0, 1e-12);
}

// Without the guide (a stage's approach: path), the reward's own path: the
// same mitred path by hand with c = 0.12 + 0.02, the guide's goal distance
// at the same clearance, and a potential along the way: a robot moved
// along the first leg is nearer by just the distance moved. No obstacles:
// the straight line.
TEST(Guide, RewardPathWithoutTheGuide) {
  Scene s = square_scene();
  const std::vector<AgentId> agents = {0, 1};
  PathDistance path;
  path.reset(s, agents, 0.02);
  const double c = 0.14, len = 2.0 * std::hypot(2.0 - c, 1.0 + c) + 2.0 * (1.0 + c);
  EXPECT_NEAR(path(s, 0), len, 1e-5);
  EXPECT_NEAR(path(s, 1), 6.0, 1e-9);
  ObsSpec spec;
  spec.laser.beams = 32;
  spec.laser.frames = 1;
  spec.guide = true;
  spec.guide_clearance = 0.02;
  ObservationBuilder guided(spec);
  guided.reset(s, agents);
  EXPECT_NEAR(path(s, 0), guided.goal_distance(s, 0), 1e-12);
  // 0.5 m along the leg toward the corner node (-1 - c, 1 + c) or its mirror
  // image: either is as short.
  const Vec2 node{-1.0 - c, 1.0 + c}, from{-3.0, 0.0}, u = (node - from) / norm(node - from);
  s.set_pose(0, from + 0.5 * u, 0.0);
  EXPECT_NEAR(path(s, 0), len - 0.5, 1e-5);
  Scene open;
  open.add_agent({}, {0, 0}, 1.0, {2, 2});
  PathDistance none;
  none.reset(open, std::vector<AgentId>{0}, 0.02);
  EXPECT_NEAR(none(open, 0), std::hypot(2.0, 2.0), 1e-12);
}

TEST(Guide, WithoutObstaclesItIsTheStraightLine) {
  Scene s;
  s.add_agent({}, {0, 0}, 1.0, {2, 2});
  s.add_agent({}, {1, 0}, 0.0, {1, 5});
  const auto off = goal_entries(s, false, 0.1), on = goal_entries(s, true, 0.1);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(off[static_cast<std::size_t>(k)], on[static_cast<std::size_t>(k)]);
}

TEST(Guide, TrainingConfigurationTurnsItOn) {
  const fs::path d = fs::temp_directory_path() / ("mnav-test-guide-" + std::to_string(::getpid()));
  fs::create_directories(d);
  const std::string st = "stages: [{iterations: 1, scenes: [{family: free, agents: 2}]}]\n";
  auto load = [&](const std::string& yaml) {
    std::ofstream(d / "c.yaml") << yaml;
    return load_train_config((d / "c.yaml").string());
  };
  EXPECT_FALSE(load(st).obs.guide);  // the paper's observation by default
  EXPECT_FALSE(load("guide: null\n" + st).obs.guide);
  const TrainConfig c = load("guide: {}\n" + st);
  EXPECT_TRUE(c.obs.guide);
  EXPECT_EQ(c.obs.guide_clearance, 0.1);
  EXPECT_EQ(load("guide: {clearance: 0.3}\n" + st).obs.guide_clearance, 0.3);
  // The reward's path: per stage, the top-level reward.approach its default.
  const TrainConfig p = load("reward: {approach: path}\nstages: [{iterations: 1, scenes: [{family: free}]},\n"
                             "  {iterations: 1, approach: straight, scenes: [{family: free}]},\n"
                             "  {iterations: 1, approach_clearance: 0.05, scenes: [{family: free}]}]\n");
  EXPECT_FALSE(p.obs.guide);
  EXPECT_TRUE(p.stages[0].approach_path);
  EXPECT_FALSE(p.stages[1].approach_path);
  EXPECT_TRUE(p.stages[2].approach_path);
  EXPECT_EQ(p.stages[0].approach_clearance, 0.02);
  EXPECT_EQ(p.stages[2].approach_clearance, 0.05);
  EXPECT_FALSE(load(st).stages[0].approach_path);  // the paper's straight line by default
  fs::remove_all(d);
}

namespace {

// Two corridors 0.6 m wide (y in [1.2, 1.8] and [-1.8, -1.2]) through a wall
// at x in [-1, 1] of a closed hall. Robot 0 at (-3, 1.5) facing +x, going to
// (3, 1.5): its way is the upper corridor. Robot 1 stands in the upper
// corridor at (0, 1.5) with heading `theta1`, going to (-3, -1.5).
Scene corridors(double theta1) {
  Scene s;
  auto box = [&](double x0, double y0, double x1, double y1) {
    s.add_obstacle(normalize_polygon({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, "box"));
  };
  box(-5.2, -4.2, 5.2, -4);
  box(-5.2, 4, 5.2, 4.2);
  box(-5.2, -4, -5, 4);
  box(5, -4, 5.2, 4);
  box(-1, 1.8, 1, 4);
  box(-1, -1.2, 1, 1.2);
  box(-1, -4, 1, -1.8);
  s.add_agent({}, {-3, 1.5}, 0.0, {3, 1.5});
  s.add_agent({}, {0, 1.5}, theta1, {-3, -1.5});
  return s;
}

// Robot 0's goal entries with the guide and one-way passages narrower than `lane`.
std::vector<float> lane_entries(const Scene& s, double lane) {
  const auto g = goal_entries(s, true, 0.1, lane);
  return {g[0], g[1]};
}

}  // namespace

// An oncoming robot in the one-way corridor ahead sends robot 0 to the
// other corridor (a longer path, a bearing below the heading); the same
// robot facing away (going the same way) or lane 0 changes nothing.
TEST(Guide, OncomingRobotInANarrowPassageIsRoutedRound) {
  const auto plain = lane_entries(corridors(M_PI), 0.0);
  EXPECT_NEAR(plain[0], 6.0, 1e-5);  // straight through the upper corridor
  EXPECT_NEAR(plain[1], 0.0, 1e-6);
  const auto round = lane_entries(corridors(M_PI), 0.8);
  EXPECT_GT(round[0], 2.0 * std::hypot(2.0, 2.7) - 1e-4);  // down to the lower corridor and back
  EXPECT_LT(round[1], -0.5);                                // heading for it
  const auto same_way = lane_entries(corridors(0.0), 0.8);
  EXPECT_EQ(same_way[0], plain[0]);
  EXPECT_EQ(same_way[1], plain[1]);
  // A corridor wider than the lane is two-way: nothing changes.
  const auto wide = lane_entries(corridors(M_PI), 0.5);
  EXPECT_EQ(wide[0], plain[0]);
  EXPECT_EQ(wide[1], plain[1]);
}
