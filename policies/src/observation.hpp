// Private: assembling one policy group's observations, batched, and the
// running normalisation statistics. No libtorch here.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mnav/core/scene.hpp"
#include "mnav/maps/motion_map.hpp"
#include "mnav/sensors/laser2d.hpp"

namespace mnav::policies {

/// What a network sees; stored in the weights' sidecar.
struct ObsSpec {
  sensors::LaserConfig laser;          ///< beams, fov, range, frames
  bool use_map = false;                ///< deepmnavigate: true
  std::string map_encoder = "local-map";
  maps::MapConfig map;                 ///< cells, extent, extra (frame from map_encoder)

  int map_channels() const { return use_map ? static_cast<int>(maps::map_channels(map.extra)) : 0; }

  std::size_t scan_size() const { return std::size_t{laser.frames} * laser.beams; }
  /// scan, then goal distance (m), goal bearing (rad, relative to heading),
  /// forward speed (m/s), turn rate (rad/s).
  std::size_t vec_size() const { return scan_size() + 4; }
  std::size_t map_size() const {
    return use_map ? static_cast<std::size_t>(map_channels()) * map.cells * map.cells : 0;
  }
};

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
  explicit ObservationBuilder(const ObsSpec& spec);
  const ObsSpec& spec() const { return spec_; }

  void reset(const Scene& scene, std::span<const AgentId> agents);
  /// vec: agents.size() x vec_size() raw (unnormalised) floats; maps: one
  /// sparse map per agent when the spec uses maps. Call once per step.
  void build(const Scene& scene, std::span<const AgentId> agents, std::span<float> vec,
             std::vector<SparseMap>* maps);

 private:
  ObsSpec spec_;
  sensors::Laser2D laser_;
  std::optional<maps::MotionMapEncoder> encoder_;
  std::vector<float> scan_;
};

/// Running mean and variance per feature (Chan et al. parallel update), the
/// normalisation of Long et al.; x' = clip((x - mean) / sqrt(var + 1e-8), -5, 5).
struct RunningNorm {
  std::vector<double> mean, var;
  double count = 0.0;

  explicit RunningNorm(std::size_t n = 0) : mean(n, 0.0), var(n, 1.0) {}
  void update(std::span<const float> rows, std::size_t width);
  void apply(std::span<float> rows, std::size_t width) const;
};

}  // namespace mnav::policies
