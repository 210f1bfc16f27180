// The extra (motion) channels against a dense reference built from the
// brute-force disc test: per cell the owning disc (observer first, then the
// smallest id) and its values from the documented formulas.
#include "map_oracle.hpp"
#include "mnav/core/parallel.hpp"

namespace {
using namespace mnav_test_maps;

// ---- extra channels (extra = motion) -----------------------------------------

// Dense reference of channels 1..3 (3 x h x w): on every cell some agent's
// disc meets (brute-force test), the owner's cos, sin of its heading in the
// map frame and v / v_max clamped to [0, 1]; owner = the observer if its disc
// meets the cell, else the smallest id.
std::vector<float> reference_motion(const Scene& sc, AgentId i, const MapConfig& cfg) {
  const std::uint32_t n = cfg.cells;
  const double E = cfg.extent;
  const bool local = cfg.frame == MapFrame::Local;
  auto tf = [&](Vec2 q) { return to_map_frame(sc, i, local, q); };
  const std::size_t plane = std::size_t{n} * n;
  std::vector<float> out(3 * plane, 0.0f);
  for (std::uint32_t r = 0; r < n; ++r)
    for (std::uint32_t col = 0; col < n; ++col) {
      const Sq sq{-E / 2 + (col * E) / n, E / 2 - ((r + 1) * E) / n, -E / 2 + ((col + 1) * E) / n, E / 2 - (r * E) / n};
      long owner = -1;
      if (disc_meets(local ? Vec2{0, 0} : sc.position(i), sc.radius(i), sq)) owner = i;
      for (AgentId j = 0; owner < 0 && j < sc.num_agents(); ++j)
        if (j != i && disc_meets(tf(sc.position(j)), sc.radius(j), sq)) owner = j;
      if (owner < 0) continue;
      const auto j = static_cast<AgentId>(owner);
      const double rel = sc.theta()[j] - (local ? sc.theta()[i] : 0.0);
      double sp = sc.v()[j] / sc.params(j).max_speed;
      sp = sp < 0 ? 0 : (sp > 1 ? 1 : sp);
      const std::size_t q = std::size_t{r} * n + col;
      out[q] = static_cast<float>(std::cos(rel));
      out[plane + q] = static_cast<float>(std::sin(rel));
      out[2 * plane + q] = static_cast<float>(sp);
    }
  return out;
}

// All channels of a map, dense (C x h x w), checking the entry contract.
std::vector<float> dense_all(const SparseMap& m) {
  std::vector<float> out(std::size_t{m.channels} * m.cells * m.cells, 0.0f);
  std::uint32_t last = 0;
  bool first = true;
  for (auto [idx, val] : m.entries) {
    EXPECT_LT(idx, out.size());
    EXPECT_TRUE(first || idx > last) << "entries not strictly ascending";
    EXPECT_NE(val, 0.0f) << "stored zero at " << idx;
    first = false;
    last = idx;
    if (idx < out.size()) out[idx] = val;
  }
  return out;
}

// Channel 0 as codes, channels 1..3 as floats.
void split(const std::vector<float>& all, std::size_t plane, std::vector<int>& codes, std::vector<float>& motion) {
  codes.assign(plane, 0);
  for (std::size_t q = 0; q < plane; ++q) codes[q] = static_cast<int>(all[q]);
  motion.assign(all.begin() + static_cast<std::ptrdiff_t>(plane), all.end());
}

// A random scene whose agents have moved: random max speeds, a few steps of
// random unicycle commands (some below 0 or above v_max, clipped; some
// agents stopped), so headings and speeds vary. Collisions disabled (huge
// tolerance) so agents are rarely stopped by contact (a stopped agent has
// speed 0, also fine); a few holonomic agents.
Scene moving_scene(std::uint64_t seed, int agents, double half, int steps) {
  mnav::Rng rng(seed, 23);
  mnav::SceneConfig cfg;
  cfg.collision_tolerance = 1e9;
  cfg.goal_tolerance = 1e-9;
  Scene sc(cfg);
  for (int b = 0; b < 5; ++b)
    sc.add_obstacle(box({rng.uniform(-half, half), rng.uniform(-half, half)}, rng.uniform(0.2, 2.5),
                        rng.uniform(0.1, 1.5), rng.uniform(0.0, kPi)));
  for (int k = 0; k < agents; ++k) {
    mnav::AgentParams p;
    p.radius = rng.uniform(0.05, 0.6);
    p.max_speed = rng.uniform(0.3, 2.0);
    p.max_angular = rng.uniform(0.5, 3.0);
    if (k % 7 == 3) p.kinematics = mnav::Kinematics::Holonomic;
    const Vec2 pos{rng.uniform(-half, half), rng.uniform(-half, half)};
    const Vec2 goal{rng.uniform(-half, half), rng.uniform(-half, half)};
    sc.add_agent(p, pos, k % 5 == 0 ? 0.0 : rng.uniform(-kPi, kPi), goal);
  }
  std::vector<mnav::Action> act(sc.num_agents());
  for (int t = 0; t < steps; ++t) {
    for (AgentId j = 0; j < sc.num_agents(); ++j) {
      const double vmax = sc.params(j).max_speed;
      if (j % 5 == 0) act[j] = mnav::Action::unicycle(0.0, 0.0);  // stays still, heading 0
      else if (sc.params(j).kinematics == mnav::Kinematics::Holonomic)
        act[j] = mnav::Action::velocity({rng.uniform(-1.5, 1.5) * vmax, rng.uniform(-1.5, 1.5) * vmax});
      else
        act[j] = mnav::Action::unicycle(rng.uniform(-0.2, 1.3) * vmax, rng.uniform(-3.0, 3.0));
    }
    sc.step(act);
  }
  return sc;
}

TEST(MotionMap, ExtraChannelsMatchBruteForce) {
  std::size_t zero_speed = 0, nonzero_speed = 0, full_speed = 0;
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    const Scene sc = moving_scene(seed + 100, 25, 6.0, 4);
    for (MapConfig cfg : {MapConfig{MapFrame::Global, 40, 14.0, MapExtra::Motion},
                          MapConfig{MapFrame::Global, 33, 12.3, MapExtra::Motion},
                          MapConfig{MapFrame::Local, 40, 8.0, MapExtra::Motion},
                          MapConfig{MapFrame::Local, 31, 20.0, MapExtra::Motion}}) {
      MotionMapEncoder enc(cfg);
      MapConfig plain = cfg;
      plain.extra = MapExtra::None;
      MotionMapEncoder enc1(plain);
      ASSERT_EQ(enc.channels(), 4u);
      ASSERT_EQ(enc1.channels(), 1u);
      const std::size_t plane = std::size_t{cfg.cells} * cfg.cells;
      for (AgentId i = 0; i < sc.num_agents(); i += 2) {
        const SparseMap m = encode_one(enc, sc, i);
        ASSERT_EQ(m.channels, 4u);
        ASSERT_EQ(m.cells, cfg.cells);
        std::vector<int> codes;
        std::vector<float> motion;
        split(dense_all(m), plane, codes, motion);
        ASSERT_EQ(codes, reference(sc, i, cfg)) << "seed " << seed << " agent " << i;
        const std::vector<float> want = reference_motion(sc, i, cfg);
        for (std::size_t q = 0; q < want.size(); ++q)
          ASSERT_EQ(motion[q], want[q]) << "seed " << seed << " agent " << i << " channel " << 1 + q / plane
                                        << " cell " << q % plane;
        // Channel 0 is exactly the one-channel map; motion values sit
        // exactly on the agent cells (codes 1 and 2), nothing elsewhere.
        const SparseMap m1 = encode_one(enc1, sc, i);
        ASSERT_EQ(m1.channels, 1u);
        ASSERT_EQ(std::vector(m.entries.begin(), m.entries.begin() + static_cast<std::ptrdiff_t>(m1.entries.size())),
                  m1.entries);
        for (std::size_t q = 0; q < plane; ++q) {
          const bool agent_cell = codes[q] == 1 || codes[q] == 2;
          const float co = motion[q], si = motion[plane + q], sp = motion[2 * plane + q];
          if (!agent_cell) {
            ASSERT_TRUE(co == 0 && si == 0 && sp == 0);
            continue;
          }
          // An independent check of the heading: a unit vector (to float precision).
          ASSERT_NEAR(double{co} * co + double{si} * si, 1.0, 1e-6);
          ASSERT_GE(sp, 0.0f);
          ASSERT_LE(sp, 1.0f);
          (sp == 0.0f ? zero_speed : (sp == 1.0f ? full_speed : nonzero_speed))++;
        }
      }
    }
  }
  // The scenes exercise stopped, partial and full-speed agents.
  EXPECT_GT(zero_speed, 0u);
  EXPECT_GT(nonzero_speed, 0u);
  EXPECT_GT(full_speed, 0u);
}

// Drawn on a pool (ConcurrentMapEncoder::encode), the maps of a batch are
// the serial ones, entry for entry, in both frames, with and without the
// motion channels, for a shuffled subset of the agents; every third one is
// checked against the brute-force codes as well.
TEST(MotionMap, ConcurrentEncodeIsTheSerialOne) {
  const Scene sc = moving_scene(21, 120, 9.0, 3);
  std::vector<AgentId> ids;
  for (AgentId i = 0; i < sc.num_agents(); ++i)
    if (i % 5 != 1) ids.push_back(i);
  mnav::Rng rng(21, 2);
  for (std::size_t k = ids.size(); k > 1; --k) std::swap(ids[k - 1], ids[rng.below(k)]);
  mnav::ThreadPool pool(3);
  for (MapFrame f : {MapFrame::Global, MapFrame::Local})
    for (MapExtra x : {MapExtra::None, MapExtra::Motion}) {
      const MapConfig cfg{f, 32, 12.0, x};
      MotionMapEncoder serial(cfg), parallel(cfg);
      std::vector<SparseMap> a(ids.size()), b(ids.size());
      serial.encode(sc, ids, a);
      parallel.encode(sc, ids, b, pool);
      for (std::size_t k = 0; k < ids.size(); ++k) {
        ASSERT_EQ(a[k].entries, b[k].entries) << "agent " << ids[k];
        ASSERT_EQ(a[k].channels, b[k].channels);
        ASSERT_EQ(a[k].cells, b[k].cells);
      }
      const std::size_t plane = std::size_t{cfg.cells} * cfg.cells;
      for (std::size_t k = 0; k < ids.size(); k += 3) {
        std::vector<int> codes;
        std::vector<float> motion;
        split(dense_all(b[k]), plane, codes, motion);
        ASSERT_EQ(codes, reference(sc, ids[k], cfg)) << "agent " << ids[k];
      }
    }
}

TEST(MotionMap, ExtraChannelsBatchEqualsSingle) {
  const Scene sc = moving_scene(7, 20, 5.0, 3);
  for (MapFrame f : {MapFrame::Global, MapFrame::Local}) {
    MotionMapEncoder enc({f, 32, 12.0, MapExtra::Motion});
    std::vector<AgentId> ids;
    for (AgentId i = 0; i < sc.num_agents(); ++i) ids.push_back(i);
    std::vector<SparseMap> batch(ids.size());
    enc.encode(sc, ids, batch);
    for (AgentId i = 0; i < sc.num_agents(); ++i) {
      EXPECT_EQ(batch[i].channels, 4u);
      EXPECT_EQ(batch[i].entries, encode_one(enc, sc, i).entries);
    }
  }
}

// Observer heading pi/2 at the origin; another agent ahead of it (world +y)
// heading 0 at half its maximum speed. In the local map it is at local
// (2.5, -0.35) with relative heading -pi/2: cos ~ 6e-17 (cos of the double
// nearest -pi/2, not exactly 0), sin -1, speed 0.5. The observer's own cells
// hold cos 1; its sin (0) and speed (0, it stands still) are not stored.
TEST(MotionMap, ExtraChannelsLocalHandComputed) {
  Scene sc;
  sc.add_agent({}, {0, 0}, kPi / 2, {-2.5, 0.3});
  sc.add_agent({}, {0.3, 2.5}, 0.0, {9, 2.5});
  const mnav::Action act[] = {mnav::Action::unicycle(0.0, 0.0), mnav::Action::unicycle(0.5, 0.0)};
  sc.step(act);  // agent 1 moves 0.05 m along +x to (0.35, 2.5), v = 0.5
  ASSERT_DOUBLE_EQ(sc.px()[1], 0.35);
  ASSERT_EQ(sc.theta()[1], 0.0);
  ASSERT_EQ(sc.v()[1], 0.5);
  ASSERT_EQ(sc.v()[0], 0.0);
  const std::uint32_t n = 16;
  MotionMapEncoder enc({MapFrame::Local, n, 8.0, MapExtra::Motion});  // 0.5 m cells
  const SparseMap m = encode_one(enc, sc, 0);
  ASSERT_EQ(m.channels, 4u);
  std::map<std::pair<std::uint32_t, std::pair<int, int>>, float> got;  // (channel, (row, col)) -> value
  for (auto [idx, v] : m.entries) got[{idx / (n * n), {static_cast<int>(idx % (n * n) / n), static_cast<int>(idx % n)}}] = v;
  // Agent 1, r = 0.12 at local (2.5, -0.35): x in [2.38, 2.62] -> columns 12, 13;
  // y in [-0.47, -0.23] -> row 8.
  for (auto rc : {std::pair{8, 12}, {8, 13}}) {
    EXPECT_EQ(got.at({0, rc}), 2.0f);
    EXPECT_EQ(got.at({2, rc}), -1.0f);  // sin(-pi/2)
    EXPECT_EQ(got.at({3, rc}), 0.5f);   // v / v_max
    const auto it = got.find({1, rc});  // cos(-pi/2): not exactly 0 in double
    if (it != got.end()) {
      EXPECT_LT(std::abs(it->second), 1e-15f);
    }
  }
  // Own cells: the four centre cells.
  for (auto rc : {std::pair{7, 7}, {7, 8}, {8, 7}, {8, 8}}) {
    EXPECT_EQ(got.at({0, rc}), 1.0f);
    EXPECT_EQ(got.at({1, rc}), 1.0f);
    EXPECT_EQ(got.count({2, rc}), 0u);  // sin 0: skipped
    EXPECT_EQ(got.count({3, rc}), 0u);  // speed 0: skipped
  }
  // Nothing else in channels 1..3: 4 own cos, 2 sin, 2 speed, and the two
  // tiny cos values of agent 1 if they did not round to 0.
  std::size_t extra = 0;
  for (auto& [k, v] : got) extra += k.first > 0;
  EXPECT_EQ(extra, 8u + got.count({1, {8, 12}}) + got.count({1, {8, 13}}));
  // Same as the brute-force reference on every cell.
  std::vector<int> codes;
  std::vector<float> motion;
  split(dense_all(m), std::size_t{n} * n, codes, motion);
  EXPECT_EQ(motion, reference_motion(sc, 0, enc.config()));
}

// Overlapping discs: the observer's values win, then the smallest id.
// 4 x 4 cells over 4 m (boundaries at -2, -1, 0, 1, 2).
TEST(MotionMap, ExtraChannelsOverlapPriority) {
  Scene sc;
  mnav::AgentParams p;
  p.radius = 0.5;
  sc.add_agent(p, {0.5, 0.5}, 0.0, {9, 9});       // 0: cells (1,2) (0,2) (2,2) (1,1) (1,3); cos 1
  sc.add_agent(p, {1.5, 0.5}, kPi, {9, 9});       // 1: cells (1,3) (0,3) (2,3) (1,2); cos -1
  sc.add_agent(p, {0.5, -0.5}, kPi / 3, {9, 9});  // 2: cells (2,2) (1,2) (3,2) (2,1) (2,3); cos 0.5
  MotionMapEncoder enc({MapFrame::Global, 4, 4.0, MapExtra::Motion});
  auto cos_at = [&](AgentId obs, int r, int c) {
    const SparseMap m = encode_one(enc, sc, obs);
    const std::uint32_t want = 16u + static_cast<std::uint32_t>(r * 4 + c);
    for (auto [idx, v] : m.entries)
      if (idx == want) return v;
    return 0.0f;
  };
  const float c2 = static_cast<float>(std::cos(sc.theta()[2]));
  EXPECT_EQ(cos_at(2, 1, 2), c2);     // 0, 1, 2 meet: the observer
  EXPECT_EQ(cos_at(2, 1, 3), 1.0f);   // 0 and 1: smallest id
  EXPECT_EQ(cos_at(2, 2, 2), c2);     // 0 and 2: the observer
  EXPECT_EQ(cos_at(2, 0, 3), -1.0f);  // 1 alone
  EXPECT_EQ(cos_at(1, 1, 2), -1.0f);  // observer 1
  EXPECT_EQ(cos_at(1, 2, 2), 1.0f);   // 0 and 2: smallest id
  EXPECT_EQ(cos_at(1, 2, 3), -1.0f);  // 1 and 2: the observer
  EXPECT_EQ(cos_at(0, 2, 3), -1.0f);  // 1 and 2: smallest id
  EXPECT_EQ(cos_at(0, 2, 2), 1.0f);   // 0 and 2: the observer
}

TEST(MotionMap, ExtraChannelsRegistryAndDenseBatch) {
  mnav::Registries r;
  mnav::maps::register_maps(r);
  EXPECT_EQ(r.maps.create("global-map", {})->channels(), 1u);
  EXPECT_EQ(r.maps.create("local-map", {{"extra", "none"}})->channels(), 1u);
  EXPECT_EQ(r.maps.create("global-map", {{"extra", "motion"}})->channels(), 4u);
  EXPECT_EQ(r.maps.create("local-map", {{"extra", "motion"}, {"preset", "compact"}})->channels(), 4u);
  EXPECT_THROW(r.maps.create("local-map", {{"extra", "velocity"}}), mnav::Error);
  EXPECT_EQ(MotionMapEncoder(MapConfig{}).channels(), 1u);
  // materialize: [N, 4, h, w], each map its dense channels.
  const Scene sc = moving_scene(3, 12, 4.0, 3);
  MotionMapEncoder enc({MapFrame::Local, 20, 10.0, MapExtra::Motion});
  std::vector<AgentId> ids{0, 4, 9};
  std::vector<SparseMap> batch(3);
  enc.encode(sc, ids, batch);
  const std::size_t per = 4 * 400;
  std::vector<float> t(3 * per, 5.0f);
  mnav::maps::materialize(batch, t);
  for (std::size_t k = 0; k < 3; ++k) {
    const auto d = dense_all(batch[k]);
    ASSERT_EQ(d.size(), per);
    for (std::size_t q = 0; q < per; ++q) ASSERT_EQ(t[k * per + q], d[q]);
  }
  std::vector<float> wrong(3 * 400);
  EXPECT_THROW(mnav::maps::materialize(batch, wrong), mnav::Error);
  // Mixing channel counts in one batch is refused.
  MotionMapEncoder enc1({MapFrame::Local, 20, 10.0});
  enc1.encode(sc, std::span<const AgentId>(ids.data(), 1), std::span<SparseMap>(batch.data(), 1));
  EXPECT_THROW(mnav::maps::materialize(batch, t), mnav::Error);
}

}  // namespace
