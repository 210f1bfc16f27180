// Private: the actor-critic networks (libtorch). Included only by the
// policies module's torch translation units.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "mnav/core/policy.hpp"

namespace mnav::policies {

/// libtorch's dense layers (Linear, mm, addmm, mv; a batch-of-one Conv1d)
/// call the system BLAS, and Debian's serial OpenBLAS (0.3.21,
/// openblas-serial) is not safe with two callers at once: its level-3
/// routines share one work buffer, and concurrent forwards got different
/// actions for bit-identical inputs. Every such call of the networks holds
/// this process-wide lock; the convolutions (oneDNN) and the gathers run
/// unlocked, so forwards on several threads overlap everywhere else.
std::unique_lock<std::mutex> blas_lock();
/// x W^T + b without two BLAS callers at once: under blas_lock() when
/// gradients are recorded, by oneDNN's inner product (thread-safe) in
/// inference.
torch::Tensor locked_linear(const torch::nn::Linear& layer, const torch::Tensor& x);
torch::Tensor locked_linear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias);

/// 3x3 max-pooling with stride 2 and `pad` cells of implicit -inf padding
/// (F::max_pool2d's result, bit for bit). Without gradient recording a
/// separable loop over the planes, about 5x faster than libtorch's kernel
/// (which also computes the indices for a backward pass); with it, or with
/// a NaN in the input, F::max_pool2d.
torch::Tensor max_pool_3x3s2(const torch::Tensor& x, int pad);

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

struct SparseMapPlan;  // map_cnn.cpp
struct MapWindow;

/// A batch of sparse maps as given (entries of map k in
/// [begin[k], begin[k + 1])), for the sparse map branch. `plan` caches the
/// index plan built from these maps (shared by the actor's and the critic's
/// map branch, which see the same maps).
struct SparseMapBatch {
  int cells = 0, channels = 1;
  int64_t n = 0;
  std::vector<int64_t> begin{0};
  std::vector<std::uint32_t> index;
  std::vector<float> value;
  mutable std::shared_ptr<SparseMapPlan> plan;
  /// The dense [n, channels, cells, cells] tensor.
  torch::Tensor dense() const;
  /// The cells of rows [r0, r0 + h) x cols [c0, c0 + w) (all non-zero
  /// cells must lie inside) as a windowed MapWindow.
  MapWindow crop(int64_t r0, int64_t c0, int64_t h, int64_t w) const;
  torch::Tensor crop_tensor(int64_t r0, int64_t c0, int64_t h, int64_t w) const;
};

/// A batch of maps, either given by the window that holds all their
/// non-zero cells -- `crop` is [N, C, rows, cols], the cells of rows
/// [r0, r0 + rows) and columns [c0, c0 + cols) of every map; every cell
/// outside is 0; a dense batch is the window (0, 0, cells, cells) -- or,
/// when `sparse` is set, by the sparse maps themselves (crop undefined).
struct MapWindow {
  torch::Tensor crop;
  int64_t r0 = 0, c0 = 0;
  std::shared_ptr<const SparseMapBatch> sparse;
  bool empty() const { return !sparse && (!crop.defined() || crop.size(2) == 0 || crop.size(3) == 0); }
  int64_t batch() const { return sparse ? sparse->n : crop.size(0); }
};

/// The map branch of the paper's Table I: three times Conv2d 7x7 'SAME'
/// (x8, x12, x20) + ReLU + 3x3/2 max-pool 'SAME', flatten, FC 128 + ReLU.
///
/// Motion-information maps are almost empty (a 90-robot circle covers 12 x
/// 12 of the paper's 250 x 250 global cells), and a CNN maps an empty region
/// to the same activations whatever lies elsewhere, except within its
/// receptive field. forward(MapWindow) therefore computes each layer only on
/// the window of cells that can differ from the empty map's activations
/// (the input window grown by 3 cells per convolution and mapped through
/// each pool), takes every other activation from one evaluation of the
/// network on the empty map, and applies the FC layer as
/// FC(empty) + W[:, window] (x - empty)[window]. The result equals the dense
/// evaluation up to float rounding (tested) and costs in proportion to the
/// window, not the map.
struct MapBranchImpl : torch::nn::Module {
  MapBranchImpl(int channels, int cells);
  torch::Tensor forward(const torch::Tensor& map);  // dense [N, C, h, w] -> [N, 128]
  torch::Tensor forward(const MapWindow& w);        // windowed or sparse, same result
  /// The sparse evaluation (map_cnn.cpp, docs/learning.md "Sparse map
  /// branch"): every layer computed only on the cells that can differ from
  /// the empty map's activations, exact, differentiable. `allow_dense`
  /// lets it evaluate densely when the maps are mostly non-empty.
  torch::Tensor forward_sparse(const SparseMapBatch& b, bool allow_dense = true);
  /// Fills the inference caches (the empty map's activations, the
  /// transposed FC weights) for the current weights, so that forwards on
  /// several threads at once only read them. Without gradient recording.
  void prepare();
  /// Cells per side after the three pools, and the flattened size.
  static int pooled(int cells);
  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr}, conv3{nullptr};
  torch::nn::Linear fc{nullptr};
  int cells;
  /// The first convolution of dense maps [N, C, cells, cells] computed from
  /// their non-zero cells alone: the bias, plus each such cell's value times
  /// the kernel at the 7 x 7 outputs it reaches (no gradient). Equal to
  /// conv1 up to float rounding (tested); a motion map has a few dozen such
  /// cells of its 1024, and oneDNN runs a one-channel 7 x 7 convolution at
  /// a fraction of its speed on the deeper layers, so in inference the
  /// dense forward takes this for maps of up to two channels whose cells
  /// are at most a quarter non-zero.
  torch::Tensor first_layer_scattered(const torch::Tensor& map);

 private:
  // Activations of the empty map after each of the three blocks, and
  // FC(empty); cached while the weights do not change and no gradient is
  // being recorded.
  struct Background {
    std::vector<torch::Tensor> act;  // [1, C, n, n] after block 1, 2, 3
    torch::Tensor fc_out;            // [1, 128] before the ReLU
    int64_t version = -1;
  };
  const Background& background();
  const torch::Tensor& fc_transposed();
  torch::Tensor forward_after_first(const torch::Tensor& first);  // from conv1's output on
  Background bg_;
  // fc->weight transposed for the sparse FC (inference: cached by version).
  torch::Tensor fc_t_;
  int64_t fc_t_version_ = -1;
  const void* fc_t_src_ = nullptr;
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
  /// vec: [N, frames*beams + 4] normalised; map: the maps' window (dense
  /// or cropped), empty for local-drl.
  Output forward(const torch::Tensor& vec, const MapWindow& map);
  torch::Tensor value(const torch::Tensor& vec, const MapWindow& map);
  /// The actor's mean alone (inference).
  torch::Tensor mean(const torch::Tensor& vec, const MapWindow& map);
  /// Before concurrent mean() calls on one network (inference, no
  /// gradient): fills the map branches' caches (MapBranch::prepare), so
  /// that the calls share nothing they write.
  void prepare_inference();
  /// Dense convenience overloads.
  Output forward(const torch::Tensor& vec, const torch::Tensor& map) { return forward(vec, MapWindow{map, 0, 0, nullptr}); }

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
  torch::Tensor features(ScanBranch& scan, MapBranch& map, const torch::Tensor& vec, const MapWindow& m);
};
TORCH_MODULE(ActorCritic);

/// The batch of sparse maps of `channels` channels as the network's input:
/// with crop = true (default) the sparse maps themselves (MapWindow::sparse,
/// evaluated by MapBranch::forward_sparse); with crop = false the dense
/// tensor [N, channels, cells, cells] (MapWindow::crop).
MapWindow make_window(std::span<const SparseMap> maps, int cells, int channels = 1, bool crop = true);
/// The window (or, when it would cover over half the map, the whole map)
/// holding every non-zero cell, as a MapWindow [N, channels, rows, cols]
/// (the windowed evaluation, kept for comparison).
MapWindow make_crop(std::span<const SparseMap> maps, int cells, int channels = 1);

/// The number of shared levels of the sparse plan built for `b` (1: the
/// empty map only; 2: with the batch's shared scene); 0 before any forward.
int sparse_plan_levels(const SparseMapBatch& b);

/// Gaussian log-density of `action` under N(mean, exp(log_std)^2), summed
/// over the two action dimensions: [N].
torch::Tensor gaussian_log_prob(const torch::Tensor& mean, const torch::Tensor& log_std,
                                const torch::Tensor& action);

/// The imitation loss of each sample: the negative log-likelihood of the
/// label under the policy's Gaussian, [N]. With `fit_std` it fits the mean
/// to the labels and the log-std to what is left; without, the log-std is
/// held (no gradient reaches it) and only the mean moves.
torch::Tensor imitation_nll(const torch::Tensor& mean, const torch::Tensor& log_std, const torch::Tensor& label,
                            bool fit_std);

}  // namespace mnav::policies
