// A planar laser range finder (the local observation o_z of Long et al. 2018
// and DeepMNavigate, Section III): `beams` rays from the agent's centre over
// a field of view centred on its heading, hitting other agents' discs and
// obstacle edges exactly.
//
// Beam k (0 <= k < beams) points at angle
//     a_k = -fov/2 + k * fov / (beams - 1)       (a_0 = 0 when beams == 1)
// relative to the heading, counter-clockwise positive: beam 0 is the
// rightmost, beam beams-1 the leftmost, and with an odd count the middle
// beam points straight ahead.
//
// The range of a beam is the smallest t in [0, range] with centre + t * u_k
// inside another agent's closed disc or on an obstacle edge, or `range` when
// there is none (a centre already inside a disc reads 0).
//
// Observation (size() = frames * beams floats per agent): the last `frames`
// scans, oldest first (row f = scan t - (frames-1) + f, the newest is the last
// row), each value range / max_range in [0, 1]. After reset(), an agent's
// first scan fills all of its frames.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "mnav/core/params.hpp"
#include "mnav/core/policy.hpp"
#include "mnav/sensors/export.hpp"

namespace mnav::sensors {

struct LaserConfig {
  std::uint32_t beams = 512;                  ///< >= 1
  double fov = 3.14159265358979323846;        ///< rad, in (0, 2 pi], centred on the heading
  double range = 4.0;                         ///< m, > 0: maximum range
  std::uint32_t frames = 3;                   ///< >= 1: scans stacked in the observation
  double noise = 0.0;                         ///< m, >= 0: std-dev of Gaussian range noise
  std::uint64_t seed = 0;                     ///< noise stream; same seed -> same noise
};

/// The `laser2d` sensor. Thread-compatible (one instance per thread); its
/// ConcurrentSensor::observe spreads one call's agents over a pool.
class MNAV_SENSORS_API Laser2D final : public Sensor, public ConcurrentSensor {
 public:
  explicit Laser2D(LaserConfig config = {});
  explicit Laser2D(const Params& p);
  ~Laser2D() override;

  /// The declared parameters of the registry entry.
  static std::vector<ParamSpec> params();

  const LaserConfig& config() const { return cfg_; }
  /// Angle of beam k relative to the heading, rad.
  double beam_angle(std::uint32_t k) const;

  std::size_t size() const override { return std::size_t{cfg_.frames} * cfg_.beams; }
  void reset(const Scene& scene, std::span<const AgentId> agents) override;
  void observe(const Scene& scene, std::span<const AgentId> agents, std::span<float> out) override;
  /// The same output, the agents' scans cast on the pool's threads.
  void observe(const Scene& scene, std::span<const AgentId> agents, std::span<float> out,
               ThreadPool& pool) override;
  /// Forgets agent i's frame history (it was moved, or is new): its next
  /// observe() starts afresh, as after reset().
  void forget(AgentId i) override;

  /// One scan of agent i, in metres (before normalisation; noise included
  /// when configured, drawn from the stream of (seed, i, scan_index), the
  /// same draw observe() uses for that agent's scan number scan_index).
  /// Does not touch the frame history. `ranges` has `beams` entries.
  /// Rebins the agents, O(N log N): for many agents use observe().
  void scan(const Scene& scene, AgentId i, std::span<double> ranges, std::uint64_t scan_index = 0);

 private:
  void prepare(const Scene& scene);
  void bin_agents(const Scene& scene);
  // What one thread's casts write besides the ranges.
  struct Scratch {
    std::vector<double> dir_x, dir_y;       // (beams) world directions of one agent
    std::vector<std::uint32_t> edge_stamp;  // (edges) last cast that visited each edge
    std::uint32_t stamp = 0;
    std::vector<double> ranges;             // (beams)
  };
  void fit(Scratch& w) const;  // sized for this sensor and its obstacles
  void observe_on(const Scene& scene, std::span<const AgentId> agents, std::span<float> out, ThreadPool* pool);
  void cast(const Scene& scene, AgentId i, std::span<double> ranges, Scratch& w) const;
  void add_noise(AgentId i, std::uint64_t scan_index, std::span<double> ranges) const;

  LaserConfig cfg_;
  std::vector<double> rel_cos_, rel_sin_;  // (beams) direction of beam k in the agent frame
  Scratch scratch_;                        // the calling thread's

  // Static obstacle edges binned in a uniform grid of cell size `edge_cell_` (= range),
  // keyed by packed (ix, iy); edges spanning too many cells go to `wide_`.
  struct Edge { double ax, ay, bx, by; };
  std::vector<Edge> edges_;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> edge_bins_;  // sorted (key, edge)
  std::vector<std::uint32_t> wide_;
  std::uint64_t obstacle_hash_ = 0;
  bool prepared_ = false;
  double edge_cell_ = 1.0;

  // Agent centres binned in a grid of cell size range + max radius; rebuilt
  // at the start of every observe()/scan() call (agents move every step).
  std::vector<std::pair<std::uint64_t, std::uint32_t>> agent_bins_;  // sorted (key, agent)
  double agent_cell_ = 1.0;

  // Frame history: (nagent x frames x beams) normalised ranges, ring buffer.
  std::vector<float> history_;
  std::vector<std::uint32_t> head_;   // (nagent) slot of the newest frame
  std::vector<std::uint64_t> count_;  // (nagent) scans taken since reset
};

}  // namespace mnav::sensors
