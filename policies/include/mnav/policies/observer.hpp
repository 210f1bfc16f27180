// What the learned policies see, for an embedder's own model:
// the laser frames, the goal (or the guide's path), the velocity and the
// map, normalised with a weights file's statistics, built by the same code
// that builds the `local-drl` and `deepmnavigate` inputs.
#pragma once

#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mnav/core/policy.hpp"
#include "mnav/core/registry.hpp"
#include "mnav/core/scene.hpp"
#include "mnav/policies/export.hpp"

namespace mnav::policies {

class MNAV_POLICIES_API Observer {
 public:
  /// The observation of learned plugin `network` ("local-drl" or
  /// "deepmnavigate") run with `params`: the same parameters and defaults as
  /// the plugin's (`weights`: the shipped model by default; `guide`,
  /// `guide_clearance`, `guide_lane`); the others are accepted and ignored.
  /// Throws mnav::Error for an unknown network, a bad parameter or a bad
  /// weights file, as the plugin would.
  /// `registries`: where the sensor and map encoder the weights name are
  /// looked up (nullptr: the built-in laser and maps); it must outlive this.
  Observer(const std::string& network, const std::map<std::string, std::string>& params = {},
           const Registries* registries = nullptr);
  ~Observer();
  Observer(Observer&&) noexcept;
  Observer& operator=(Observer&&) noexcept;

  /// Floats per agent of the vector input: frames x beams scan ranges
  /// (range / max range, oldest frame first), goal distance (m), goal bearing
  /// (rad, from the heading), forward speed (m/s), turn rate (rad/s).
  std::size_t vec_size() const;
  /// The map input per agent: channels x cells x cells (0 without a map).
  std::size_t map_size() const;
  std::uint32_t map_cells() const;
  std::uint32_t map_channels() const;
  /// The map's side (m; 0 without a map) and frame: true for the local map
  /// (centred on the agent, +x its heading), false for the global map
  /// (world frame, centred on the origin). Cell layout: maps/motion_map.hpp.
  double map_extent() const;
  bool map_local() const;
  /// The laser the network was trained with: frames kept, beams per frame,
  /// field of view (rad, centred on the heading) and range (m).
  std::uint32_t laser_frames() const;
  std::uint32_t laser_beams() const;
  double laser_fov() const;
  double laser_range() const;

  /// Starts an episode (clears the frame history) for these agents.
  void reset(const Scene& scene, std::span<const AgentId> agents);
  /// A live change (Simulation tells policies; tell the observer the same).
  void on_change(const Scene& scene, std::span<const AgentId> agents, const SceneChange& change);
  /// One step, once per step like a policy's act(): `raw` gets agents x
  /// vec_size() values as sensed, `input` the same normalised with the
  /// weights' statistics (what the network is given), `maps` (if not null
  /// and the network has a map) agents x map_size() dense values.
  void observe(const Scene& scene, std::span<const AgentId> agents, std::vector<float>& raw,
               std::vector<float>& input, std::vector<float>* maps = nullptr);
  /// The same into caller-owned memory: `raw` agents x vec_size() floats,
  /// `maps` agents x map_size() (or empty to skip the map). Throws
  /// mnav::Error when a span has the wrong size.
  void observe_into(const Scene& scene, std::span<const AgentId> agents, std::span<float> raw,
                    std::span<float> maps = {});
  /// The same without the normalised copy: `raw` and `maps` only.
  void observe(const Scene& scene, std::span<const AgentId> agents, std::vector<float>& raw,
               std::vector<float>* maps = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mnav::policies
