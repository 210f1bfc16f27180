// Private: the actor-critic networks (libtorch). Included only by the
// policies module's torch translation units.
#pragma once

#include <torch/torch.h>

#include <string>

namespace mnav::policies {

struct NetConfig {
  std::string network = "local-drl";  ///< or "deepmnavigate"
  int frames = 3;
  int beams = 512;
  int map_cells = 0;     ///< 0 for local-drl
  int map_channels = 1;
  double init_log_std = -0.5;
  bool has_map() const { return map_cells > 0; }
};

/// Long et al.'s scan branch: Conv1d(frames->32, k5, s2) - ReLU -
/// Conv1d(32->32, k3, s2) - ReLU - FC 256 - ReLU.
struct ScanBranchImpl : torch::nn::Module {
  ScanBranchImpl(int frames, int beams);
  torch::Tensor forward(const torch::Tensor& scan);  // [N, frames, beams] -> [N, 256]
  torch::nn::Conv1d conv1{nullptr}, conv2{nullptr};
  torch::nn::Linear fc{nullptr};
};
TORCH_MODULE(ScanBranch);

/// The map branch of the paper's Table I: three times Conv2d 7x7 'SAME'
/// (x8, x12, x20) + ReLU + 3x3/2 max-pool 'SAME', flatten, FC 128 + ReLU.
struct MapBranchImpl : torch::nn::Module {
  MapBranchImpl(int channels, int cells);
  torch::Tensor forward(const torch::Tensor& map);  // [N, C, h, w] -> [N, 128]
  /// Cells per side after the three pools, and the flattened size.
  static int pooled(int cells);
  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr}, conv3{nullptr};
  torch::nn::Linear fc{nullptr};
  int cells;
};
TORCH_MODULE(MapBranch);

/// Actor (Gaussian with state-independent log-std) and critic of the same
/// shape, each with its own branches:
///   features = [scan 256 | map 128 (deepmnavigate) | goal 2, velocity 2]
///   FC 128 - ReLU - out (actor: v via sigmoid, w via tanh; critic: value).
struct ActorCriticImpl : torch::nn::Module {
  explicit ActorCriticImpl(const NetConfig& cfg);

  struct Output {
    torch::Tensor mean;   // [N, 2]: v in (0, 1), w in (-1, 1)
    torch::Tensor value;  // [N]
  };
  /// vec: [N, frames*beams + 4] normalised; map: [N, C, h, w] or undefined.
  Output forward(const torch::Tensor& vec, const torch::Tensor& map);
  torch::Tensor value(const torch::Tensor& vec, const torch::Tensor& map);

  /// Copies a local-drl network into this deepmnavigate one so that the two
  /// compute the same function: shared layers copied, the map columns of
  /// the first FC layers zeroed (the map branch starts with no say).
  void init_from_local(ActorCriticImpl& local);

  NetConfig cfg;
  ScanBranch actor_scan{nullptr}, critic_scan{nullptr};
  MapBranch actor_map{nullptr}, critic_map{nullptr};
  torch::nn::Linear actor_fc{nullptr}, actor_out{nullptr}, critic_fc{nullptr}, critic_out{nullptr};
  torch::Tensor log_std;  // [2]

 private:
  torch::Tensor features(ScanBranch& scan, MapBranch& map, const torch::Tensor& vec, const torch::Tensor& m);
};
TORCH_MODULE(ActorCritic);

/// Gaussian log-density of `action` under N(mean, exp(log_std)^2), summed
/// over the two action dimensions: [N].
torch::Tensor gaussian_log_prob(const torch::Tensor& mean, const torch::Tensor& log_std,
                                const torch::Tensor& action);

}  // namespace mnav::policies
