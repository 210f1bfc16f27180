// Learned policies: `local-drl` (Long et al. 2018, "Towards optimally
// decentralized multi-robot collision avoidance via deep reinforcement
// learning") and `deepmnavigate` (Tan et al., "DeepMNavigate"), and the PPO
// trainer that produces their weights. libtorch stays inside this module's
// sources; nothing here exposes it.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "mnav/core/registry.hpp"
#include "mnav/policies/export.hpp"

namespace mnav::policies {

/// Adds `local-drl` and `deepmnavigate` to `r.policies`.
MNAV_POLICIES_API void register_policies(Registries& r);

/// Where shipped weights are looked for when a policy gets no `weights`
/// parameter: $MNAV_MODELS_DIR, then <prefix>/share/mnav/models, then the
/// source tree's models/. Returns "" when none exists.
MNAV_POLICIES_API std::string default_weights(const std::string& network);

/// What data-parallel training needs from the processes it runs in (the
/// mnav tool gives it one over MPI: docs/distributed.md). Every rank calls
/// each function at the same point, in the same order.
class Collective {
 public:
  virtual ~Collective() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  /// In place, the element-wise sum over the ranks: the same bits at every
  /// rank.
  virtual void sum(double* data, std::size_t n) = 0;
  virtual void sum(float* data, std::size_t n) = 0;
  /// At every rank: every rank's `mine`, in rank order.
  virtual std::vector<std::string> all_gather(const std::string& mine) = 0;
};

struct TrainOptions {
  std::string config;   ///< YAML training configuration
  std::string out_dir;  ///< checkpoints/, log.csv, reward.png, model.pt + model.json
  bool resume = false;  ///< continue from out_dir/checkpoints/latest
  int threads = 0;      ///< 0: the config's value
  bool quiet = false;   ///< no progress lines
  /// Where an imitation stage's expert policy is looked up (the recipe's
  /// `expert.policy`); required only by recipes that name an expert.
  const Registries* registries = nullptr;
  /// Data-parallel training over several processes: each simulates its
  /// share of the iteration's environments (environment e at rank e mod
  /// size), and the gradients and normalisation statistics are summed, so
  /// that every rank holds the same weights. Rank 0 alone writes the
  /// directory. nullptr: one process.
  Collective* collective = nullptr;
};

/// Runs PPO training (see docs/training.md). Throws mnav::Error for bad
/// configuration, unreadable checkpoints or weights.
MNAV_POLICIES_API void train(const TrainOptions& options);

}  // namespace mnav::policies
