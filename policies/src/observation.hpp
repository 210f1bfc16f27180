// Private: assembling one policy group's observations, batched, and the
// running normalisation statistics. No libtorch here.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mnav/core/registry.hpp"
#include "mnav/core/roadmap.hpp"
#include "mnav/core/scene.hpp"
#include "mnav/maps/motion_map.hpp"
#include "mnav/sensors/laser2d.hpp"

namespace mnav::policies {

/// What a network sees; stored in the weights' sidecar.
///
/// The laser and the map encoder are registry entries: any
/// sensor whose observation is `frames` x `beams` normalised ranges, oldest
/// frame first (the layout of `laser2d`, which the network, the guard and
/// the recovery read), and any map encoder. The built-in encoders
/// (`global-map`, `local-map`) take their parameters from `map`; another
/// encoder's are `map_params`, and its `cells` and `channels` are what it
/// reports (resolve_plugins() fills them in).
struct ObsSpec {
  sensors::LaserConfig laser;          ///< beams, fov, range, frames
  std::string laser_sensor = "laser2d";
  /// The sensor's parameters besides beams, fov, range and frames (which it
  /// gets when it declares them).
  std::map<std::string, std::string> laser_params;
  bool use_map = false;                ///< deepmnavigate: true
  std::string map_encoder = "local-map";
  maps::MapConfig map;                 ///< cells, extent, extra (frame from map_encoder)
  /// An encoder other than the built-ins: its parameters, and the channels
  /// it reports (its cells are map.cells).
  std::map<std::string, std::string> map_params;
  std::uint32_t plugin_channels = 1;

  /// global-map or local-map: `map` holds its parameters.
  bool builtin_map() const { return map_encoder == "global-map" || map_encoder == "local-map"; }
  /// Global guide (our addition, not in the papers; docs/learning.md
  /// "Guide"): the goal entries describe the shortest path around the
  /// static obstacles (mnav::Roadmap, keeping the largest radius plus
  /// `guide_clearance` from them) instead of the straight line: its length
  /// and the bearing of its first waypoint. Where the goal is in sight the
  /// two agree. Uses only what the paper's global map holds (obstacles and
  /// the goal).
  bool guide = false;
  double guide_clearance = 0.1;        ///< m
  /// With `guide`: passages narrower than this (m, across the robot) are
  /// one-way. A robot whose way ahead is held by an oncoming robot standing
  /// in such a passage is guided round it, as if that robot were an
  /// obstacle (of two facing each other inside one, the lower index keeps
  /// the way). 0: off.
  double guide_lane = 0.0;
  /// With `guide`: look-ahead (m). When the path's first waypoint is nearer
  /// than this, the bearing is that of the point where the path on from it
  /// leaves this distance round the robot (Roadmap::waypoint_ahead), so a
  /// robot beside a corner of its path is guided along the next leg, not
  /// round the corner's node. 0: the first waypoint (as trained).
  double guide_ahead = 0.0;

  int map_channels() const {
    if (!use_map) return 0;
    return static_cast<int>(builtin_map() ? maps::map_channels(map.extra) : plugin_channels);
  }

  std::size_t scan_size() const { return std::size_t{laser.frames} * laser.beams; }
  /// scan, then goal distance (m), goal bearing (rad, relative to heading;
  /// with `guide`, path length and the first waypoint's bearing), forward
  /// speed (m/s), turn rate (rad/s).
  std::size_t vec_size() const { return scan_size() + 4; }
  std::size_t map_size() const {
    return use_map ? static_cast<std::size_t>(map_channels()) * map.cells * map.cells : 0;
  }
};

/// The sensor and the map encoder `spec` names, built through `registries`
/// (nullptr: the built-in laser and maps only). Throws mnav::Error naming
/// `file` and the field (obs.laser.sensor / obs.map.encoder, or `field_prefix`
/// in their place) when an entry is unknown, refuses its parameters, or
/// produces another size than the spec's (frames x beams; map cells and
/// channels).
std::unique_ptr<Sensor> make_laser(const ObsSpec& spec, const Registries* registries, const std::string& file = "",
                                   const std::string& field_prefix = "obs.");
std::unique_ptr<MapEncoder> make_map_encoder(const ObsSpec& spec, const Registries* registries,
                                             const std::string& file = "", const std::string& field_prefix = "obs.");
/// A built-in encoder's registry parameters for spec.map (cells, extent
/// with every digit, extra).
std::map<std::string, std::string> builtin_map_params(const ObsSpec& spec);
/// For an encoder other than the built-ins whose shape is not yet known
/// (a training configuration): builds it and records its cells and
/// channels in `spec`. Checks the laser too. Same errors as above.
void resolve_plugins(ObsSpec& spec, const Registries* registries, const std::string& file = "",
                     const std::string& field_prefix = "obs.");
/// Registries holding only the built-in laser and maps: what a learned
/// policy created outside a registry uses.
const Registries& builtin_sensing_registries();

/// libtorch allocates and frees large buffers on every forward; with glibc's
/// defaults each becomes an mmap/munmap pair and page faults dominate (3x
/// the run time measured here). Raise the thresholds once per process and
/// keep even the largest buffers on the heap (another 1.5x for deepmnavigate
/// training batches, whose activations exceed glibc's 32 MB mmap maximum).
void tune_allocator();

/// Per-agent observation of one scene. One instance per scene (the laser
/// keeps each agent's frame history).
class ObservationBuilder {
 public:
  /// `registries` (nullptr: the built-in laser and maps) must outlive the
  /// builder only for its construction: the sensor and encoder are made here.
  explicit ObservationBuilder(const ObsSpec& spec, const Registries* registries = nullptr);
  const ObsSpec& spec() const { return spec_; }

  void reset(const Scene& scene, std::span<const AgentId> agents);
  /// Brings per-agent state up to date after a live change: a
  /// moved or newly joined agent's frame history starts afresh, and the
  /// guide's roadmap is rebuilt when the group's largest radius grew.
  void on_change(const Scene& scene, std::span<const AgentId> agents, const SceneChange& change);
  /// vec: agents.size() x vec_size() raw (unnormalised) floats; maps: one
  /// sparse map per agent when the spec uses maps. Call once per step.
  /// With a pool, a sensor that is also a ConcurrentSensor scans, and an
  /// encoder that is also a ConcurrentMapEncoder draws, on its threads (the
  /// same floats and maps).
  void build(const Scene& scene, std::span<const AgentId> agents, std::span<float> vec,
             std::vector<SparseMap>* maps, ThreadPool* pool = nullptr);

  /// The distance to the goal the reward's approaching term measures: with
  /// the guide, the length of the shortest path round the static obstacles
  /// (no blockers: the way itself, not a detour round a robot); else the
  /// straight line.
  double goal_distance(const Scene& scene, AgentId i);

 private:
  void mark_narrow(const Scene& scene);
  void find_blockers(const Scene& scene, AgentId i, Vec2 way);

  ObsSpec spec_;
  std::unique_ptr<Sensor> laser_;
  std::unique_ptr<MapEncoder> encoder_;
  std::vector<float> scan_;
  Roadmap roadmap_;  // with spec_.guide
  double guide_radius_ = 0.0;
  Roadmap::Scratch scratch_;
  std::vector<char> narrow_;           // (scene agents) in a one-way passage
  std::vector<Roadmap::Disc> blockers_;
};

/// The reward's approaching distance along the shortest path round the
/// static obstacles when the observation has no guide (a training stage's
/// `approach: path`): the network sees the paper's straight-line goal, and
/// only the reward knows the way round. The path keeps the agents' largest
/// radius plus `clearance` from the obstacles (Roadmap::waypoint's length).
class PathDistance {
 public:
  void reset(const Scene& scene, std::span<const AgentId> agents, double clearance);
  /// Agent i's path length to its goal; the straight line when there are
  /// no obstacles or no path is found (Roadmap::waypoint's fallback).
  double operator()(const Scene& scene, AgentId i);

 private:
  Roadmap route_;
  Roadmap::Scratch scratch_;
  std::vector<std::uint32_t> field_;  // (scene agents) the goal's distance field
};

/// The reward's proximity term (our addition, off in the paper's reward):
/// coef * max(0, 1 - clearance / distance), where clearance is the distance
/// from the robot's surface to the nearest surface seen in `frame`, one laser
/// frame of normalised ranges (range / max_range) measured from the centre.
double proximity_term(std::span<const float> frame, double max_range, double radius, double coef, double distance);

/// Running mean and variance per feature (Chan et al. parallel update), the
/// normalisation of Long et al.; x' = clip((x - mean) / sqrt(var + 1e-8), -5, 5).
struct RunningNorm {
  std::vector<double> mean, var;
  double count = 0.0;

  explicit RunningNorm(std::size_t n = 0) : mean(n, 0.0), var(n, 1.0) {}
  void update(std::span<const float> rows, std::size_t width);
  /// Chan's combination with a batch of `n` rows of these per-column means
  /// and (population) variances: what update() does with its batch.
  void combine(const std::vector<double>& batch_mean, const std::vector<double>& batch_var, double n);
  void apply(std::span<float> rows, std::size_t width) const;
};

}  // namespace mnav::policies
