// A multi-agent RL environment over one scene: the scene, every
// robot's observation as the learned policies see it (mnav::policies::
// Observer), the paper's reward, and privileged experts. What the Python
// package's parallel_env and batched environment run on, and usable from
// C++ training loops as it is.
#pragma once

#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mnav/core/registry.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/scene.hpp"
#include "mnav/policies/export.hpp"
#include "mnav/policies/observer.hpp"

namespace mnav::policies {

/// The paper's reward (Section III-B; the defaults of the training
/// configurations, docs/training.md), per robot and step:
/// `arrival` when it arrives, `collision` when it collides, else
/// `approaching` x (distance to goal before - after); plus `smooth` x |w|
/// when |w| > `smooth_threshold` (rad/s, the command after clipping).
struct RewardConfig {
  double arrival = 15.0;
  double collision = -15.0;
  double approaching = 2.5;
  double smooth = -0.1;
  double smooth_threshold = 0.7;
};

struct EnvironmentOptions {
  /// Whose observation: "local-drl" (laser, goal, velocity) or
  /// "deepmnavigate" (also the map); `params` as the plugin's (weights: the
  /// shipped model's observation by default; guide, ...).
  std::string observation = "local-drl";
  std::map<std::string, std::string> params;
  RewardConfig reward;
  /// Where the sensor and map encoder the weights name are looked up
  /// (nullptr: the built-in laser and maps); must outlive the environment.
  const Registries* registries = nullptr;
};

class MNAV_POLICIES_API Environment {
 public:
  /// Throws mnav::Error for an unknown observation, bad parameters or
  /// weights, as the plugin would.
  explicit Environment(const EnvironmentOptions& options);
  ~Environment();
  Environment(Environment&&) noexcept;
  Environment& operator=(Environment&&) noexcept;

  /// Starts an episode on `scenario` (validated as files are): a new scene,
  /// fresh laser histories, no experts; senses the first observation.
  void reset(const Scenario& scenario);
  /// The same, sensing the first observation into caller-owned memory
  /// (`raw`: num_agents() x observer().vec_size() floats; `maps`:
  /// num_agents() x observer().map_size(), or empty), which must stay valid
  /// until the next reset() or step(): raw() and maps() then refer to it.
  void reset(const Scenario& scenario, std::span<float> raw, std::span<float> maps);
  /// Integrates one step with one command per robot (num_agents()),
  /// writes each robot's reward (0 for robots not active before the step)
  /// and senses the next observation. A non-finite command for an active
  /// robot throws mnav::Error (field `actions[i]`) before anything moves.
  StepReport step(std::span<const Action> actions, std::span<float> rewards);
  /// The same, sensing into caller-owned memory (as reset's): what the
  /// Python environments use to hand out observations without a copy.
  StepReport step(std::span<const Action> actions, std::span<float> rewards, std::span<float> raw,
                  std::span<float> maps);

  const Scene& scene() const;
  std::size_t num_agents() const;
  const Observer& observer() const;
  /// The observation sensed after the last reset() or step(), every robot:
  /// num_agents() x observer().vec_size() raw floats (scan ranges / range,
  /// oldest frame first, goal distance, goal bearing, speed, turn rate),
  /// and num_agents() x observer().map_size() map values (empty without a map).
  std::span<const float> raw() const;
  std::span<const float> maps() const;

  /// The commands a registered policy (`spec`, from `registries`) gives
  /// every robot now: a privileged expert (imitation, DAgger). The policy is
  /// built and reset on first use in an episode and kept; policies with a
  /// history (the learned ones) must then be asked every step. At most 16
  /// different experts per episode.
  void expert_actions(const PolicySpec& spec, const Registries& registries, std::span<Action> out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mnav::policies
