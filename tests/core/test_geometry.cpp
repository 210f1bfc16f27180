#include <gtest/gtest.h>

#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"

using namespace mnav;

TEST(Geometry, NormalizeMakesCcw) {
  const Polygon cw{{0, 0}, {0, 1}, {1, 1}, {1, 0}};
  const Polygon p = normalize_polygon(cw, "o");
  EXPECT_GT(signed_area(p), 0.0);
  EXPECT_DOUBLE_EQ(signed_area(p), 1.0);
}
