// global-map / local-map encoders (docs/sensing.md, "Motion-information maps").
#include "mnav/maps/motion_map.hpp"

#include "mnav/core/parallel.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"
#include "raster.hpp"

namespace mnav::maps {

namespace {

constexpr std::uint32_t kMaxCells = 4096;
constexpr std::uint64_t kOwn = 1, kOther = 2, kGoal = 3, kObstacle = 4;

std::int64_t cell_of(double v, double cell) {
  return static_cast<std::int64_t>(std::clamp(std::floor(v / cell), -2.0e9, 2.0e9));
}
std::uint64_t key_of(std::int64_t ix, std::int64_t iy) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(ix)) << 32) | static_cast<std::uint32_t>(iy);
}

// Orders (index << 3 | code) by index and keeps, per index, the smallest
// code (the first in eq. (map)'s order), then writes the entries. A counting
// pass over the occupied rows then a small sort within each row: O(entries +
// rows spanned), never h x w.
void finish(std::vector<std::uint64_t>& v, std::uint32_t cells, SparseMap& out, std::vector<std::uint32_t>& start,
            std::vector<std::uint64_t>& tmp) {
  out.cells = cells;
  out.channels = 1;
  out.entries.clear();
  if (v.empty()) return;
  const std::uint64_t n = cells;
  std::uint64_t rmin = ~std::uint64_t{0}, rmax = 0;
  for (std::uint64_t e : v) {
    const std::uint64_t r = (e >> 3) / n;
    rmin = std::min(rmin, r);
    rmax = std::max(rmax, r);
  }
  start.assign(rmax - rmin + 2, 0);
  for (std::uint64_t e : v) ++start[(e >> 3) / n - rmin + 1];
  for (std::size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
  tmp.resize(v.size());
  {
    std::vector<std::uint32_t> pos(start.begin(), start.end() - 1);
    for (std::uint64_t e : v) tmp[pos[(e >> 3) / n - rmin]++] = e;
  }
  for (std::size_t r = 0; r + 1 < start.size(); ++r) {
    const auto b = tmp.begin() + start[r], e = tmp.begin() + start[r + 1];
    std::sort(b, e);
    std::uint64_t last = ~std::uint64_t{0};
    for (auto it = b; it != e; ++it) {
      const std::uint64_t idx = *it >> 3;
      if (idx == last) continue;
      last = idx;
      out.entries.emplace_back(static_cast<std::uint32_t>(idx), static_cast<float>(*it & 7));
    }
  }
}

// Channels 1..3 of agent j in a map whose frame is rotated by `rel` (0 for
// the global map, theta_i for agent i's local map): cos and sin of
// theta_j - rel, and v_j / v_max_j clamped to [0, 1] (docs/sensing.md,
// "Extra channels").
std::array<float, 3> motion_values(const Scene& scene, AgentId j, double rel) {
  const double d = scene.theta()[j] - rel;
  const double sp = std::clamp(scene.v()[j] / scene.params(j).max_speed, 0.0, 1.0);
  return {static_cast<float>(std::cos(d)), static_cast<float>(std::sin(d)), static_cast<float>(sp)};
}

}  // namespace

MapConfig map_preset(MapFrame frame, const std::string& preset) {
  const bool global = frame == MapFrame::Global;
  if (preset == "paper") return {frame, 250, global ? 500.0 : 250.0};
  if (preset == "compact") return {frame, 64, global ? 32.0 : 16.0};
  throw Error("", "preset", "unknown map preset '" + preset + "' (available: paper, compact)");
}

MotionMapEncoder::MotionMapEncoder(MapConfig config) : cfg_(config) {
  if (cfg_.cells < 1 || cfg_.cells > kMaxCells)
    throw Error("", "cells", "must be in [1, " + std::to_string(kMaxCells) + "], got " + std::to_string(cfg_.cells));
  if (!(cfg_.extent > 0.0) || !std::isfinite(cfg_.extent))
    throw Error("", "extent", "must be a finite number > 0 (metres)");
  grid_ = std::make_unique<detail::Grid>(cfg_.cells, cfg_.extent);
}

namespace {
MapConfig config_from(MapFrame frame, const Params& p) {
  MapConfig c = map_preset(frame, p.get_string("preset"));
  if (p.get_int("cells") != 0) c.cells = static_cast<std::uint32_t>(p.get_int("cells"));
  if (p.get_double("extent") != 0.0) c.extent = p.get_double("extent");
  const std::string& extra = p.get_string("extra");
  if (extra == "motion") c.extra = MapExtra::Motion;
  else if (extra == "none") c.extra = MapExtra::None;
  else throw Error("", "extra", "unknown extra channels '" + extra + "' (available: none, motion)");
  return c;
}
}  // namespace

MotionMapEncoder::MotionMapEncoder(MapFrame frame, const Params& p) : MotionMapEncoder(config_from(frame, p)) {}

MotionMapEncoder::~MotionMapEncoder() = default;

std::vector<ParamSpec> MotionMapEncoder::params() {
  return {
      ParamSpec::text("preset", "paper", {"paper", "compact"},
                      "paper: global 500 m / local 250 m, 250 cells; compact: global 32 m / local 16 m, 64 cells"),
      ParamSpec::integer("cells", 0, 0, kMaxCells, "cells per side, h = w (0: the preset's)"),
      ParamSpec::real("extent", 0.0, 0.0, 1.0e7, "m", "side of the mapped square, H = W (0: the preset's)"),
      ParamSpec::text("extra", "none", {"none", "motion"},
                      "extra channels: none (1 channel, eq. map); motion (4 channels: codes, then on every agent "
                      "disc cell that agent's heading cos, heading sin in the map frame and speed v / v_max)"),
  };
}

void MotionMapEncoder::prepare(const Scene& scene) {
  const std::uint64_t h = scene.obstacle_hash();
  if (prepared_ && h == obstacle_hash_) return;
  prepared_ = true;
  obstacle_hash_ = h;
  tris_.clear();
  tri_box_.clear();
  for (const auto& poly : scene.obstacles())
    for (const auto& t : triangulate_polygon(poly)) {
      tris_.push_back({t[0].x, t[0].y, t[1].x, t[1].y, t[2].x, t[2].y});
      tri_box_.push_back({std::min({t[0].x, t[1].x, t[2].x}), std::min({t[0].y, t[1].y, t[2].y}),
                          std::max({t[0].x, t[1].x, t[2].x}), std::max({t[0].y, t[1].y, t[2].y})});
    }
  static_cells_.clear();
  if (cfg_.frame == MapFrame::Global) {
    // Obstacles never move: their global cells are computed once per scene.
    const detail::Grid& g = *grid_;
    for (const auto& t : tris_) detail::raster_triangle(g, t.data(), static_cells_);
    std::sort(static_cells_.begin(), static_cells_.end());
    static_cells_.erase(std::unique(static_cells_.begin(), static_cells_.end()), static_cells_.end());
  }
}

void MotionMapEncoder::reset(const Scene& scene) { prepare(scene); }

void MotionMapEncoder::encode(const Scene& scene, std::span<const AgentId> agents, std::span<SparseMap> out) {
  encode_on(scene, agents, out, nullptr);
}

void MotionMapEncoder::encode(const Scene& scene, std::span<const AgentId> agents, std::span<SparseMap> out,
                              ThreadPool& pool) {
  encode_on(scene, agents, out, &pool);
}

void MotionMapEncoder::encode_on(const Scene& scene, std::span<const AgentId> agents, std::span<SparseMap> out,
                                 ThreadPool* pool) {
  if (out.size() != agents.size()) throw Error("", "out", "needs one SparseMap per agent");
  for (AgentId i : agents)
    if (i >= scene.num_agents()) throw Error("", "agent", "index " + std::to_string(i) + " out of range");
  prepare(scene);
  const std::size_t n = scene.num_agents();
  if (cfg_.frame == MapFrame::Global) {
    // Every agent's disc once per batch; the shared layer holds them all as
    // "other agent" (2) merged with the static obstacles (4). Agent i's own
    // cells then become 1 and its goal cells 3 where nothing smaller is set.
    const detail::Grid& g = *grid_;
    agent_cells_.clear();
    agent_off_.assign(n + 1, 0);
    for (AgentId j = 0; j < n; ++j) {
      if (scene.present(j)) detail::raster_disc(g, scene.px()[j], scene.py()[j], scene.radius(j), agent_cells_);
      agent_off_[j + 1] = agent_cells_.size();
    }
    base_.clear();
    base_.reserve(agent_cells_.size() + static_cells_.size());
    for (std::uint32_t c : agent_cells_) base_.push_back(std::uint64_t{c} << 3 | kOther);
    for (std::uint32_t c : static_cells_) base_.push_back(std::uint64_t{c} << 3 | kObstacle);
    std::sort(base_.begin(), base_.end());
    base_.erase(std::unique(base_.begin(), base_.end(),
                            [](std::uint64_t a, std::uint64_t b) { return (a >> 3) == (b >> 3); }),
                base_.end());
    if (cfg_.extra == MapExtra::Motion) {
      // Owner of every agent cell: the smallest id (agent i's own cells are
      // given to i per map); values in the world frame, shared by all maps.
      owner_base_.clear();
      for (AgentId j = 0; j < n; ++j)
        for (std::size_t k = agent_off_[j]; k < agent_off_[j + 1]; ++k)
          owner_base_.push_back(std::uint64_t{agent_cells_[k]} << 32 | j);
      std::sort(owner_base_.begin(), owner_base_.end());
      owner_base_.erase(std::unique(owner_base_.begin(), owner_base_.end(),
                                    [](std::uint64_t a, std::uint64_t b) { return (a >> 32) == (b >> 32); }),
                        owner_base_.end());
      motion_vals_.resize(n);
      for (AgentId j = 0; j < n; ++j) motion_vals_[j] = motion_values(scene, j, 0.0);
    }
  } else {
    // Bin agent centres: a disc that meets agent i's (rotated) map square has
    // its centre within E/sqrt(2) + r of agent i, i.e. in the 3 x 3 block of
    // cells of this size around agent i's cell.
    double rmax = 0.0;
    for (AgentId j = 0; j < n; ++j) rmax = std::max(rmax, scene.radius(j));
    bin_cell_ = cfg_.extent * 0.7071067811865476 * (1.0 + 1e-9) + rmax;
    agent_bins_.clear();
    for (AgentId j = 0; j < n; ++j)
      if (scene.present(j))  // a removed agent is not drawn
        agent_bins_.push_back({key_of(cell_of(scene.px()[j], bin_cell_), cell_of(scene.py()[j], bin_cell_)), j});
    std::sort(agent_bins_.begin(), agent_bins_.end());
  }
  // Each map reads the shared state above and writes only its own entry of
  // `out` and its thread's scratch, so the maps may be drawn on any threads
  // in any order.
  const bool global = cfg_.frame == MapFrame::Global;
  const auto draw = [&](std::size_t b, std::size_t e, Scratch& w) {
    if (!global && cfg_.extra == MapExtra::Motion && w.vals.size() < n) w.vals.resize(n);
    for (std::size_t k = b; k < e; ++k) {
      if (global) encode_global(scene, agents[k], out[k], w);
      else encode_local(scene, agents[k], out[k], w);
    }
  };
  constexpr std::size_t kGrain = 16;  // maps per range handed to a thread
  if (!pool || pool->size() <= 1 || agents.size() <= kGrain) return draw(0, agents.size(), scratch_);
  pool->parallel_for(agents.size(), kGrain, [&](std::size_t b, std::size_t e) {
    // One per thread, kept between calls (a map writes the values it reads
    // first), so a range does not clear an array of every agent.
    thread_local Scratch w;
    draw(b, e, w);
  });
}

void MotionMapEncoder::encode_global(const Scene& scene, AgentId i, SparseMap& out, Scratch& w) const {
  const detail::Grid& g = *grid_;
  // Overrides: own disc (1) and goal disc (3), merged with the shared layer
  // keeping the smaller code per cell.
  w.codes.clear();
  for (std::size_t k = agent_off_[i]; k < agent_off_[i + 1]; ++k) w.codes.push_back(std::uint64_t{agent_cells_[k]} << 3 | kOwn);
  w.cells.clear();
  detail::raster_disc(g, scene.goal_x()[i], scene.goal_y()[i], scene.radius(i), w.cells);
  for (std::uint32_t c : w.cells) w.codes.push_back(std::uint64_t{c} << 3 | kGoal);
  std::sort(w.codes.begin(), w.codes.end());
  out.cells = cfg_.cells;
  out.channels = 1;
  out.entries.clear();
  out.entries.reserve(base_.size() + w.codes.size());
  std::size_t a = 0, b = 0;
  auto emit = [&](std::uint64_t e) {
    const auto idx = static_cast<std::uint32_t>(e >> 3);
    if (!out.entries.empty() && out.entries.back().first == idx) return;  // a smaller code came first
    out.entries.emplace_back(idx, static_cast<float>(e & 7));
  };
  while (a < base_.size() || b < w.codes.size()) {
    if (b == w.codes.size() || (a < base_.size() && base_[a] < w.codes[b])) emit(base_[a++]);
    else emit(w.codes[b++]);
  }
  if (cfg_.extra != MapExtra::Motion) return;
  // Agent i's own cells (ascending, a subset of the base's cells) go to i.
  w.owners.clear();
  w.owners.reserve(owner_base_.size());
  std::size_t own = agent_off_[i];
  const std::size_t own_end = agent_off_[i + 1];
  for (std::uint64_t e : owner_base_) {
    const std::uint64_t cell = e >> 32;
    while (own < own_end && agent_cells_[own] < cell) ++own;
    w.owners.push_back(own < own_end && agent_cells_[own] == cell ? (cell << 32 | i) : e);
  }
  append_motion(out, w, motion_vals_);
}

void MotionMapEncoder::append_motion(SparseMap& out, const Scratch& w,
                                     const std::vector<std::array<float, 3>>& vals) const {
  out.channels = map_channels(cfg_.extra);
  const std::uint64_t plane = std::uint64_t{cfg_.cells} * cfg_.cells;
  for (std::uint64_t ch = 1; ch <= 3; ++ch)
    for (std::uint64_t e : w.owners) {
      const float v = vals[static_cast<std::uint32_t>(e)][ch - 1];
      if (v == 0.0f) continue;  // the implicit zero; entries are never 0
      out.entries.emplace_back(static_cast<std::uint32_t>(ch * plane + (e >> 32)), v);
    }
}

void MotionMapEncoder::encode_local(const Scene& scene, AgentId i, SparseMap& out, Scratch& w) const {
  const detail::Grid& g = *grid_;
  const double px = scene.px()[i], py = scene.py()[i], h = scene.theta()[i];
  const double c = std::cos(h), s = std::sin(h);
  // World -> agent frame: x' = R(-h) (q - p).
  auto to_local = [&](double qx, double qy, double& lx, double& ly) {
    const double dx = qx - px, dy = qy - py;
    lx = c * dx + s * dy;
    ly = -s * dx + c * dy;
  };
  w.codes.clear();
  auto push = [&](std::uint64_t code) {
    for (std::uint32_t cell : w.cells) w.codes.push_back(std::uint64_t{cell} << 3 | code);
    w.cells.clear();
  };
  w.cells.clear();
  const bool motion = cfg_.extra == MapExtra::Motion;
  w.owners.clear();

  // Agents near enough to meet the map square.
  const std::int64_t bx = cell_of(px, bin_cell_), by = cell_of(py, bin_cell_);
  for (std::int64_t ix = bx - 1; ix <= bx + 1; ++ix)
    for (std::int64_t iy = by - 1; iy <= by + 1; ++iy) {
      const std::uint64_t key = key_of(ix, iy);
      auto it = std::lower_bound(agent_bins_.begin(), agent_bins_.end(), std::make_pair(key, std::uint32_t{0}));
      for (; it != agent_bins_.end() && it->first == key; ++it) {
        const AgentId j = it->second;
        double lx, ly;
        if (j == i) {
          lx = 0.0;
          ly = 0.0;
        } else {
          to_local(scene.px()[j], scene.py()[j], lx, ly);
        }
        detail::raster_disc(g, lx, ly, scene.radius(j), w.cells);
        if (motion) {
          // Rank 0 for the observer, j + 1 for the others: the smallest wins.
          const std::uint64_t rank = j == i ? 0 : std::uint64_t{j} + 1;
          for (std::uint32_t cell : w.cells) w.owners.push_back(std::uint64_t{cell} << 33 | rank);
          w.vals[j] = motion_values(scene, j, h);
        }
        push(j == i ? kOwn : kOther);
      }
    }
  // Goal disc, radius R of agent i.
  {
    double lx, ly;
    to_local(scene.goal_x()[i], scene.goal_y()[i], lx, ly);
    detail::raster_disc(g, lx, ly, scene.radius(i), w.cells);
    push(kGoal);
  }
  // Obstacles: triangles whose world box meets the map square's world box,
  // transformed into the agent frame, cells tested near each triangle only.
  const double reach = cfg_.extent * 0.7071067811865476 * (1.0 + 1e-9);
  for (std::size_t t = 0; t < tris_.size(); ++t) {
    const auto& box = tri_box_[t];
    if (box[0] > px + reach || box[2] < px - reach || box[1] > py + reach || box[3] < py - reach) continue;
    double v[6];
    for (int k = 0; k < 3; ++k) to_local(tris_[t][2 * k], tris_[t][2 * k + 1], v[2 * k], v[2 * k + 1]);
    detail::raster_triangle(g, v, w.cells);
  }
  push(kObstacle);
  finish(w.codes, cfg_.cells, out, w.row_start, w.sort_tmp);
  if (!motion) return;
  std::sort(w.owners.begin(), w.owners.end());
  w.owners.erase(std::unique(w.owners.begin(), w.owners.end(),
                            [](std::uint64_t a, std::uint64_t b) { return (a >> 33) == (b >> 33); }),
                w.owners.end());
  for (std::uint64_t& e : w.owners) {
    const std::uint64_t rank = e & ((std::uint64_t{1} << 33) - 1);
    e = (e >> 33) << 32 | (rank == 0 ? i : rank - 1);
  }
  append_motion(out, w, w.vals);
}

}  // namespace mnav::maps
