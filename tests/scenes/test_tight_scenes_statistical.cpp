// Statistical: nh-orca on the tight-space test scenes (scenarios/tight/),
// 16 seeds each with starts jittered by up to 5 cm (about 3 s). Label `statistical`.
// Oracle: the Scene's FCL collision check.
#include <gtest/gtest.h>

#include <map>

#include "mnav/baselines/baselines.hpp"
#include "tight_scenes.hpp"

using namespace mnav;

TEST(TightScenesStatistical, NhOrcaNeverCollidesAndMostlyArrives) {
  Registries reg;
  baselines::register_baselines(reg);
  // Success measured over these 16 jittered seeds (40 seeds in brackets):
  // abreast 1.00 (1.00), corridor-two-way 0.90 (0.93), door 0.80 (0.82),
  // junction 0.67 (0.67), parked 0.86 (0.85), queue 1.00 (1.00). The rest
  // are stuck: NH-ORCA deadlocks in the door and at the junction but never
  // collides. Thresholds keep a margin of 0.1-0.17 below the measurement.
  const std::map<std::string, double> least{{"abreast.yaml", 0.9}, {"corridor-two-way.yaml", 0.75},
                                            {"door.yaml", 0.65},   {"junction.yaml", 0.5},
                                            {"parked.yaml", 0.7},  {"queue.yaml", 0.9}};
  const auto rates = tight::run_tight_scenes(reg, "nh-orca", {}, 16, 1, 0.05, 2);
  ASSERT_EQ(rates.size(), least.size()) << "a scene was added or removed: set its threshold here";
  for (const auto& r : rates) {
    EXPECT_EQ(r.collided, 0) << r.scene;
    EXPECT_GE(r.success(), least.at(r.scene)) << r.scene;
    std::printf("nh-orca %-24s success %.3f collision %.3f stuck %.3f\n", r.scene.c_str(), r.success(),
                r.collision(), r.stuck_rate());
  }
}
