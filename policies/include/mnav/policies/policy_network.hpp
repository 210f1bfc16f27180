// A learned policy's network on its own (saliency): the actor's
// mean and the critic's value for observations an Observer built, without
// the plugin's sampling, guard, goal approach or recovery around it.
#pragma once

#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mnav/core/registry.hpp"
#include "mnav/policies/export.hpp"

namespace mnav::policies {

class MNAV_POLICIES_API PolicyNetwork {
 public:
  /// Outputs per observation of evaluate().
  static constexpr std::size_t kOutputs = 3;

  /// The network of learned plugin `network` ("local-drl" or
  /// "deepmnavigate") with the plugin's `params` (`weights`: the shipped
  /// model by default; `torch_threads`; the others are accepted and
  /// ignored). Throws mnav::Error as the plugin would.
  /// `registries`: where the sensor and map encoder the weights name are
  /// looked up (nullptr: the built-in laser and maps); it must outlive this.
  PolicyNetwork(const std::string& network, const std::map<std::string, std::string>& params = {},
                const Registries* registries = nullptr);
  ~PolicyNetwork();
  PolicyNetwork(PolicyNetwork&&) noexcept;
  PolicyNetwork& operator=(PolicyNetwork&&) noexcept;

  /// Floats per observation: the raw vector (Observer::vec_size()) and the
  /// dense map (Observer::map_size(); 0 without a map).
  std::size_t vec_size() const;
  std::size_t map_size() const;

  /// `n` observations: `raw` n x vec_size() values as Observer::observe
  /// gives them (unnormalised: this applies the weights' statistics, as
  /// the plugin does), `maps` n x map_size() dense maps (empty without a
  /// map). Returns n x kOutputs floats: the actor's mean forward speed
  /// (sigmoid, in (0, 1)) and turn rate (tanh, in (-1, 1)) -- the
  /// deterministic action before the plugin scales it by the robot's limits
  /// and applies the guard, the goal approach and the recovery -- and the
  /// critic's value. The maps are evaluated densely (the plugin's sparse
  /// evaluation is the same function within float rounding). Throws
  /// mnav::Error (field `raw` or `maps`) for spans of the wrong size.
  std::vector<float> evaluate(std::span<const float> raw, std::span<const float> maps, std::size_t n) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mnav::policies
