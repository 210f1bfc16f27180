// Private: weights files. A libtorch archive (model.pt) plus a JSON sidecar
// (model.json, same stem) holding the network and observation configuration,
// the normalisation statistics, the archive's size and FNV-1a hash, and
// provenance. Loading checks every part and names the file and field.
#pragma once

#include <nlohmann/json.hpp>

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
};

/// Loads and checks. `expect_network` ("" = any) must match the sidecar.
/// Throws mnav::Error naming the file for a missing, truncated, corrupt or
/// mismatched file.
LoadedWeights load_weights(const std::string& pt, const std::string& expect_network = "");

std::uint64_t fnv1a_file(const std::string& path, std::uint64_t* size = nullptr);

nlohmann::json to_json(const ObsSpec& s);
ObsSpec obs_from_json(const nlohmann::json& j, const std::string& file);

}  // namespace mnav::policies
