// Polygon normalisation and triangulation against hand-made cases and
// independent checks (areas, point sampling).
#include <gtest/gtest.h>

#include <cmath>

#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"
#include "mnav/core/rng.hpp"

using namespace mnav;

namespace {
double tri_area(const std::array<Vec2, 3>& t) { return 0.5 * cross(t[1] - t[0], t[2] - t[0]); }

bool in_triangle(Vec2 p, const std::array<Vec2, 3>& t) {
  const double a = cross(t[1] - t[0], p - t[0]), b = cross(t[2] - t[1], p - t[1]), c = cross(t[0] - t[2], p - t[2]);
  return (a >= 0 && b >= 0 && c >= 0) || (a <= 0 && b <= 0 && c <= 0);
}
}  // namespace

TEST(Geometry, NormalizeMakesClockwiseCounterClockwise) {
  const Polygon cw{{0, 0}, {0, 1}, {1, 1}, {1, 0}};
  const Polygon p = normalize_polygon(cw, "o");
  EXPECT_DOUBLE_EQ(signed_area(p), 1.0);
}

TEST(Geometry, NormalizeDropsClosingDuplicateAndCollinearVertices) {
  const Polygon p = normalize_polygon({{0, 0}, {1, 0}, {2, 0}, {2, 2}, {2, 2}, {0, 2}, {0, 0}}, "o");
  EXPECT_EQ(p.size(), 4u);
  EXPECT_DOUBLE_EQ(signed_area(p), 4.0);
}

TEST(Geometry, RejectsSelfIntersectingBowtie) {
  try {
    normalize_polygon({{0, 0}, {1, 1}, {1, 0}, {0, 1}}, "obstacles[3]");
    FAIL() << "bow-tie accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.field(), "obstacles[3]");
    EXPECT_NE(std::string(e.what()).find("not simple"), std::string::npos);
  }
}

TEST(Geometry, RejectsDegenerate) {
  EXPECT_THROW(normalize_polygon({{0, 0}, {1, 1}}, "o"), Error);
  EXPECT_THROW(normalize_polygon({{0, 0}, {1, 1}, {2, 2}}, "o"), Error);        // collinear
  EXPECT_THROW(normalize_polygon({{0, 0}, {0, 0}, {0, 0}, {1, 0}}, "o"), Error);  // repeated
  EXPECT_THROW(normalize_polygon({{0, 0}, {1, 0}, {NAN, 1}}, "o"), Error);
}

TEST(Geometry, RejectsPolygonTouchingItselfAtAVertex) {
  // Two squares sharing the vertex (1,1), traced as one outline.
  EXPECT_THROW(normalize_polygon({{0, 0}, {1, 0}, {1, 1}, {2, 1}, {2, 2}, {1, 2}, {1, 1}, {0, 1}}, "o"), Error);
}

TEST(Geometry, TriangulationCoversNonConvexPolygonExactly) {
  // An L-shape and a comb: triangle areas add up, and random points are in
  // the polygon (crossing test) iff they are in some triangle.
  const std::vector<Polygon> shapes{
      {{0, 0}, {3, 0}, {3, 1}, {1, 1}, {1, 3}, {0, 3}},
      {{0, 0}, {5, 0}, {5, 3}, {4, 3}, {4, 1}, {3, 1}, {3, 3}, {2, 3}, {2, 1}, {1, 1}, {1, 3}, {0, 3}}};
  Rng rng(7);
  for (const auto& raw : shapes) {
    const Polygon p = normalize_polygon(raw, "o");
    const auto tris = triangulate_polygon(p);
    double area = 0.0;
    for (const auto& t : tris) {
      EXPECT_GT(tri_area(t), 0.0);
      area += tri_area(t);
    }
    EXPECT_NEAR(area, signed_area(p), 1e-12);
    for (int k = 0; k < 2000; ++k) {
      const Vec2 q{rng.uniform(-0.5, 5.5), rng.uniform(-0.5, 3.5)};
      bool in_any = false;
      for (const auto& t : tris) in_any = in_any || in_triangle(q, t);
      EXPECT_EQ(in_any, point_in_polygon(q, p)) << q.x << "," << q.y;
    }
  }
}

TEST(Geometry, DiscMeetsPolygonHandCases) {
  const Polygon sq{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_TRUE(disc_meets_polygon({0.5, 0.5}, 0.01, sq));    // inside
  EXPECT_TRUE(disc_meets_polygon({1.5, 0.5}, 0.5, sq));     // touching the edge
  EXPECT_FALSE(disc_meets_polygon({1.5, 0.5}, 0.49, sq));
  EXPECT_FALSE(disc_meets_polygon({1.5, 1.5}, 0.7, sq));    // corner at distance 0.7071
  EXPECT_TRUE(disc_meets_polygon({1.5, 1.5}, 0.71, sq));
}
