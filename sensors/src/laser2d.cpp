// laser2d: object-major exact ray casting (docs/sensing.md, "Laser").
//
// For each agent we gather the candidate discs and edges from two uniform
// grids, compute the angular interval each candidate subtends seen from the
// agent's centre, and intersect only the beams inside that interval, keeping
// the minimum per beam. Work per agent follows the number of nearby objects
// times the beams they cover, not beams x all objects.
#include "mnav/sensors/laser2d.hpp"

#include "mnav/core/parallel.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "mnav/core/error.hpp"
#include "mnav/core/rng.hpp"

namespace mnav::sensors {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Edges whose bounding box spans more grid cells than this are tested by
// every agent instead of being binned (keeps absurd coordinates cheap).
constexpr std::int64_t kMaxBinnedCells = 64;

std::int64_t cell_of(double v, double cell) {
  const double f = std::floor(v / cell);
  // Coordinates are bounded by the scenario limits; clamp anyway.
  return static_cast<std::int64_t>(std::clamp(f, -2.0e9, 2.0e9));
}

std::uint64_t key_of(std::int64_t ix, std::int64_t iy) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(ix)) << 32) |
         static_cast<std::uint32_t>(iy);
}

// Calls f(k) for every beam whose angle may lie in [lo, hi] (relative to the
// heading, lo <= hi, both within (-2 pi, 2 pi]); one beam of padding on each
// side absorbs rounding in the interval, the exact test decides.
template <class F>
void for_beams(double lo, double hi, std::uint32_t beams, double fov, F&& f) {
  if (beams == 1) {
    f(0u);
    return;
  }
  const double half = 0.5 * fov, step = fov / (beams - 1);
  const auto last = static_cast<std::int64_t>(beams) - 1;
  std::int64_t done_hi = -1;  // beams already visited (shifted copies may overlap)
  for (double shift : {-2.0 * kPi, 0.0, 2.0 * kPi}) {
    const double a = lo + shift, b = hi + shift;
    if (b < -half - step || a > half + step) continue;
    auto k0 = static_cast<std::int64_t>(std::floor((a + half) / step)) - 1;
    auto k1 = static_cast<std::int64_t>(std::ceil((b + half) / step)) + 1;
    k0 = std::max<std::int64_t>({k0, 0, done_hi + 1});
    k1 = std::min(k1, last);
    for (std::int64_t k = k0; k <= k1; ++k) f(static_cast<std::uint32_t>(k));
    done_hi = std::max(done_hi, k1);
  }
}

}  // namespace

Laser2D::Laser2D(LaserConfig config) : cfg_(config) {
  if (cfg_.beams < 1) throw Error("", "beams", "must be >= 1");
  if (!(cfg_.fov > 0.0 && cfg_.fov <= 2.0 * kPi)) throw Error("", "fov", "must be in (0, 2 pi]");
  if (!(cfg_.range > 0.0 && std::isfinite(cfg_.range))) throw Error("", "range", "must be > 0");
  if (cfg_.frames < 1) throw Error("", "frames", "must be >= 1");
  if (!(cfg_.noise >= 0.0 && std::isfinite(cfg_.noise))) throw Error("", "noise", "must be >= 0");
  rel_cos_.resize(cfg_.beams);
  rel_sin_.resize(cfg_.beams);
  for (std::uint32_t k = 0; k < cfg_.beams; ++k) {
    rel_cos_[k] = std::cos(beam_angle(k));
    rel_sin_[k] = std::sin(beam_angle(k));
  }
  edge_cell_ = cfg_.range;
}

namespace {
LaserConfig config_from(const Params& p) {
  LaserConfig c;
  c.beams = static_cast<std::uint32_t>(p.get_int("beams"));
  c.fov = p.get_double("fov");
  c.range = p.get_double("range");
  c.frames = static_cast<std::uint32_t>(p.get_int("frames"));
  c.noise = p.get_double("noise");
  c.seed = static_cast<std::uint64_t>(p.get_int("seed"));
  return c;
}
}  // namespace

Laser2D::Laser2D(const Params& p) : Laser2D(config_from(p)) {}

Laser2D::~Laser2D() = default;

std::vector<ParamSpec> Laser2D::params() {
  return {
      ParamSpec::integer("beams", 512, 1, 65536, "number of beams"),
      ParamSpec::real("fov", kPi, 1e-6, 2.0 * kPi, "rad", "field of view, centred on the heading"),
      ParamSpec::real("range", 4.0, 1e-6, 1e6, "m", "maximum range (reported when nothing is hit)"),
      ParamSpec::integer("frames", 3, 1, 64, "scans stacked in the observation, oldest first"),
      ParamSpec::real("noise", 0.0, 0.0, 1e3, "m", "std-dev of Gaussian range noise (0 = exact)"),
      ParamSpec::integer("seed", 0, 0, std::numeric_limits<std::int64_t>::max(), "seed of the noise stream"),
  };
}

double Laser2D::beam_angle(std::uint32_t k) const {
  if (cfg_.beams == 1) return 0.0;
  return -0.5 * cfg_.fov + static_cast<double>(k) * cfg_.fov / static_cast<double>(cfg_.beams - 1);
}

void Laser2D::prepare(const Scene& scene) {
  const std::uint64_t h = scene.obstacle_hash();
  if (prepared_ && h == obstacle_hash_) return;
  obstacle_hash_ = h;
  prepared_ = true;
  edges_.clear();
  edge_bins_.clear();
  wide_.clear();
  for (const auto& poly : scene.obstacles())
    for (std::size_t v = 0; v < poly.size(); ++v) {
      const Vec2 a = poly[v], b = poly[(v + 1) % poly.size()];
      edges_.push_back({a.x, a.y, b.x, b.y});
    }
  for (std::uint32_t e = 0; e < edges_.size(); ++e) {
    const Edge& g = edges_[e];
    const std::int64_t x0 = cell_of(std::min(g.ax, g.bx), edge_cell_), x1 = cell_of(std::max(g.ax, g.bx), edge_cell_);
    const std::int64_t y0 = cell_of(std::min(g.ay, g.by), edge_cell_), y1 = cell_of(std::max(g.ay, g.by), edge_cell_);
    if ((x1 - x0 + 1) * (y1 - y0 + 1) > kMaxBinnedCells) {
      wide_.push_back(e);
      continue;
    }
    for (std::int64_t ix = x0; ix <= x1; ++ix)
      for (std::int64_t iy = y0; iy <= y1; ++iy) edge_bins_.emplace_back(key_of(ix, iy), e);
  }
  std::sort(edge_bins_.begin(), edge_bins_.end());
}

void Laser2D::fit(Scratch& w) const {
  w.dir_x.resize(cfg_.beams);
  w.dir_y.resize(cfg_.beams);
  w.ranges.resize(cfg_.beams);
  if (w.edge_stamp.size() != edges_.size()) {
    w.edge_stamp.assign(edges_.size(), 0);
    w.stamp = 0;
  }
}

void Laser2D::bin_agents(const Scene& scene) {
  double rmax = 0.0;
  for (AgentId j = 0; j < scene.num_agents(); ++j) rmax = std::max(rmax, scene.radius(j));
  // A disc within reach (centre distance <= range + r) has its centre in the
  // 3 x 3 block of cells around the scanning agent's cell.
  agent_cell_ = cfg_.range + rmax;
  agent_bins_.clear();
  for (AgentId j = 0; j < scene.num_agents(); ++j)
    if (scene.present(j))  // a removed agent is not there to be seen
      agent_bins_.push_back({key_of(cell_of(scene.px()[j], agent_cell_), cell_of(scene.py()[j], agent_cell_)), j});
  std::sort(agent_bins_.begin(), agent_bins_.end());
}

void Laser2D::cast(const Scene& scene, AgentId i, std::span<double> ranges, Scratch& w) const {
  const std::uint32_t nb = cfg_.beams;
  const double range = cfg_.range, fov = cfg_.fov;
  const double ox = scene.px()[i], oy = scene.py()[i], h = scene.theta()[i];
  const double ch = std::cos(h), sh = std::sin(h);
  for (std::uint32_t k = 0; k < nb; ++k) {
    w.dir_x[k] = ch * rel_cos_[k] - sh * rel_sin_[k];
    w.dir_y[k] = sh * rel_cos_[k] + ch * rel_sin_[k];
    ranges[k] = range;
  }
  auto all_zero = [&] { std::fill(ranges.begin(), ranges.end(), 0.0); };

  // ---- other agents' discs ---------------------------------------------------
  const std::int64_t ax = cell_of(ox, agent_cell_), ay = cell_of(oy, agent_cell_);
  for (std::int64_t ix = ax - 1; ix <= ax + 1; ++ix)
    for (std::int64_t iy = ay - 1; iy <= ay + 1; ++iy) {
      const std::uint64_t key = key_of(ix, iy);
      auto it = std::lower_bound(agent_bins_.begin(), agent_bins_.end(), std::make_pair(key, std::uint32_t{0}));
      for (; it != agent_bins_.end() && it->first == key; ++it) {
        const AgentId j = it->second;
        if (j == i) continue;
        const double dx = scene.px()[j] - ox, dy = scene.py()[j] - oy, r = scene.radius(j);
        const double d2 = dx * dx + dy * dy;
        const double c = d2 - r * r;
        if (c <= 0.0) return all_zero();  // the centre is inside this disc
        if (d2 > (range + r) * (range + r)) continue;
        const double d = std::sqrt(d2);
        const double phi = std::atan2(dy, dx) - h;
        const double alpha = std::asin(std::min(1.0, r / d));
        for_beams(phi - alpha, phi + alpha, nb, fov, [&](std::uint32_t k) {
          // |o + t u - p|^2 = r^2  ->  t^2 - 2 b t + c = 0, b = u.(p - o).
          const double b = dx * w.dir_x[k] + dy * w.dir_y[k];
          if (b <= 0.0) return;
          const double disc = b * b - c;
          if (disc < 0.0) return;
          // Smaller root without cancellation.
          const double t = c / (b + std::sqrt(disc));
          if (t < ranges[k]) ranges[k] = t;
        });
      }
    }

  // ---- obstacle edges ----------------------------------------------------------
  if (edges_.empty()) return;
  if (++w.stamp == 0) {
    std::fill(w.edge_stamp.begin(), w.edge_stamp.end(), 0);
    w.stamp = 1;
  }
  auto visit_edge = [&](std::uint32_t e) -> bool {  // false: the centre lies on this edge
    if (w.edge_stamp[e] == w.stamp) return true;
    w.edge_stamp[e] = w.stamp;
    const Edge& g = edges_[e];
    const Vec2 o{ox, oy}, a{g.ax, g.ay}, b{g.bx, g.by};
    const double dist2 = dist2_point_segment(o, a, b);
    if (dist2 > range * range) return true;
    if (dist2 == 0.0) return false;
    const double wx = g.ax - ox, wy = g.ay - oy, ex = g.bx - g.ax, ey = g.by - g.ay;
    const double pa = std::atan2(wy, wx) - h;
    const double delta = wrap_angle(std::atan2(g.by - oy, g.bx - ox) - std::atan2(wy, wx));
    const double lo = delta < 0.0 ? pa + delta : pa, hi = delta < 0.0 ? pa : pa + delta;
    // Numerically on the line through the edge: take the full circle.
    const bool full = std::fabs(delta) > kPi - 1e-9;
    auto hit = [&](std::uint32_t k) {
      const double ux = w.dir_x[k], uy = w.dir_y[k];
      const double denom = ux * ey - uy * ex;  // cross(u, e)
      const double cwu = wx * uy - wy * ux;    // cross(w, u)
      double t;
      if (denom == 0.0) {
        if (cwu != 0.0) return;  // parallel, not on the ray's line
        // Collinear: the nearer endpoint ahead (the centre is not on the edge).
        const double ta = wx * ux + wy * uy, tb = (g.bx - ox) * ux + (g.by - oy) * uy;
        if (ta < 0.0 && tb < 0.0) return;
        t = std::min(ta < 0.0 ? tb : ta, tb < 0.0 ? ta : tb);
      } else {
        // o + t u = a + s e  ->  t = cross(w, e) / cross(u, e), s = cross(w, u) / cross(u, e).
        t = (wx * ey - wy * ex) / denom;
        const double s = cwu / denom;
        if (t < 0.0 || s < 0.0 || s > 1.0) return;
      }
      if (t < ranges[k]) ranges[k] = t;
    };
    if (full) {
      for (std::uint32_t k = 0; k < nb; ++k) hit(k);
    } else {
      for_beams(lo, hi, nb, fov, hit);
    }
    return true;
  };
  const std::int64_t x0 = cell_of(ox - range, edge_cell_), x1 = cell_of(ox + range, edge_cell_);
  const std::int64_t y0 = cell_of(oy - range, edge_cell_), y1 = cell_of(oy + range, edge_cell_);
  for (std::int64_t ix = x0; ix <= x1; ++ix)
    for (std::int64_t iy = y0; iy <= y1; ++iy) {
      const std::uint64_t key = key_of(ix, iy);
      auto it = std::lower_bound(edge_bins_.begin(), edge_bins_.end(), std::make_pair(key, std::uint32_t{0}));
      for (; it != edge_bins_.end() && it->first == key; ++it)
        if (!visit_edge(it->second)) return all_zero();
    }
  for (std::uint32_t e : wide_)
    if (!visit_edge(e)) return all_zero();
}

void Laser2D::add_noise(AgentId i, std::uint64_t scan_index, std::span<double> ranges) const {
  if (cfg_.noise <= 0.0) return;
  std::uint64_t s = (static_cast<std::uint64_t>(i) << 40) ^ scan_index;
  Rng rng(cfg_.seed, splitmix64(s));
  for (double& r : ranges) r = std::clamp(r + cfg_.noise * rng.normal(), 0.0, cfg_.range);
}

void Laser2D::scan(const Scene& scene, AgentId i, std::span<double> ranges, std::uint64_t scan_index) {
  if (i >= scene.num_agents()) throw Error("", "agent", "index " + std::to_string(i) + " out of range");
  if (ranges.size() != cfg_.beams) throw Error("", "ranges", "needs one entry per beam");
  prepare(scene);
  bin_agents(scene);
  fit(scratch_);
  cast(scene, i, ranges, scratch_);
  add_noise(i, scan_index, ranges);
}

void Laser2D::reset(const Scene& scene, std::span<const AgentId>) {
  prepare(scene);
  history_.assign(scene.num_agents() * size(), 0.0f);
  head_.assign(scene.num_agents(), 0);
  count_.assign(scene.num_agents(), 0);
}

void Laser2D::forget(AgentId i) {
  if (i < count_.size()) count_[i] = 0;
}

void Laser2D::observe(const Scene& scene, std::span<const AgentId> agents, std::span<float> out) {
  observe_on(scene, agents, out, nullptr);
}

void Laser2D::observe(const Scene& scene, std::span<const AgentId> agents, std::span<float> out, ThreadPool& pool) {
  observe_on(scene, agents, out, &pool);
}

void Laser2D::observe_on(const Scene& scene, std::span<const AgentId> agents, std::span<float> out,
                         ThreadPool* pool) {
  if (out.size() != agents.size() * size()) throw Error("", "out", "needs agents x size() floats");
  for (const AgentId i : agents)
    if (i >= scene.num_agents()) throw Error("", "agent", "index " + std::to_string(i) + " out of range");
  prepare(scene);
  if (head_.size() < scene.num_agents()) {
    history_.resize(scene.num_agents() * size(), 0.0f);
    head_.resize(scene.num_agents(), 0);
    count_.resize(scene.num_agents(), 0);
  }
  bin_agents(scene);
  const std::uint32_t nb = cfg_.beams, nf = cfg_.frames;
  // One agent's scan, its history and its rows of `out`: all its own, so
  // the agents may be done on any threads in any order.
  const auto one = [&](std::size_t n, Scratch& w) {
    const AgentId i = agents[n];
    cast(scene, i, w.ranges, w);
    add_noise(i, count_[i], w.ranges);
    float* hist = history_.data() + std::size_t{i} * size();
    const std::uint32_t slot = count_[i] == 0 ? 0 : (head_[i] + 1) % nf;
    float* row = hist + std::size_t{slot} * nb;
    for (std::uint32_t k = 0; k < nb; ++k) row[k] = static_cast<float>(w.ranges[k] / cfg_.range);
    if (count_[i] == 0)
      for (std::uint32_t f = 1; f < nf; ++f) std::memcpy(hist + std::size_t{f} * nb, row, nb * sizeof(float));
    head_[i] = slot;
    ++count_[i];
    // Oldest first: the frame after the newest in ring order.
    float* dst = out.data() + n * size();
    for (std::uint32_t f = 0; f < nf; ++f) {
      const std::uint32_t src = (slot + 1 + f) % nf;
      std::memcpy(dst + std::size_t{f} * nb, hist + std::size_t{src} * nb, nb * sizeof(float));
    }
  };
  constexpr std::size_t kGrain = 16;  // agents per range handed to a thread
  const auto serial = [&] {
    fit(scratch_);
    for (std::size_t n = 0; n < agents.size(); ++n) one(n, scratch_);
  };
  if (!pool || pool->size() <= 1 || agents.size() <= kGrain) return serial();
  // An agent listed twice takes two scans, one after the other, as on one
  // thread: such a call stays there.
  std::vector<unsigned char> seen(scene.num_agents(), 0);
  for (const AgentId i : agents) {
    if (seen[i]) return serial();
    seen[i] = 1;
  }
  pool->parallel_for(agents.size(), kGrain, [&](std::size_t b, std::size_t e) {
    // One per thread, kept between calls: its contents never decide a scan
    // (the edge stamps only count up), so any laser may reuse it.
    thread_local Scratch w;
    fit(w);
    for (std::size_t n = b; n < e; ++n) one(n, w);
  });
}

}  // namespace mnav::sensors
