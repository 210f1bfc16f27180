// Private: weights files. A libtorch archive (model.pt) plus a JSON sidecar
// (model.json, same stem) holding the network and observation configuration,
// the normalisation statistics, the archive's size and FNV-1a hash, and
// provenance. Loading checks every part and names the file and field.
#pragma once

#include <nlohmann/json.hpp>

#include <mutex>
#include <string>

#include "network.hpp"
#include "observation.hpp"

namespace mnav::policies {

struct WeightsMeta {
  NetConfig net;
  ObsSpec obs;
  RunningNorm norm;
  nlohmann::json provenance = nlohmann::json::object();
};

/// The sidecar path for a weights file: same stem, ".json".
std::string sidecar_path(const std::string& pt);

/// Writes both files atomically (temporary names, then rename).
void save_weights(const std::string& pt, ActorCritic& net, const WeightsMeta& meta);

struct LoadedWeights {
  WeightsMeta meta;
  ActorCritic net{nullptr};
  std::string file;  ///< the model.pt loaded
};

/// SHA-256 of a weights file, computed once per (path, size, modification
/// time) in the process: what provenance records for every run.
std::string weights_sha256(const std::string& file);

/// Loads and checks. `expect_network` ("" = any) must match the sidecar.
/// Throws mnav::Error naming the file for a missing, truncated, corrupt or
/// mismatched file.
LoadedWeights load_weights(const std::string& pt, const std::string& expect_network = "");

/// The weights a learned plugin with parameters `p` runs (its `weights`, or
/// the shipped model; its `guide`, `guide_clearance`, `guide_lane` applied
/// to the observation), loaded under forward_mutex(). learned_policy.cpp.
LoadedWeights load_plugin_weights(const std::string& network, const Params& p);
/// One libtorch call at a time per process (Debian's OpenBLAS is not
/// thread-safe; docs/design.md "Determinism"): forwards and loads hold it.
std::mutex& forward_mutex();
/// The learned plugins' parameters (`guide`: the default of that parameter).
std::vector<ParamSpec> learned_params(const std::string& guide);

std::uint64_t fnv1a_file(const std::string& path, std::uint64_t* size = nullptr);

nlohmann::json to_json(const ObsSpec& s);
ObsSpec obs_from_json(const nlohmann::json& j, const std::string& file);

}  // namespace mnav::policies
