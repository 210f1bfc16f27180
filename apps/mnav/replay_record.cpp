// mnav run --record-observations: every robot's laser scan and, for the
// learned policies with a map, that map, at every recorded sample.
#include <algorithm>
#include <cmath>
#include <map>

#include "mnav/core/error.hpp"
#include "mnav/sensors/laser2d.hpp"
#include "replay.hpp"
#ifdef MNAV_HAVE_POLICIES
#include "mnav/policies/observer.hpp"
#endif

namespace mnav::app {

struct ObservationRecorder::Impl {
  RecordedObservations out;
  sensors::Laser2D laser;
  std::vector<double> ranges;
  std::vector<std::uint8_t> scan;  // one robot's encoded scan
#ifdef MNAV_HAVE_POLICIES
  // One observer per learned group (type and parameters, as the Simulation
  // groups agents), with its agents.
  struct Group {
    std::unique_ptr<policies::Observer> observer;
    std::vector<AgentId> agents;
    std::vector<float> raw, maps;
  };
  std::vector<Group> groups;
#endif
  explicit Impl(sensors::LaserConfig c) : laser(c), ranges(c.beams) {}
};

namespace {

// Appends robot i's block (i = starts.size() % n) to `data`, or points at
// its previous block when that one is equal.
template <class T>
void append(std::vector<T>& data, const std::vector<T>& block, std::vector<std::uint32_t>& starts,
            std::vector<std::uint32_t>& lens, std::size_t n) {
  const std::size_t at = starts.size();
  if (at >= n) {
    const std::uint32_t s = starts[at - n], l = lens[at - n];
    if (l == block.size() && std::equal(block.begin(), block.end(), data.begin() + s)) {
      starts.push_back(s);
      lens.push_back(l);
      return;
    }
  }
  starts.push_back(static_cast<std::uint32_t>(data.size()));
  lens.push_back(static_cast<std::uint32_t>(block.size()));
  data.insert(data.end(), block.begin(), block.end());
}

sensors::LaserConfig laser_for(const Scenario& sc, const RunOptions& opt) {
  sensors::LaserConfig c;  // the default: 512 beams, 180 deg, 4 m
  c.frames = 1;
#ifdef MNAV_HAVE_POLICIES
  PolicySpec top = sc.policy;
  if (opt.policy && *opt.policy != top.type) top = PolicySpec{*opt.policy, {}};
  if (top.type == "local-drl" || top.type == "deepmnavigate") {
    for (const auto& [k, v] : opt.params) top.params[k] = v;
    const policies::Observer o(top.type, top.params);
    c.beams = o.laser_beams(), c.fov = o.laser_fov(), c.range = o.laser_range();
  }
#else
  (void)sc, (void)opt;
#endif
  return c;
}

}  // namespace

ObservationRecorder::ObservationRecorder(const Scenario& sc, const RunOptions& opt, const Scene& scene)
    : impl_(std::make_unique<Impl>(laser_for(sc, opt))) {
  auto& o = impl_->out;
  o.beams = impl_->laser.config().beams;
  o.fov = impl_->laser.config().fov;
  o.range = impl_->laser.config().range;
#ifdef MNAV_HAVE_POLICIES
  // The policy of each agent after --policy / --param (Simulation's rule).
  PolicySpec top = sc.policy;
  if (opt.policy && *opt.policy != top.type) top = PolicySpec{*opt.policy, {}};
  for (const auto& [k, v] : opt.params) top.params[k] = v;
  std::map<std::pair<std::string, std::map<std::string, std::string>>, std::size_t> index;
  for (std::size_t i = 0; i < sc.agents.size(); ++i) {
    const PolicySpec& spec = sc.agents[i].policy && !opt.policy ? *sc.agents[i].policy : top;
    if (spec.type != "deepmnavigate" && spec.type != "local-drl") continue;
    const auto key = std::make_pair(spec.type, spec.params);
    auto it = index.find(key);
    if (it == index.end()) {
      Impl::Group g;
      g.observer = std::make_unique<policies::Observer>(spec.type, spec.params);
      it = index.emplace(key, impl_->groups.size()).first;
      impl_->groups.push_back(std::move(g));
    }
    impl_->groups[it->second].agents.push_back(static_cast<AgentId>(i));
  }
  for (auto& g : impl_->groups) {
    g.observer->reset(scene, g.agents);
    const std::uint32_t cells = g.observer->map_cells();
    if (cells == 0) continue;
    // One map layout per page: the first learned map's.
    if (o.map_cells == 0) {
      o.map_cells = cells;
      o.map_extent = g.observer->map_extent();
      o.map_local = g.observer->map_local();
    }
  }
#else
  (void)scene;
#endif
}

ObservationRecorder::~ObservationRecorder() = default;

const RecordedObservations& ObservationRecorder::data() const { return impl_->out; }

void ObservationRecorder::record(const Scene& scene) {
  auto& o = impl_->out;
  const std::size_t n = scene.num_agents();
  // Laser: one scan per robot with the recorded laser (the learned
  // policies' laser is this same sensor with this configuration).
  for (std::size_t i = 0; i < n; ++i) {
    if (scene.present(static_cast<AgentId>(i))) impl_->laser.scan(scene, static_cast<AgentId>(i), impl_->ranges);
    else std::fill(impl_->ranges.begin(), impl_->ranges.end(), o.range);
    auto& e = impl_->scan;
    e.clear();
    std::uint32_t b = 0;
    while (b < o.beams) {
      std::uint32_t miss = 0, hit = 0;
      while (b + miss < o.beams && miss < 255 && !(impl_->ranges[b + miss] < o.range)) ++miss;
      const std::uint32_t h0 = b + miss;
      while (h0 + hit < o.beams && hit < 255 && impl_->ranges[h0 + hit] < o.range) ++hit;
      e.push_back(static_cast<std::uint8_t>(miss));
      e.push_back(static_cast<std::uint8_t>(hit));
      for (std::uint32_t k = 0; k < hit; ++k)
        e.push_back(static_cast<std::uint8_t>(
            std::clamp(std::lround(impl_->ranges[h0 + k] / o.range * 254.0), 0L, 254L)));
      b = h0 + hit;
    }
    append(o.laser, e, o.laser_start, o.laser_len, n);
  }
  // Maps: each learned robot's, as its observer builds it.
  std::vector<std::vector<std::uint32_t>> per_agent(n);
#ifdef MNAV_HAVE_POLICIES
  for (auto& g : impl_->groups) {
    const std::uint32_t cells = g.observer->map_cells();
    g.observer->observe(scene, g.agents, g.raw, cells ? &g.maps : nullptr);  // keeps its frame history
    if (cells == 0 || cells != o.map_cells || g.observer->map_extent() != o.map_extent ||
        g.observer->map_local() != o.map_local)
      continue;
    const std::size_t plane = std::size_t{cells} * cells, size = g.observer->map_size();
    for (std::size_t a = 0; a < g.agents.size(); ++a) {
      const float* m = g.maps.data() + a * size;
      auto& e = per_agent[g.agents[a]];
      for (std::size_t c = 0; c < plane; ++c) {
        const int code = static_cast<int>(m[c]);
        if (code >= 1 && code <= 4) e.push_back(static_cast<std::uint32_t>(c * 8 + static_cast<std::size_t>(code)));
      }
    }
  }
#endif
  for (std::size_t i = 0; i < n; ++i) append(o.map, per_agent[i], o.map_start, o.map_len, n);
  if (o.laser.size() > 0xffffffffu - 1024u || o.map.size() > 0xffffffffu - 1024u)
    throw Error("", "--record-observations", "the recording is too large for the replay page");
}

}  // namespace mnav::app
