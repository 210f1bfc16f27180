// Private: the training configuration (YAML; docs/training.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "observation.hpp"

namespace mnav::policies {

struct SceneMix {
  std::string family;  ///< any generate_scenario family, e.g. free, passage, random
  int agents = 20;
  double weight = 1.0;  ///< relative frequency within the stage
};

struct Stage {
  std::string name;
  int iterations = 1;
  int envs = 0;     ///< 0: the configuration's `envs`
  int horizon = 0;  ///< 0: the configuration's `horizon`
  double lr = 0;    ///< 0: the configuration's `ppo.lr`
  std::vector<SceneMix> scenes;
};

struct TrainConfig {
  std::string source;
  std::string network = "local-drl";
  std::string init;  ///< weights to start from ("" = random); local-drl -> deepmnavigate allowed
  ObsSpec obs;
  std::uint64_t seed = 1;
  int threads = 1;
  int checkpoint_every = 10;
  int envs = 4;       ///< scenes simulated side by side
  int horizon = 128;  ///< steps per scene per iteration
  // PPO
  double lr = 3e-4, gamma = 0.99, lambda = 0.95, clip = 0.2, entropy = 1e-3, value_coef = 0.5;
  double max_grad_norm = 0.5, init_log_std = -0.5;
  int epochs = 4, minibatch = 1024;
  // Reward (paper, Section III-B and V-A)
  double r_arrival = 15.0, r_collision = -15.0, r_approaching = 2.5, r_smooth = -0.1, smooth_threshold = 0.7;
  std::vector<Stage> stages;

  int total_iterations() const;
  /// Index of the stage iteration `it` (0-based) belongs to.
  std::size_t stage_of(int it) const;
};

/// Reads and checks a configuration; mnav::Error names the file and field.
TrainConfig load_train_config(const std::string& path);

}  // namespace mnav::policies
