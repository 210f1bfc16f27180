// The motion-information map of DeepMNavigate (Section IV-A, eq. (map)).
//
// For agent i each cell holds 1 where agent i's own disc meets the cell,
// 2 another agent's disc, 3 agent i's goal disc (radius R_i), 4 an obstacle,
// 0 free; where several apply the smallest code wins (1 beats 2 beats 3
// beats 4). "Meets" means the closed object intersects the closed square
// cell, so an object touching a cell boundary marks both cells.
//
// Cell layout, with E = extent and n = cells (h = w = n): row r (top row
// first) covers y in [E/2 - (r+1)*E/n, E/2 - r*E/n], column c covers x in
// [-E/2 + c*E/n, -E/2 + (c+1)*E/n]; boundaries are computed as
// -E/2 + (c*E)/n and E/2 - (r*E)/n in double, so neighbours share them
// exactly. Entry index = row * n + col.
//
// Global map: world frame, centred on the world origin (north up).
// Local map: agent i's frame, centred on its centre; +x is its heading
// (drawn to the right), +y its left (drawn up).
//
// Extra channels (MapExtra::Motion, parameter `extra = motion`): channels
// 1, 2, 3 hold, on every cell covered by an agent's disc (the cells with code
// 1 or 2 in channel 0), that agent's heading cosine, heading sine (map frame:
// theta_j in the global map, theta_j - theta_i in the local map) and forward
// speed v_j / v_max_j clamped to [0, 1]. A cell met by several discs takes
// the observer's values, else the smallest id's. Values that round to 0.0f
// are not stored (SparseMap entries are never 0). Entry index =
// (channel * n + row) * n + col. See docs/sensing.md, "Extra channels".
#pragma once

#include <array>
#include <memory>
#include <cstdint>
#include <string>
#include <vector>

#include "mnav/core/params.hpp"
#include "mnav/core/policy.hpp"
#include "mnav/maps/export.hpp"

namespace mnav::maps {

namespace detail {
struct Grid;
}

enum class MapFrame : std::uint8_t { Global, Local };

/// Channels beyond eq. (map): None (1 channel) or Motion (4 channels:
/// codes, heading cos, heading sin, speed / v_max).
enum class MapExtra : std::uint8_t { None, Motion };

struct MapConfig {
  MapFrame frame = MapFrame::Global;
  std::uint32_t cells = 250;  ///< h = w, in [1, 4096]
  double extent = 500.0;      ///< m, H = W, > 0
  MapExtra extra = MapExtra::None;
};

/// Number of channels of a map with these extras: 1 (None) or 4 (Motion).
constexpr std::uint32_t map_channels(MapExtra e) { return e == MapExtra::Motion ? 4u : 1u; }

/// Presets: "paper" (global 500 m, local 250 m, both 250 cells) and
/// "compact" (global 64 cells over 32 m, local 64 cells over 16 m).
/// Throws mnav::Error (field "preset") for another name.
MNAV_MAPS_API MapConfig map_preset(MapFrame frame, const std::string& preset);

/// `global-map` / `local-map`. Thread-compatible (one instance per thread);
/// its ConcurrentMapEncoder::encode spreads one call's maps over a pool.
///
/// Storage is sparse: static obstacle cells of the global map are computed
/// once per scene; each step rasterises every agent's disc once (a few
/// cells); local maps transform the obstacles' triangles into the agent
/// frame and test only cells near each triangle. Work follows the number of
/// occupied cells, never h x w.
class MNAV_MAPS_API MotionMapEncoder final : public MapEncoder, public ConcurrentMapEncoder {
 public:
  explicit MotionMapEncoder(MapConfig config);
  /// From registry parameters: preset, cells (0 = preset's), extent (0 =
  /// preset's), extra (none | motion).
  MotionMapEncoder(MapFrame frame, const Params& p);
  ~MotionMapEncoder() override;

  static std::vector<ParamSpec> params();

  const MapConfig& config() const { return cfg_; }
  std::uint32_t cells() const override { return cfg_.cells; }
  std::uint32_t channels() const override { return map_channels(cfg_.extra); }
  void reset(const Scene& scene) override;
  void encode(const Scene& scene, std::span<const AgentId> agents, std::span<SparseMap> out) override;
  /// The same maps, the agents' maps drawn on the pool's threads.
  void encode(const Scene& scene, std::span<const AgentId> agents, std::span<SparseMap> out,
              ThreadPool& pool) override;

 private:
  // What drawing one map writes besides the map: one per thread.
  struct Scratch {
    std::vector<std::uint64_t> codes;        // (cell << 3 | code) of the map being drawn
    std::vector<std::uint32_t> cells;        // cells of one disc or triangle
    std::vector<std::uint32_t> row_start;
    std::vector<std::uint64_t> sort_tmp;
    std::vector<std::uint64_t> owners;       // (cell << 32 | agent), ascending by cell, one per cell
    std::vector<std::array<float, 3>> vals;  // local maps with motion: (nagent) values in this map's frame
  };
  void prepare(const Scene& scene);
  void encode_on(const Scene& scene, std::span<const AgentId> agents, std::span<SparseMap> out, ThreadPool* pool);
  void encode_global(const Scene& scene, AgentId i, SparseMap& out, Scratch& w) const;
  void encode_local(const Scene& scene, AgentId i, SparseMap& out, Scratch& w) const;
  // Appends channels 1..3 from w.owners and the owners' values in `vals`.
  void append_motion(SparseMap& out, const Scratch& w, const std::vector<std::array<float, 3>>& vals) const;

  MapConfig cfg_;
  std::unique_ptr<detail::Grid> grid_;  // tabulated cell boundaries
  std::uint64_t obstacle_hash_ = 0;
  bool prepared_ = false;
  std::vector<std::array<double, 6>> tris_;       // (ntri) x0 y0 x1 y1 x2 y2, world, CCW
  std::vector<std::array<double, 4>> tri_box_;    // (ntri) xmin ymin xmax ymax
  std::vector<std::uint32_t> static_cells_;       // global map: obstacle cells, ascending

  // Per encode() batch.
  std::vector<std::uint64_t> base_;                 // global: (index << 3 | code), ascending, unique
  std::vector<std::uint32_t> agent_cells_;          // global: cells of every agent's disc
  std::vector<std::size_t> agent_off_;              // (nagent + 1) offsets into agent_cells_
  std::vector<std::pair<std::uint64_t, std::uint32_t>> agent_bins_;  // local: sorted (key, agent)
  double bin_cell_ = 1.0;
  Scratch scratch_;  // the calling thread's
  // Extra channels (MapExtra::Motion).
  std::vector<std::uint64_t> owner_base_;  // global: (cell << 32 | smallest agent id), ascending, unique cells
  std::vector<std::array<float, 3>> motion_vals_;  // global: (nagent) cos, sin, speed in the world frame
};

}  // namespace mnav::maps
