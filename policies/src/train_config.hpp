// Private: the training configuration (YAML; docs/training.md).
#pragma once

#include <cstdint>
#include <map>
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
  /// Imitation stage (DAgger, Ross et al. 2011) instead of PPO: every
  /// agent-step is labelled with the expert's action; the executed action is
  /// the expert's with probability beta (linear from `beta` at the stage's
  /// first iteration to `beta_end` after `anneal` iterations, then constant;
  /// never dependent on the stage's length, so a recipe cut short still
  /// reproduces its run), else the learner's sample;
  /// the actor fits the labels by Gaussian likelihood, the critic the
  /// returns of the executed actions.
  bool imitation = false;
  double beta = 1.0, beta_end = 1.0;
  int anneal = 1;
  /// PPO stages: weight of the same imitation loss added to PPO's (0: none).
  double bc = 0.0;
  /// Weight of the states where the expert and the learner disagree, in the
  /// imitation loss (imitation stages and bc): a sample counts
  /// 1 + emphasis * min(1, |expert - learner's mean| / 0.25), the distance in
  /// normalised action units, the learner's mean the one it acted with. The
  /// states where the expert's additions step in (a brake, a turn away) are
  /// rare; with 0 they weigh as little as the rest.
  double emphasis = 0.0;
  /// PPO stages with `bc`: the imitation label is the learner's own mean
  /// command with its forward speed cut by the laser guard of this fraction
  /// (LaserGuard::scale on the newest frame), not an expert's action. The
  /// guard is a function of what the network sees and of its own command,
  /// so the label is one the network can meet exactly; it differs from the
  /// mean only where the guard would brake. The loss fits the mean alone
  /// (the log-std is not pulled toward the labels). 0: the expert's labels.
  double self_guard = 0.0;
  /// Every agent-step carries an imitation label.
  bool needs_labels() const { return imitation || bc > 0.0; }
  /// The labels come from the configuration's expert policy.
  bool needs_expert() const { return needs_labels() && !(self_guard > 0.0); }
  /// Only the critic learns (the actor, its log-std included, is held):
  /// a value function fitted to a changed observation or reward before PPO
  /// uses its advantages.
  bool critic_only = false;
  /// The approaching term's distance in this stage (`approach`; default the
  /// top-level `reward.approach`): the straight line (the paper's), or the
  /// shortest path round the static obstacles. With the guide it is the
  /// guide's path (the distance the goal input shows); without it the
  /// trainer's own roadmap gives it, keeping each robot's largest radius
  /// plus `approach_clearance` from the walls, and the observation stays the
  /// paper's: only the reward knows the way round.
  bool approach_path = false;
  double approach_clearance = 0.02;  ///< m, the path's margin without the guide
};

/// The privileged expert of imitation stages: any registered policy.
struct ExpertSpec {
  std::string policy;  ///< registry name, "" when the recipe has none
  std::map<std::string, std::string> params;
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
  /// Our addition (not the paper's, off by default): per step, proximity *
  /// max(0, 1 - clearance / proximity_distance), clearance being the
  /// distance from the robot's surface to the nearest surface its newest
  /// laser frame sees.
  double r_proximity = 0.0, proximity_distance = 0.2;
  /// Our addition: the approaching term can pay for progress along the
  /// shortest path round the obstacles instead of the straight line (the
  /// paper's reward). The stages' default (Stage::approach_path).
  bool approach_path = false;
  ExpertSpec expert;
  /// The learned policies' laser guard in the training loop (LaserGuard;
  /// the plugins' `guard` parameter), 0: off. Part of the environment: PPO's
  /// log-probabilities are those of the sampled command.
  double guard = 0.0;
  std::vector<Stage> stages;

  int total_iterations() const;
  /// Index of the stage iteration `it` (0-based) belongs to.
  std::size_t stage_of(int it) const;
  /// First iteration (0-based) of stage k.
  int stage_start(std::size_t k) const;
};

/// Reads and checks a configuration; mnav::Error names the file and field.
TrainConfig load_train_config(const std::string& path);

}  // namespace mnav::policies
