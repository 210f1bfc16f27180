// The trajectory figure's size is bounded: every segment of a run drawn up
// to kMaxTrajectorySegments, every k-th sample beyond. Counted as the SVG's
// paths over those of the same figure with every agent standing still (no
// segment at all).
#include <gtest/gtest.h>

#include <string>

#include "mnav/core/scene.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/render/render.hpp"

using namespace mnav;

namespace {

std::size_t count(const std::string& s, const std::string& word) {
  std::size_t c = 0;
  for (std::size_t at = s.find(word); at != std::string::npos; at = s.find(word, at + word.size())) ++c;
  return c;
}

// n agents, ns samples; moving: agent i goes along +x at 0.01 m per sample.
Trajectory lines(const Scene& scene, std::size_t n, std::size_t ns, bool moving) {
  Trajectory tr;
  tr.agents = n;
  for (std::size_t k = 0; k < ns; ++k) {
    tr.t.push_back(0.1 * static_cast<double>(k));
    for (std::size_t i = 0; i < n; ++i) {
      tr.x.push_back(static_cast<float>(scene.px()[i] + (moving ? 0.01 * static_cast<double>(k) : 0.0)));
      tr.y.push_back(static_cast<float>(scene.py()[i]));
      tr.theta.push_back(0.0f);
      tr.v.push_back(0.0f);
      tr.w.push_back(0.0f);
      tr.status.push_back(AgentStatus::Active);
    }
  }
  return tr;
}

std::size_t drawn_segments(std::size_t n, std::size_t ns) {
  Scene scene;
  for (std::size_t i = 0; i < n; ++i) scene.add_agent({}, {0.0, 0.5 * static_cast<double>(i)}, 0.0, {30.0, 0.0});
  const auto paths = [&](bool moving) { return count(trajectory_svg(scene, lines(scene, n, ns, moving), "t"), "<path"); };
  return paths(true) - paths(false);
}

}  // namespace

TEST(TrajectoryFigure, EverySegmentUpToTheCap) {
  EXPECT_EQ(drawn_segments(3, 50), 3u * 49u);
}

TEST(TrajectoryFigure, EveryKthSampleBeyondTheCap) {
  // 500 agents x 2 200 segments = 1.1 M > the cap: every 2nd sample, the
  // last one included (2 200 / 2 = 1 100 segments per agent).
  const std::size_t n = 500, ns = 2201;
  ASSERT_GT(n * (ns - 1), kMaxTrajectorySegments);
  const std::size_t got = drawn_segments(n, ns);
  EXPECT_EQ(got, n * 1100u);
  EXPECT_LE(got, kMaxTrajectorySegments);
}
