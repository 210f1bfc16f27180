// The replay page (DIR/replay.html) and what it can show beyond the
// trajectory: each robot's laser scan and learned map per recorded sample
// (`mnav run --record-observations`). docs/design.md, "The replay page".
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mnav/core/metrics.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/simulation.hpp"

namespace mnav::app {

/// Observations per recorded sample (k, i), sample-major like Trajectory,
/// quantised for the page.
struct RecordedObservations {
  // The laser every robot is given (the learned policy's when the run has
  // one, else the default 512 beams over 180 deg, 4 m).
  std::uint32_t beams = 0;
  double fov = 0.0, range = 0.0;  // rad, m
  // Per (k, i) a run-length stream: pairs (misses, hits) of counts 0..255,
  // each pair followed by `hits` bytes round(r / range * 254); beams at
  // full range are misses. (k, i)'s stream is laser[start, start + len);
  // a stream equal to the robot's previous one is stored once (robots
  // standing still in a still scene).
  std::vector<std::uint8_t> laser;
  std::vector<std::uint32_t> laser_start, laser_len;  // (samples x agents)
  // The learned map (channel 0: codes 1..4) of robots whose policy has one:
  // entries cell_index * 8 + code of the non-zero cells, indexed like the
  // laser (len 0 for robots without a map). cells == 0: no map at all.
  std::uint32_t map_cells = 0;
  double map_extent = 0.0;  // m
  bool map_local = true;    // robot's frame (local-map) or world frame (global-map)
  std::vector<std::uint32_t> map;
  std::vector<std::uint32_t> map_start, map_len;  // (samples x agents)
};

/// Records the observations of every robot of a run, once per recorded
/// sample: call record() at the initial state and after every step.
class ObservationRecorder {
 public:
  /// `options` as given to the Simulation (its --policy / --param decide
  /// which robots run a learned policy). Builds the learned observers
  /// (mnav::policies::Observer); throws mnav::Error as the policy would.
  ObservationRecorder(const Scenario& scenario, const RunOptions& options, const Scene& scene);
  ~ObservationRecorder();
  void record(const Scene& scene);
  const RecordedObservations& data() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The self-contained replay page of a recorded run (opt.record was set).
/// Deterministic: the same run gives the same bytes.
std::string replay_html(const Scene& scene, const Trajectory& trajectory, const Metrics& metrics,
                        const std::string& scenario, const std::string& policy, std::uint64_t seed,
                        const RecordedObservations* observations = nullptr);

/// One run of `mnav bench --out DIR` for DIR/index.html: its metrics and
/// its directory relative to DIR (holding replay.html and metrics.json).
struct BenchRunLink {
  std::string policy, family, dir;
  int agents = 0;
  std::uint64_t seed = 0;
  Metrics metrics;
};
/// DIR/index.html: one table row per run, with links to its replay.
std::string bench_index_html(const std::vector<BenchRunLink>& runs);

}  // namespace mnav::app
