// Map encoders against a brute-force reference written independently of the
// production code: every cell tested against every object with
//   disc meets square   iff the centre is inside the square or the distance
//                           to one of its four edges is <= r;
//   polygon meets square iff a polygon vertex is in the square, a square
//                           corner is in the polygon, or two edges intersect.
// Plus hand-computed cells on boundaries, rotated local maps, agents partly
// outside the map and the dense batch. The brute-force reference lives in
// map_oracle.hpp; the extra (motion) channels are tested in
// test_motion_map_extra.cpp.
#include <gtest/gtest.h>
#include "map_oracle.hpp"

namespace {
using namespace mnav_test_maps;

TEST(MotionMap, GlobalMatchesBruteForce) {
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    const Scene sc = random_scene(seed, 25, 7.0);
    for (MapConfig cfg : {MapConfig{MapFrame::Global, 40, 16.0}, MapConfig{MapFrame::Global, 33, 12.3}}) {
      MotionMapEncoder enc(cfg);
      for (AgentId i = 0; i < sc.num_agents(); i += 3)
        ASSERT_EQ(dense(encode_one(enc, sc, i)), reference(sc, i, cfg)) << "seed " << seed << " agent " << i;
    }
  }
}

TEST(MotionMap, LocalMatchesBruteForce) {
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    const Scene sc = random_scene(seed + 10, 25, 7.0);
    for (MapConfig cfg : {MapConfig{MapFrame::Local, 40, 8.0}, MapConfig{MapFrame::Local, 31, 20.0}}) {
      MotionMapEncoder enc(cfg);
      for (AgentId i = 0; i < sc.num_agents(); i += 2)
        ASSERT_EQ(dense(encode_one(enc, sc, i)), reference(sc, i, cfg)) << "seed " << seed << " agent " << i;
    }
  }
}

TEST(MotionMap, BatchEqualsSingle) {
  const Scene sc = random_scene(3, 20, 6.0);
  for (MapFrame f : {MapFrame::Global, MapFrame::Local}) {
    MotionMapEncoder enc({f, 32, 12.0});
    std::vector<AgentId> ids;
    for (AgentId i = 0; i < sc.num_agents(); ++i) ids.push_back(i);
    std::vector<SparseMap> batch(ids.size());
    enc.encode(sc, ids, batch);
    for (AgentId i = 0; i < sc.num_agents(); ++i) EXPECT_EQ(dense(batch[i]), dense(encode_one(enc, sc, i)));
  }
}

// 4 x 4 cells over 4 m: boundaries at -2, -1, 0, 1, 2. Row r covers
// y in [1 - r, 2 - r], column c covers x in [c - 2, c - 1].
std::map<std::pair<int, int>, int> cells_of(const SparseMap& m) {
  std::map<std::pair<int, int>, int> out;
  for (auto [idx, v] : m.entries) out[{static_cast<int>(idx / m.cells), static_cast<int>(idx % m.cells)}] = static_cast<int>(v);
  return out;
}

TEST(MotionMap, DiscTouchingCellBoundariesMarksBothCells) {
  Scene sc;
  mnav::AgentParams p;
  p.radius = 0.5;
  sc.add_agent(p, {0.5, 0.5}, 0.0, {-1.5, -1.5});  // own disc touches x = 0, x = 1, y = 0, y = 1
  MotionMapEncoder enc({MapFrame::Global, 4, 4.0});
  const auto got = cells_of(encode_one(enc, sc, 0));
  // Own disc: its cell (row 1, col 2) and the four edge neighbours touched
  // at one point each; diagonal neighbours are 0.707 m > 0.5 m away.
  // Goal disc (-1.5, -1.5), r 0.5: touches x = -1 and y = -1.
  const std::map<std::pair<int, int>, int> want{
      {{1, 2}, 1}, {{0, 2}, 1}, {{2, 2}, 1}, {{1, 1}, 1}, {{1, 3}, 1},
      {{3, 0}, 3}, {{2, 0}, 3}, {{3, 1}, 3}};
  EXPECT_EQ(got, want);
}

TEST(MotionMap, PolygonTouchingACornerOrEdgeMarksEveryCellItTouches) {
  Scene sc;
  // Triangle with one vertex on the grid corner (0, 0), inside cell (1, 2).
  sc.add_obstacle(mnav::normalize_polygon({{0, 0}, {0.5, 0.25}, {0.25, 0.5}}, "tri"));
  // A box whose left side lies on x = -1 (columns 0 and 1), y in [-1.75, -1.25].
  sc.add_obstacle(mnav::normalize_polygon({{-1, -1.75}, {-0.5, -1.75}, {-0.5, -1.25}, {-1, -1.25}}, "box"));
  mnav::AgentParams p;
  p.radius = 0.1;
  sc.add_agent(p, {1.5, 1.5}, 0.0, {1.5, 1.5});  // own disc and goal in cell (0, 3): 1 wins
  MotionMapEncoder enc({MapFrame::Global, 4, 4.0});
  const std::map<std::pair<int, int>, int> want{
      {{1, 2}, 4}, {{1, 1}, 4}, {{2, 1}, 4}, {{2, 2}, 4},  // the four cells around (0, 0)
      {{3, 0}, 4}, {{3, 1}, 4},                          // box on x = -1
      {{0, 3}, 1}};
  EXPECT_EQ(cells_of(encode_one(enc, sc, 0)), want);
}

TEST(MotionMap, PriorityOwnOtherGoalObstacle) {
  Scene sc;
  sc.add_obstacle(mnav::normalize_polygon({{-2, -2}, {2, -2}, {2, 2}, {-2, 2}}, "floor"));  // covers the map
  mnav::AgentParams p;
  p.radius = 0.25;
  sc.add_agent(p, {-1.5, 1.5}, 0.0, {0.5, 0.5});   // agent 0, goal in cell (1, 2)
  sc.add_agent(p, {0.5, 0.5}, 0.0, {-1.5, -1.5});  // agent 1 sits on agent 0's goal
  MotionMapEncoder enc({MapFrame::Global, 4, 4.0});
  const auto m0 = cells_of(encode_one(enc, sc, 0));
  EXPECT_EQ(m0.at({0, 0}), 1);
  EXPECT_EQ(m0.at({1, 2}), 2);  // other agent beats own goal
  EXPECT_EQ(m0.at({3, 3}), 4);
  EXPECT_EQ(m0.size(), 16u);
  const auto m1 = cells_of(encode_one(enc, sc, 1));
  EXPECT_EQ(m1.at({1, 2}), 1);
  EXPECT_EQ(m1.at({0, 0}), 2);
  EXPECT_EQ(m1.at({3, 0}), 3);  // own goal beats the obstacle
}

TEST(MotionMap, LocalMapIsInTheAgentFrame) {
  // Agent at the origin heading +y (pi/2). Another agent 2.5 m ahead appears
  // right of the centre (local +x); one 2.5 m to the agent's left appears above.
  Scene sc;
  sc.add_agent({}, {0, 0}, kPi / 2, {-2.5, 0.3});   // goal to the left (local +y)
  sc.add_agent({}, {0.3, 2.5}, 0.0, {9, 9});         // ahead, slightly right
  MotionMapEncoder enc({MapFrame::Local, 16, 8.0});  // 0.5 m cells
  const auto got = cells_of(encode_one(enc, sc, 0));
  // Local (2.5, -0.3): column (2.5 + 4) / 0.5 = 13, row (4 + 0.3) / 0.5 = 8.
  EXPECT_EQ(got.at({8, 13}), 2);
  EXPECT_EQ(got.count({8, 2}), 0u);  // not mirrored to the left
  // Goal local (0.3, 2.5): row (4 - 2.5) / 0.5 = 3, column (0.3 + 4) / 0.5 = 8.
  EXPECT_EQ(got.at({3, 8}), 3);
  // Own disc at the centre: touches the four centre cells.
  for (auto rc : {std::pair{7, 7}, {7, 8}, {8, 7}, {8, 8}}) EXPECT_EQ(got.at(rc), 1);
  MapConfig cfg{MapFrame::Local, 16, 8.0};
  EXPECT_EQ(dense(encode_one(enc, sc, 0)), reference(sc, 0, cfg));
}

TEST(MotionMap, AgentsPartlyOrWhollyOutsideTheMap) {
  Scene sc;
  mnav::AgentParams p;
  p.radius = 0.5;
  sc.add_agent(p, {2.25, 0.5}, 0.0, {100, 100});  // straddles the right border x = 2
  sc.add_agent(p, {-9, -9}, 0.0, {0, 0});        // far outside
  sc.add_obstacle(mnav::normalize_polygon({{-3, 1.5}, {-1.5, 1.5}, {-1.5, 3}, {-3, 3}}, "corner"));
  for (MapConfig cfg : {MapConfig{MapFrame::Global, 8, 4.0}, MapConfig{MapFrame::Local, 8, 4.0}}) {
    MotionMapEncoder enc(cfg);
    for (AgentId i = 0; i < 2; ++i) EXPECT_EQ(dense(encode_one(enc, sc, i)), reference(sc, i, cfg));
  }
  MotionMapEncoder enc({MapFrame::Global, 8, 4.0});
  const auto m1 = cells_of(encode_one(enc, sc, 1));
  for (auto& [rc, v] : m1) EXPECT_NE(v, 1);  // agent 1 itself is off the map
}

TEST(MotionMap, ObstaclesChangeWithTheScene) {
  MotionMapEncoder enc({MapFrame::Global, 8, 8.0});
  Scene a;
  a.add_agent({}, {3, 3}, 0.0, {3, 3});
  a.add_obstacle(box({-2, -2}, 1, 1, 0));
  Scene b;
  b.add_agent({}, {3, 3}, 0.0, {3, 3});
  b.add_obstacle(box({2, -2}, 1, 1, 0.3));
  EXPECT_EQ(dense(encode_one(enc, a, 0)), reference(a, 0, enc.config()));
  EXPECT_EQ(dense(encode_one(enc, b, 0)), reference(b, 0, enc.config()));
}

TEST(MotionMap, PresetsAndRegistry) {
  EXPECT_EQ(mnav::maps::map_preset(MapFrame::Global, "paper").extent, 500.0);
  EXPECT_EQ(mnav::maps::map_preset(MapFrame::Local, "paper").extent, 250.0);
  EXPECT_EQ(mnav::maps::map_preset(MapFrame::Local, "paper").cells, 250u);
  EXPECT_EQ(mnav::maps::map_preset(MapFrame::Local, "compact").cells, 64u);
  EXPECT_THROW(mnav::maps::map_preset(MapFrame::Local, "huge"), mnav::Error);
  mnav::Registries r;
  mnav::maps::register_maps(r);
  EXPECT_EQ(r.maps.create("global-map", {})->cells(), 250u);
  EXPECT_EQ(r.maps.create("local-map", {{"preset", "compact"}})->cells(), 64u);
  EXPECT_EQ(r.maps.create("local-map", {{"cells", "10"}})->cells(), 10u);
  EXPECT_THROW(r.maps.create("local-map", {{"cells", "5000"}}), mnav::Error);
  EXPECT_THROW(r.maps.create("local-map", {{"extent", "-1"}}), mnav::Error);
  EXPECT_THROW(r.maps.create("local-map", {{"preset", "x"}}), mnav::Error);
  EXPECT_THROW(MotionMapEncoder(MapConfig{MapFrame::Global, 0, 1.0}), mnav::Error);
  EXPECT_THROW(MotionMapEncoder(MapConfig{MapFrame::Global, 8, std::nan("")}), mnav::Error);
}

TEST(MotionMap, DenseBatch) {
  std::vector<SparseMap> maps(2);
  maps[0] = {3, 1, {{0, 1.0f}, {4, 2.0f}}};
  maps[1] = {3, 1, {{8, 4.0f}}};
  std::vector<float> out(18, 7.0f);
  mnav::maps::materialize(maps, out);
  const std::vector<float> want{1, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 4};
  EXPECT_EQ(out, want);
  std::vector<float> small(17);
  EXPECT_THROW(mnav::maps::materialize(maps, small), mnav::Error);
  maps[1].cells = 4;
  EXPECT_THROW(mnav::maps::materialize(maps, out), mnav::Error);
  // A real batch: same as the per-map dense grids.
  const Scene sc = random_scene(1, 10, 5.0);
  MotionMapEncoder enc({MapFrame::Local, 20, 10.0});
  std::vector<AgentId> ids{0, 3, 7};
  std::vector<SparseMap> batch(3);
  enc.encode(sc, ids, batch);
  std::vector<float> t(3 * 400);
  mnav::maps::materialize(batch, t);
  for (std::size_t k = 0; k < 3; ++k) {
    const auto d = dense(batch[k]);
    for (std::size_t q = 0; q < 400; ++q) ASSERT_EQ(t[k * 400 + q], static_cast<float>(d[q]));
  }
}

}  // namespace
