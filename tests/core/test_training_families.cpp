// The tight-space training families (hallway, junction, doorway, clutter):
// valid and reproducible for 2..30 agents over many seeds, every goal
// reachable by a robot from its start, walled families closed, and seeds
// that really differ in geometry.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <set>
#include <string>
#include <vector>

#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"
#include "mnav/core/scenario.hpp"

using namespace mnav;

namespace {

const std::vector<std::string> kTight{"hallway", "junction", "doorway", "clutter"};

// Free-space grid (5 cm cells) of the scenario's bounding box plus 1 m: a
// cell is free when a robot centred there meets no obstacle.
struct Grid {
  double x0 = 0, y0 = 0, h = 0.05;
  int nx = 0, ny = 0;
  std::vector<char> free;

  explicit Grid(const Scenario& s) {
    double x1 = -1e300, y1 = -1e300;
    x0 = y0 = 1e300;
    auto grow = [&](Vec2 p) {
      x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
    };
    for (const auto& o : s.obstacles)
      for (const auto& v : o) grow(v);
    for (const auto& a : s.agents) grow(a.start), grow(a.goal);
    x0 -= 1.0, y0 -= 1.0, x1 += 1.0, y1 += 1.0;
    nx = static_cast<int>(std::ceil((x1 - x0) / h)) + 1;
    ny = static_cast<int>(std::ceil((y1 - y0) / h)) + 1;
    free.assign(static_cast<std::size_t>(nx) * ny, 1);
    const double r = s.robot.radius;
    for (const auto& o : s.obstacles) {
      double bx0 = 1e300, by0 = 1e300, bx1 = -1e300, by1 = -1e300;
      for (const auto& v : o) bx0 = std::min(bx0, v.x), by0 = std::min(by0, v.y), bx1 = std::max(bx1, v.x), by1 = std::max(by1, v.y);
      const int i0 = std::max(0, static_cast<int>((bx0 - r - x0) / h) - 1);
      const int i1 = std::min(nx - 1, static_cast<int>((bx1 + r - x0) / h) + 1);
      const int j0 = std::max(0, static_cast<int>((by0 - r - y0) / h) - 1);
      const int j1 = std::min(ny - 1, static_cast<int>((by1 + r - y0) / h) + 1);
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i)
          if (free[idx(i, j)] && disc_meets_polygon(centre(i, j), r, o)) free[idx(i, j)] = 0;
    }
  }
  std::size_t idx(int i, int j) const { return static_cast<std::size_t>(j) * nx + i; }
  Vec2 centre(int i, int j) const { return {x0 + h * i, y0 + h * j}; }
  // The free cell nearest to p (p itself is free by validation, the cell
  // centre may not be).
  std::size_t cell(Vec2 p) const {
    const int ci = static_cast<int>(std::lround((p.x - x0) / h)), cj = static_cast<int>(std::lround((p.y - y0) / h));
    std::size_t best = idx(ci, cj);
    double bd = 1e300;
    for (int j = cj - 2; j <= cj + 2; ++j)
      for (int i = ci - 2; i <= ci + 2; ++i)
        if (free[idx(i, j)] && norm(centre(i, j) - p) < bd) bd = norm(centre(i, j) - p), best = idx(i, j);
    return best;
  }
  // Cells reachable from `from` (4-connected); touches_border says whether
  // the flood left the scene.
  std::vector<char> flood(std::size_t from, bool& touches_border) const {
    std::vector<char> seen(free.size(), 0);
    std::deque<std::size_t> q{from};
    seen[from] = 1;
    touches_border = false;
    while (!q.empty()) {
      const std::size_t c = q.front();
      q.pop_front();
      const int i = static_cast<int>(c % nx), j = static_cast<int>(c / nx);
      if (i == 0 || j == 0 || i == nx - 1 || j == ny - 1) {
        touches_border = true;
        continue;
      }
      for (const std::size_t n : {c - 1, c + 1, c - nx, c + nx})
        if (free[n] && !seen[n]) seen[n] = 1, q.push_back(n);
    }
    return seen;
  }
};

// The scene's groups, by displacement (every robot of a formation crosses
// by the same vector): each agent's group index, and one displacement per
// group in order of first appearance.
std::vector<std::size_t> groups_by_displacement(const Scenario& a, std::vector<Vec2>& shifts) {
  shifts.clear();
  std::vector<std::size_t> group(a.agents.size());
  for (std::size_t i = 0; i < a.agents.size(); ++i) {
    const Vec2 d = a.agents[i].goal - a.agents[i].start;
    std::size_t g = 0;
    while (g < shifts.size() && norm(shifts[g] - d) > 1e-9) ++g;
    if (g == shifts.size()) shifts.push_back(d);
    group[i] = g;
  }
  return group;
}

}  // namespace

TEST(TrainingFamilies, ListedAndDistinctFromTheBenchmarks) {
  const auto& train = training_families();
  for (const auto& f : kTight) {
    EXPECT_NE(std::find(train.begin(), train.end(), f), train.end()) << f;
    EXPECT_NO_THROW(paper_agent_counts(f)) << f;
  }
  for (const auto& f : scenario_families()) EXPECT_EQ(std::find(train.begin(), train.end(), f), train.end()) << f;
}

TEST(TrainingFamilies, ValidReproducibleAndReachableFrom2To30Agents) {
  for (const auto& f : kTight) {
    for (int n : {2, 3, 5, 8, 12, 16, 20, 25, 30}) {
      for (std::uint64_t seed = 0; seed < 12; ++seed) {
        SCOPED_TRACE(f + " N=" + std::to_string(n) + " seed " + std::to_string(seed));
        Scenario a;
        ASSERT_NO_THROW(a = generate_scenario(f, n, seed));
        ASSERT_EQ(a.agents.size(), static_cast<std::size_t>(n));
        EXPECT_NO_THROW(validate_scenario(a));
        EXPECT_EQ(to_yaml(a), to_yaml(generate_scenario(f, n, seed)));
        EXPECT_EQ(to_yaml(parse_scenario(to_yaml(a), "gen.yaml")), to_yaml(a));
        EXPECT_GT(a.config.time_limit, 0.0);
        EXPECT_LE(a.config.time_limit, 400.0);
        for (const auto& ag : a.agents) {
          EXPECT_GT(norm(ag.goal - ag.start), a.config.goal_tolerance);
          EXPECT_LE(ag.params.max_speed, a.robot.max_speed);
        }
        for (const auto& o : a.obstacles) EXPECT_GT(std::abs(signed_area(o)), 1e-4);
        // Every goal reachable from its start; walled families are closed.
        const Grid g(a);
        for (const auto& ag : a.agents) {
          bool out = false;
          const auto seen = g.flood(g.cell(ag.start), out);
          EXPECT_TRUE(seen[g.cell(ag.goal)]) << "goal unreachable from " << ag.start.x << "," << ag.start.y;
          if (f != "clutter") {
            EXPECT_FALSE(out) << "walls leave a way out";
          }
        }
      }
    }
  }
}

TEST(TrainingFamilies, SeedsDrawDifferentGeometry) {
  for (const auto& f : kTight) {
    std::set<std::size_t> obstacle_counts;
    std::set<long> extents;
    for (std::uint64_t seed = 0; seed < 20; ++seed) {
      const Scenario s = generate_scenario(f, 10, seed);
      obstacle_counts.insert(s.obstacles.size());
      double x1 = -1e300, x0 = 1e300;
      for (const auto& o : s.obstacles)
        for (const auto& v : o) x0 = std::min(x0, v.x), x1 = std::max(x1, v.x);
      extents.insert(std::lround(10 * (x1 - x0)));
    }
    EXPECT_GE(obstacle_counts.size(), 3u) << f;
    EXPECT_GE(extents.size(), 15u) << f;
  }
}

TEST(TrainingFamilies, BadCountsAreRefused) {
  for (const auto& f : kTight) {
    EXPECT_THROW(generate_scenario(f, 0, 0), Error) << f;
    EXPECT_THROW(generate_scenario(f, 1000, 0), Error) << f;
  }
}

// groups: packed formations crossing. Checked by brute force over every
// pair: starts and goals apart by the lattice spacing less the jitter,
// robots of a group sharing one displacement (the formation kept), 2 to 4
// groups, each robot of a group of two or more with a mate within the
// largest spacing plus the jitter, heading within 0.3 rad of its goal.
TEST(TrainingFamilies, GroupsArePackedFormationsCrossing) {
  const double min_gap = 0.5 - 2.0 * std::sqrt(2.0) * 0.06;  // spacing less the worst jitter
  const double max_neighbour = 0.8 + 2.0 * std::sqrt(2.0) * 0.06;
  std::set<std::size_t> group_counts;
  for (int n : {2, 3, 5, 8, 12, 30, 50, 80}) {
    for (std::uint64_t seed = 0; seed < 16; ++seed) {
      SCOPED_TRACE("N=" + std::to_string(n) + " seed " + std::to_string(seed));
      Scenario a;
      ASSERT_NO_THROW(a = generate_scenario("groups", n, seed));
      ASSERT_EQ(a.agents.size(), static_cast<std::size_t>(n));
      EXPECT_NO_THROW(validate_scenario(a));
      EXPECT_TRUE(a.obstacles.empty());
      EXPECT_GT(a.config.time_limit, 0.0);
      EXPECT_LE(a.config.time_limit, 400.0);
      std::vector<Vec2> shifts;  // one per group
      const std::vector<std::size_t> group = groups_by_displacement(a, shifts);
      for (std::size_t i = 0; i < a.agents.size(); ++i) {
        const Vec2 d = a.agents[i].goal - a.agents[i].start;
        EXPECT_GE(norm(d), 5.0);
        const double heading = std::atan2(d.y, d.x);
        EXPECT_LE(std::abs(wrap_angle(a.agents[i].theta - heading)), 0.3 + 1e-9);
      }
      EXPECT_GE(shifts.size(), 2u);
      EXPECT_LE(shifts.size(), 4u);
      group_counts.insert(shifts.size());
      for (std::size_t i = 0; i < a.agents.size(); ++i) {
        double nearest_mate = 1e300;
        for (std::size_t j = 0; j < a.agents.size(); ++j) {
          if (j == i) continue;
          EXPECT_GE(norm(a.agents[i].start - a.agents[j].start), min_gap);
          EXPECT_GE(norm(a.agents[i].goal - a.agents[j].goal), min_gap);
          if (group[j] == group[i]) nearest_mate = std::min(nearest_mate, norm(a.agents[i].start - a.agents[j].start));
        }
        const auto mates = std::count(group.begin(), group.end(), group[i]);
        if (mates > 1) {
          EXPECT_LE(nearest_mate, max_neighbour);
        }
      }
    }
  }
  EXPECT_EQ(group_counts, (std::set<std::size_t>{2, 3, 4}));
  EXPECT_THROW(generate_scenario("groups", 1, 0), Error);
  EXPECT_THROW(generate_scenario("groups", 81, 0), Error);
  EXPECT_NE(to_yaml(generate_scenario("groups", 30, 1)), to_yaml(generate_scenario("groups", 30, 2)));
}

// groups: robots of different groups keep 0.6 m between them, starts and
// goals alike, also where the groups are too large for the distance drawn
// (3-6 m) and the distance is set by the groups' size instead (some group
// then starts more than 6 m from the centre: checked to happen).
TEST(TrainingFamilies, GroupsKeepTheirDistance) {
  int widened = 0;
  for (int n : {30, 32, 33, 40, 60, 80}) {
    for (std::uint64_t seed = 0; seed < 400; ++seed) {
      const Scenario a = generate_scenario("groups", n, seed);
      std::vector<Vec2> shifts;
      const std::vector<std::size_t> group = groups_by_displacement(a, shifts);
      std::vector<Vec2> sum(shifts.size());
      std::vector<int> count(shifts.size());
      for (std::size_t i = 0; i < a.agents.size(); ++i) {
        sum[group[i]] = sum[group[i]] + a.agents[i].start;
        ++count[group[i]];
        for (std::size_t j = i + 1; j < a.agents.size(); ++j) {
          if (group[i] == group[j]) continue;
          ASSERT_GE(norm(a.agents[i].start - a.agents[j].start), 0.6 - 1e-9) << "N=" << n << " seed " << seed;
          ASSERT_GE(norm(a.agents[i].goal - a.agents[j].goal), 0.6 - 1e-9) << "N=" << n << " seed " << seed;
        }
      }
      for (std::size_t g = 0; g < shifts.size(); ++g)
        if (norm(sum[g] * (1.0 / count[g])) > 6.2) ++widened;  // the centroid is within 0.06 m of the centre
    }
  }
  EXPECT_GT(widened, 0);
}

// bottleneck: read back from the file by brute force. The wall across
// x = 0 is the pieces with |x| < 6; the gaps are what lies between them,
// 0.5-1 m wide, centres in [-3, 3] and 2 m apart, 1 to 3 of them over the
// seeds. Two groups, each with one displacement (the formation kept), on
// opposite sides, crossing to the other side; their robots 0.5 m apart less
// the jitter, starts and goals, and 0.6 m clear of the wall; every goal
// reachable from its start inside the closed hall.
TEST(TrainingFamilies, BottleneckSendsTwoFormationsThroughTheGaps) {
  const double min_gap = 0.5 - 2.0 * std::sqrt(2.0) * 0.06;
  std::set<std::size_t> gap_counts;
  for (int n : {2, 3, 5, 12, 20, 31, 40}) {
    for (std::uint64_t seed = 0; seed < 16; ++seed) {
      SCOPED_TRACE("N=" + std::to_string(n) + " seed " + std::to_string(seed));
      Scenario a;
      ASSERT_NO_THROW(a = generate_scenario("bottleneck", n, seed));
      ASSERT_EQ(a.agents.size(), static_cast<std::size_t>(n));
      EXPECT_NO_THROW(validate_scenario(a));
      EXPECT_EQ(to_yaml(a), to_yaml(generate_scenario("bottleneck", n, seed)));
      EXPECT_LE(a.config.time_limit, 400.0);
      // The wall's pieces, bottom to top.
      std::vector<std::pair<double, double>> pieces;  // (y0, y1)
      double half = 0.0;
      for (const auto& o : a.obstacles) {
        double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
        for (const auto& v : o) x0 = std::min(x0, v.x), x1 = std::max(x1, v.x), y0 = std::min(y0, v.y), y1 = std::max(y1, v.y);
        if (x0 > -5.9 && x1 < 5.9) pieces.emplace_back(y0, y1), half = x1;
      }
      std::sort(pieces.begin(), pieces.end());
      ASSERT_GE(pieces.size(), 2u);
      EXPECT_GE(half, 0.25 - 1e-9);
      EXPECT_LE(half, 1.0 + 1e-9);
      EXPECT_DOUBLE_EQ(pieces.front().first, -4.0);
      EXPECT_DOUBLE_EQ(pieces.back().second, 4.0);
      double last_centre = -1e300;
      for (std::size_t k = 0; k + 1 < pieces.size(); ++k) {
        const double w = pieces[k + 1].first - pieces[k].second, c = 0.5 * (pieces[k + 1].first + pieces[k].second);
        EXPECT_GE(w, 0.5 - 1e-9);
        EXPECT_LE(w, 1.0 + 1e-9);
        EXPECT_GE(c, -3.0 - 1e-9);
        EXPECT_LE(c, 3.0 + 1e-9);
        EXPECT_GE(c - last_centre, 2.0 - 1e-9);
        last_centre = c;
      }
      gap_counts.insert(pieces.size() - 1);
      // Groups by displacement.
      std::vector<Vec2> shifts;
      const std::vector<std::size_t> group = groups_by_displacement(a, shifts);
      ASSERT_EQ(shifts.size(), 2u);
      double side_of[2] = {0.0, 0.0};
      const double r = a.robot.radius;
      for (std::size_t i = 0; i < a.agents.size(); ++i) {
        const auto& ag = a.agents[i];
        const double side = ag.start.x < 0 ? -1.0 : 1.0;
        if (side_of[group[i]] == 0.0) side_of[group[i]] = side;
        EXPECT_EQ(side_of[group[i]], side);  // a group on one side
        EXPECT_LT(side * ag.goal.x, 0.0);
        EXPECT_GE(std::abs(ag.start.x) - r, half + 0.6 - 1e-9);
        EXPECT_GE(std::abs(ag.goal.x) - r, half + 0.6 - 1e-9);
        for (std::size_t j = i + 1; j < a.agents.size(); ++j) {
          EXPECT_GE(norm(ag.start - a.agents[j].start), min_gap);
          EXPECT_GE(norm(ag.goal - a.agents[j].goal), min_gap);
        }
      }
      EXPECT_EQ(side_of[0], -side_of[1]);  // the two on opposite sides
      const Grid g(a);
      for (const auto& ag : a.agents) {
        bool out = false;
        const auto seen = g.flood(g.cell(ag.start), out);
        EXPECT_TRUE(seen[g.cell(ag.goal)]);
        EXPECT_FALSE(out);
      }
    }
  }
  EXPECT_EQ(gap_counts, (std::set<std::size_t>{1, 2, 3}));
  EXPECT_THROW(generate_scenario("bottleneck", 1, 0), Error);
  EXPECT_THROW(generate_scenario("bottleneck", 41, 0), Error);
}
