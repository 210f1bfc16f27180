// The tight-space test scenes (scenarios/tight/): every file loads, is
// valid, is documented, and keeps its robots within the scene.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "mnav/core/scenario.hpp"
#include "tight_scenes.hpp"

using namespace mnav;

TEST(TightScenes, EveryFileLoadsValidAndDocumented) {
  const auto files = tight::tight_scene_files();
  ASSERT_GE(files.size(), 5u);
  std::ifstream readme(std::string(MNAV_SOURCE_DIR) + "/scenarios/tight/README.md");
  std::stringstream doc;
  doc << readme.rdbuf();
  std::set<std::string> names;
  for (const auto& f : files) {
    SCOPED_TRACE(f);
    Scenario s;
    ASSERT_NO_THROW(s = load_scenario(f));
    EXPECT_NO_THROW(validate_scenario(s));
    EXPECT_TRUE(names.insert(s.name).second) << "duplicate name " << s.name;
    EXPECT_EQ(s.name.rfind("tight-", 0), 0u) << s.name;
    EXPECT_GE(s.agents.size(), 2u);
    EXPECT_FALSE(s.obstacles.empty());
    EXPECT_LE(s.config.time_limit, 120.0);
    EXPECT_NE(doc.str().find(std::filesystem::path(f).filename().string()), std::string::npos)
        << "not in scenarios/tight/README.md";
    // Starts and goals inside the walls: every point lies within the
    // obstacles' bounding box.
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (const auto& o : s.obstacles)
      for (const auto& v : o) x0 = std::min(x0, v.x), y0 = std::min(y0, v.y), x1 = std::max(x1, v.x), y1 = std::max(y1, v.y);
    for (const auto& a : s.agents) {
      EXPECT_GT(norm(a.goal - a.start), s.config.goal_tolerance);
      for (const Vec2 p : {a.start, a.goal}) {
        EXPECT_TRUE(p.x > x0 && p.x < x1 && p.y > y0 && p.y < y1) << p.x << "," << p.y;
      }
    }
  }
}

TEST(TightScenes, JitterKeepsScenesValidAndDiffersBySeed) {
  for (const auto& f : tight::tight_scene_files()) {
    const Scenario s = load_scenario(f);
    EXPECT_EQ(to_yaml(tight::jittered(s, 3, 0.0)), to_yaml(s));
    const Scenario a = tight::jittered(s, 1, 0.05), b = tight::jittered(s, 2, 0.05);
    EXPECT_NO_THROW(validate_scenario(a)) << f;
    EXPECT_NE(to_yaml(a), to_yaml(b)) << f;
    EXPECT_EQ(to_yaml(a), to_yaml(tight::jittered(s, 1, 0.05))) << f;
  }
}
