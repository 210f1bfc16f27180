// A template map-encoder plugin: copy it, rename the encoder, and write your
// own encode(). `template-occupancy` is a robot-centred, heading-up grid of
// `cells` x `cells` cells over `extent` metres: each cell holds the
// fraction of its 2 x 2 sample points that fall inside an obstacle or
// another agent's disc (0.25, 0.5, 0.75 or 1; free cells are not stored),
// and the cell under the agent's own goal holds 2 when the goal is on the
// grid. One channel. It shows the MapEncoder interface, its parameters and
// registration; a learned policy trained with `map: {encoder:
// template-occupancy, params: {...}}` reads it through the registry
// (docs/plugins.md, "Map encoders and sensors").
//
// Brute force for clarity: every sample point against every obstacle and
// agent (a real encoder would bin them).
#include <algorithm>
#include <cmath>
#include <memory>

#include <mnav/core/geometry.hpp>
#include <mnav/plugin/plugin.hpp>

namespace {

class OccupancyMap final : public mnav::MapEncoder {
 public:
  explicit OccupancyMap(const mnav::Params& p)
      : cells_(static_cast<std::uint32_t>(p.get_int("cells"))), extent_(p.get_double("extent")) {}

  std::uint32_t cells() const override { return cells_; }

  void encode(const mnav::Scene& s, std::span<const mnav::AgentId> agents,
              std::span<mnav::SparseMap> out) override {
    const double cell = extent_ / cells_;
    for (std::size_t k = 0; k < agents.size(); ++k) {
      const mnav::AgentId i = agents[k];
      mnav::SparseMap& m = out[k];
      m.cells = cells_;
      m.channels = 1;
      m.entries.clear();
      const mnav::Vec2 c = s.position(i);
      const double th = s.theta()[i], ct = std::cos(th), st = std::sin(th);
      // Grid point (x right = heading, y up = left) to the world.
      auto world = [&](double x, double y) { return mnav::Vec2{c.x + ct * x - st * y, c.y + st * x + ct * y}; };
      // The goal's cell, in the agent frame.
      const mnav::Vec2 g = s.goal(i) - c;
      const double gx = ct * g.x + st * g.y, gy = -st * g.x + ct * g.y;
      const auto gc = static_cast<long>(std::floor((gx + extent_ / 2) / cell));
      const auto gr = static_cast<long>(std::floor((extent_ / 2 - gy) / cell));
      for (std::uint32_t r = 0; r < cells_; ++r)
        for (std::uint32_t col = 0; col < cells_; ++col) {
          int hits = 0;
          for (int sy = 0; sy < 2; ++sy)
            for (int sx = 0; sx < 2; ++sx) {
              const double x = -extent_ / 2 + (col + 0.25 + 0.5 * sx) * cell;
              const double y = extent_ / 2 - (r + 0.25 + 0.5 * sy) * cell;
              hits += occupied(s, i, world(x, y)) ? 1 : 0;
            }
          float v = 0.25f * static_cast<float>(hits);
          if (static_cast<long>(r) == gr && static_cast<long>(col) == gc) v = 2.0f;
          if (v != 0.0f) m.entries.emplace_back(r * cells_ + col, v);
        }
    }
  }

 private:
  static bool occupied(const mnav::Scene& s, mnav::AgentId self, mnav::Vec2 p) {
    for (const auto& poly : s.obstacles())
      if (mnav::point_in_polygon(p, poly)) return true;
    for (mnav::AgentId j = 0; j < s.num_agents(); ++j) {
      if (j == self || s.status(j) == mnav::AgentStatus::Removed) continue;
      const mnav::Vec2 d = p - s.position(j);
      if (mnav::dot(d, d) <= s.radius(j) * s.radius(j)) return true;
    }
    return false;
  }

  std::uint32_t cells_;
  double extent_;
};

void register_template(mnav::Registries& r) {
  r.maps.add({"template-occupancy",
              "template plugin: robot-centred heading-up occupancy (fraction of 2x2 samples in obstacles or other "
              "agents), 2 on the goal's cell",
              {mnav::ParamSpec::integer("cells", 16, 8, 256, "cells per side"),
               mnav::ParamSpec::real("extent", 8.0, 0.5, 1000.0, "m", "side of the mapped square")},
              [](const mnav::Params& p) -> std::unique_ptr<mnav::MapEncoder> {
                return std::make_unique<OccupancyMap>(p);
              }});
}

}  // namespace

MNAV_PLUGIN(register_template)
