#include "observation.hpp"

#include "mnav/core/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "mnav/maps/maps.hpp"
#include "mnav/sensors/sensors.hpp"

#include <malloc.h>

namespace mnav::policies {

void tune_allocator() {
  static const bool done = [] {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's maximum on 64-bit
    mallopt(M_MMAP_MAX, 0);               // and above it: the heap too (training batches exceed 32 MB)
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    mallopt(M_TOP_PAD, 64 << 20);
    return true;
  }();
  (void)done;
}

namespace {
std::string exact(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

template <class T>
bool declares(const RegistryEntry<T>& e, const char* name) {
  return std::any_of(e.params.begin(), e.params.end(), [&](const ParamSpec& p) { return p.name == name; });
}
}  // namespace

// Where entry `name` is looked up: the given registries when they have it;
// else the built-ins (the learned policies link them, so registries holding
// only the policies still run them); else the given ones, for the error.
template <class T>
static const Registries& lookup(const Registries* given, Registry<T> Registries::*kind, const std::string& name) {
  const Registries& b = builtin_sensing_registries();
  if (given && ((*given).*kind).contains(name)) return *given;
  if ((b.*kind).contains(name)) return b;
  return given ? *given : b;
}

const Registries& builtin_sensing_registries() {
  static const Registries* reg = [] {
    auto* r = new Registries;  // never destroyed: policies may outlive static destruction order
    sensors::register_sensors(*r);
    maps::register_maps(*r);
    return r;
  }();
  return *reg;
}

std::map<std::string, std::string> builtin_map_params(const ObsSpec& s) {
  return {{"cells", std::to_string(s.map.cells)},
          {"extent", exact(s.map.extent)},
          {"extra", s.map.extra == maps::MapExtra::Motion ? "motion" : "none"}};
}

std::unique_ptr<Sensor> make_laser(const ObsSpec& s, const Registries* registries, const std::string& file,
                                   const std::string& prefix) {
  const Registries& r = lookup(registries, &Registries::sensors, s.laser_sensor);
  const std::string field = prefix + "laser.sensor";
  try {
    const auto& e = r.sensors.at(s.laser_sensor, field);
    std::map<std::string, std::string> given = s.laser_params;
    if (declares(e, "beams")) given["beams"] = std::to_string(s.laser.beams);
    if (declares(e, "fov")) given["fov"] = exact(s.laser.fov);
    if (declares(e, "range")) given["range"] = exact(s.laser.range);
    if (declares(e, "frames")) given["frames"] = std::to_string(s.laser.frames);
    auto sensor = r.sensors.create(s.laser_sensor, given, prefix + "laser");
    if (sensor->size() != s.scan_size())
      throw Error(file, field,
                  "sensor '" + s.laser_sensor + "' gives " + std::to_string(sensor->size()) +
                      " floats per agent; the network reads frames x beams = " + std::to_string(s.scan_size()));
    return sensor;
  } catch (const Error& e) {
    throw e.in_file(file);
  }
}

std::unique_ptr<MapEncoder> make_map_encoder(const ObsSpec& s, const Registries* registries, const std::string& file,
                                             const std::string& prefix) {
  const Registries& r = lookup(registries, &Registries::maps, s.map_encoder);
  const std::string field = prefix + "map.encoder";
  try {
    const std::map<std::string, std::string> given = s.builtin_map() ? builtin_map_params(s) : s.map_params;
    r.maps.at(s.map_encoder, field);
    auto enc = r.maps.create(s.map_encoder, given, prefix + "map");
    if (enc->cells() != s.map.cells || static_cast<int>(enc->channels()) != s.map_channels())
      throw Error(file, field,
                  "map encoder '" + s.map_encoder + "' gives " + std::to_string(enc->channels()) + " x " +
                      std::to_string(enc->cells()) + " x " + std::to_string(enc->cells()) +
                      " maps; the network reads " + std::to_string(s.map_channels()) + " x " +
                      std::to_string(s.map.cells) + " x " + std::to_string(s.map.cells));
    return enc;
  } catch (const Error& e) {
    throw e.in_file(file);
  }
}

void resolve_plugins(ObsSpec& s, const Registries* registries, const std::string& file, const std::string& prefix) {
  make_laser(s, registries, file, prefix);
  if (!s.use_map) return;
  if (!s.builtin_map()) {
    const Registries& r = lookup(registries, &Registries::maps, s.map_encoder);
    const std::string field = prefix + "map.encoder";
    try {
      r.maps.at(s.map_encoder, field);
      auto enc = r.maps.create(s.map_encoder, s.map_params, prefix + "map");
      // The network's shape bounds (weights sidecars: map_cells in [8, 1024]).
      if (enc->cells() < 8 || enc->cells() > 1024)
        throw Error(file, field, "map encoder '" + s.map_encoder + "' gives " + std::to_string(enc->cells()) +
                                     " cells per side; the map branch takes 8 to 1024");
      if (enc->channels() < 1 || enc->channels() > 16)
        throw Error(file, field, "map encoder '" + s.map_encoder + "' gives " + std::to_string(enc->channels()) +
                                     " channels; the map branch takes 1 to 16");
      s.map.cells = enc->cells();
      s.plugin_channels = enc->channels();
    } catch (const Error& e) {
      throw e.in_file(file);
    }
    return;
  }
  make_map_encoder(s, registries, file, prefix);
}

ObservationBuilder::ObservationBuilder(const ObsSpec& spec, const Registries* registries)
    : spec_(spec), laser_(make_laser(spec, registries)) {
  if (spec_.use_map) encoder_ = make_map_encoder(spec_, registries);
}

void ObservationBuilder::reset(const Scene& scene, std::span<const AgentId> agents) {
  laser_->reset(scene, agents);
  if (encoder_) encoder_->reset(scene);
  if (spec_.guide) {
    guide_radius_ = 0.0;
    for (AgentId i : agents) guide_radius_ = std::max(guide_radius_, scene.radius(i));
    roadmap_.build(scene.obstacles(), guide_radius_ + spec_.guide_clearance);
  }
}

void ObservationBuilder::on_change(const Scene& scene, std::span<const AgentId> agents, const SceneChange& c) {
  if (c.kind == SceneChange::Kind::Joined || c.kind == SceneChange::Kind::Moved) laser_->forget(c.agent);
  if (spec_.guide && (c.kind == SceneChange::Kind::Joined || c.kind == SceneChange::Kind::Params)) {
    double r = 0.0;
    for (AgentId i : agents) r = std::max(r, scene.radius(i));
    if (r > guide_radius_) {
      guide_radius_ = r;
      roadmap_.build(scene.obstacles(), guide_radius_ + spec_.guide_clearance);
    }
  }
}

namespace {
constexpr std::size_t kRowGrain = 64;  // agents per range of the rows
}  // namespace

void ObservationBuilder::build(const Scene& scene, std::span<const AgentId> agents, std::span<float> vec,
                               std::vector<SparseMap>* maps, ThreadPool* pool) {
  const std::size_t n = agents.size(), ss = spec_.scan_size(), vs = spec_.vec_size();
  scan_.resize(n * ss);
  auto* concurrent = pool && pool->size() > 1 ? dynamic_cast<ConcurrentSensor*>(laser_.get()) : nullptr;
  if (concurrent) {
    concurrent->observe(scene, agents, scan_, *pool);
  } else {
    laser_->observe(scene, agents, scan_);
  }
  const bool guided = spec_.guide && !roadmap_.empty();
  if (guided && spec_.guide_lane > 0.0) mark_narrow(scene);
  // Row by row; without the guide, whose look-ahead uses this builder's
  // scratch, the rows are filled on the pool's threads (each row from its
  // own agent: the same floats however the rows are split).
  const auto rows = [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const AgentId i = agents[k];
      float* row = vec.data() + k * vs;
      std::copy_n(scan_.data() + k * ss, ss, row);
      const Vec2 p = scene.position(i);
      Vec2 d = scene.goal(i) - p;
      double dist = norm(d);
      if (guided) {
        // field_for caches one field per distinct goal (goals may change).
        const std::uint32_t f = roadmap_.field_for(scene.goal(i));
        const double r = scene.radius(i), ahead = spec_.guide_ahead;
        d = roadmap_.waypoint_ahead(f, {}, p, r, ahead, scratch_, nullptr, &dist) - p;
        if (spec_.guide_lane > 0.0 && norm(d) > 0.0) {
          find_blockers(scene, i, d / norm(d));
          if (!blockers_.empty()) d = roadmap_.waypoint_ahead(f, blockers_, p, r, ahead, scratch_, nullptr, &dist) - p;
        }
      }
      row[ss + 0] = static_cast<float>(dist);
      row[ss + 1] = static_cast<float>(wrap_angle(std::atan2(d.y, d.x) - scene.theta()[i]));
      row[ss + 2] = static_cast<float>(scene.v()[i]);
      row[ss + 3] = static_cast<float>(scene.w()[i]);
    }
  };
  if (!guided && pool && pool->size() > 1 && n > kRowGrain) pool->parallel_for(n, kRowGrain, rows);
  else rows(0, n);
  if (encoder_ && maps) {
    maps->resize(n);
    auto* maps_on_pool = pool && pool->size() > 1 ? dynamic_cast<ConcurrentMapEncoder*>(encoder_.get()) : nullptr;
    if (maps_on_pool) {
      maps_on_pool->encode(scene, agents, *maps, *pool);
    } else {
      encoder_->encode(scene, agents, *maps);
    }
  }
}

double ObservationBuilder::goal_distance(const Scene& scene, AgentId i) {
  double dist = norm(scene.goal(i) - scene.position(i));
  if (spec_.guide && !roadmap_.empty())
    roadmap_.waypoint(roadmap_.field_for(scene.goal(i)), scene.position(i), scene.radius(i), scratch_, nullptr,
                      &dist);
  return dist;
}

void PathDistance::reset(const Scene& scene, std::span<const AgentId> agents, double clearance) {
  route_ = Roadmap();
  field_.assign(scene.num_agents(), 0);
  if (scene.obstacles().empty()) return;
  double r = 0.0;
  for (AgentId i : agents) r = std::max(r, scene.radius(i));
  route_.build(scene.obstacles(), r + clearance);
  for (AgentId i : agents) field_[i] = route_.field_for(scene.goal(i));
}

double PathDistance::operator()(const Scene& scene, AgentId i) {
  double dist = norm(scene.goal(i) - scene.position(i));
  if (!route_.empty()) route_.waypoint(field_[i], scene.position(i), scene.radius(i), scratch_, nullptr, &dist);
  return dist;
}

namespace {
constexpr double kLookahead = 4.0;       // m: oncoming robots farther away do not count
constexpr double kFacing = 0.5;          // cos 60 degrees
constexpr double kBlockerMargin = 0.02;  // m, added to a blocker's radius
}  // namespace

void ObservationBuilder::mark_narrow(const Scene& scene) {
  narrow_.assign(scene.num_agents(), 0);
  const double lane = spec_.guide_lane;
  for (AgentId j = 0; j < scene.num_agents(); ++j) {
    if (scene.status(j) != AgentStatus::Active) continue;
    const double th = scene.theta()[j];
    const Vec2 side{-std::sin(th), std::cos(th)}, p = scene.position(j);
    narrow_[j] = roadmap_.ray_distance(p, side, lane) + roadmap_.ray_distance(p, Vec2{} - side, lane) < lane;
  }
}

void ObservationBuilder::find_blockers(const Scene& scene, AgentId i, Vec2 way) {
  blockers_.clear();
  const Vec2 pi = scene.position(i);
  const Vec2 hi{std::cos(scene.theta()[i]), std::sin(scene.theta()[i])};
  for (AgentId j = 0; j < scene.num_agents(); ++j) {
    if (j == i || !narrow_[j]) continue;
    const Vec2 pj = scene.position(j), ij = pj - pi;
    const double dij = norm(ij);
    if (dij > kLookahead || dij == 0.0) continue;
    const Vec2 hj{std::cos(scene.theta()[j]), std::sin(scene.theta()[j])};
    // Oncoming (j faces i) and ahead (on i's way), within 60 degrees each.
    if (dot(hj, Vec2{} - ij) <= kFacing * dij || dot(way, ij) <= kFacing * dij) continue;
    // Both inside, facing each other: the lower index keeps the way.
    if (narrow_[i] && dot(hi, ij) > kFacing * dij && i < j) continue;
    blockers_.push_back({pj, scene.radius(j) + kBlockerMargin});
  }
}

double proximity_term(std::span<const float> frame, double max_range, double radius, double coef, double distance) {
  if (coef == 0.0 || frame.empty()) return 0.0;
  const double clear = *std::min_element(frame.begin(), frame.end()) * max_range - radius;
  return coef * std::max(0.0, 1.0 - clear / distance);
}

void RunningNorm::update(std::span<const float> rows, std::size_t width) {
  const std::size_t n = rows.size() / width;
  if (n == 0) return;
  // Batch moments in double, then Chan's combination with the running ones.
  std::vector<double> bm(width, 0.0), bv(width, 0.0);
  for (std::size_t r = 0; r < n; ++r)
    for (std::size_t c = 0; c < width; ++c) bm[c] += rows[r * width + c];
  for (auto& m : bm) m /= static_cast<double>(n);
  for (std::size_t r = 0; r < n; ++r)
    for (std::size_t c = 0; c < width; ++c) {
      const double d = rows[r * width + c] - bm[c];
      bv[c] += d * d;
    }
  for (auto& v : bv) v /= static_cast<double>(n);
  combine(bm, bv, static_cast<double>(n));
}

void RunningNorm::combine(const std::vector<double>& bm, const std::vector<double>& bv, double nb) {
  const double na = count, tot = na + nb;
  for (std::size_t c = 0; c < mean.size(); ++c) {
    const double delta = bm[c] - mean[c];
    const double m2 = var[c] * na + bv[c] * nb + delta * delta * na * nb / tot;
    mean[c] += delta * nb / tot;
    var[c] = m2 / tot;
  }
  count = tot;
}

void RunningNorm::apply(std::span<float> rows, std::size_t width) const {
  const std::size_t n = rows.size() / width;
  std::vector<float> m(width), s(width);
  for (std::size_t c = 0; c < width; ++c) {
    m[c] = static_cast<float>(mean[c]);
    s[c] = static_cast<float>(1.0 / std::sqrt(var[c] + 1e-8));
  }
  for (std::size_t r = 0; r < n; ++r)
    for (std::size_t c = 0; c < width; ++c) {
      float& x = rows[r * width + c];
      x = std::clamp((x - m[c]) * s[c], -5.0f, 5.0f);
    }
}

}  // namespace mnav::policies
