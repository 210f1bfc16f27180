#include <gtest/gtest.h>

#include "mnav/core/scene.hpp"

using namespace mnav;

TEST(Scene, StraightLineDifferential) {
  Scene s;
  s.add_agent({}, {0, 0}, 0.0, {10, 0});
  std::vector<Action> a{Action::unicycle(1.0, 0.0)};
  s.step(a);
  EXPECT_NEAR(s.px()[0], 0.1, 1e-12);
}
