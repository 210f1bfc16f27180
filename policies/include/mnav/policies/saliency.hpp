// Perturbation saliency (Greydanus, Koul, Dodge and Fern 2018, "Visualizing
// and Understanding Atari Agents", ICML): how much a function of an image
// (a policy's action, a critic's value) changes when the image is blurred
// locally. Independent of any network: the function is given as a batched
// callback, so hand-built functions test it and the learned policies'
// networks (mnav::policies::PolicyNetwork) are explained by it.
//
// For an image I of C channels x rows x cols and a mask centre (i, j):
//
//   M(i,j)(r, c) = exp(-(r - i)^2 / (2 sigma^2)) * exp(-(c - j)^2 / (2 sigma^2))
//                 (a Gaussian of peak 1, not truncated, the same in every channel)
//   A(I)          = I blurred per channel by a Gaussian of std-dev `blur` (sigma_A)
//   phi(I, i, j)  = I * (1 - M(i,j)) + A(I) * M(i,j)   (computed as I + M (A - I),
//                 so a cell where A = I keeps its exact value)
//   S_k(i, j)     = 1/2 (f_k(I) - f_k(phi(I, i, j)))^2   for each output k of f.
//
// The paper's saliency of a vector output is the sum of S_k over the
// output's components (1/2 ||f(I) - f(phi)||^2); S is kept per component so
// the caller can group them (an actor's action, a critic's value).
//
// Borders: A is the normalised convolution -- the Gaussian truncated at
// radius ceil(4 sigma_A) (scipy.ndimage's default truncation), its weights
// renormalised over the cells inside the image. So a constant image blurs to
// itself everywhere, the border included, and its saliency is exactly 0; no
// value from outside the image (zero padding) is made up.
//
// A 1-D signal (laser beams) is the image with one row: the mask then
// varies only along the signal and the blur runs only along it.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "mnav/policies/export.hpp"

namespace mnav::policies {

struct SaliencyOptions {
  double sigma = 5.0;        ///< cells: std-dev of the mask M, finite and > 0 (the paper: 5 on 84 x 84)
  double blur = 3.0;         ///< cells: std-dev sigma_A of the blurred copy A, finite and > 0 (the paper: 3)
  std::uint32_t stride = 1;  ///< mask centres at rows and columns 0, stride, 2 stride, ...; >= 1
  /// Inputs per call of the function, >= 2: each call holds the unperturbed
  /// image first and up to batch - 1 perturbed ones, and a perturbed image is
  /// compared with the unperturbed output of its own call (a network whose
  /// rounding depends on the batch's size then still scores an unchanged
  /// input exactly 0).
  std::size_t batch = 256;
};

/// A batched function of images: `inputs` holds n images of the same size,
/// one after another; returns n x K floats (image-major), K the same for
/// every call.
using BatchFunction = std::function<std::vector<float>(std::span<const float> inputs, std::size_t n)>;

struct Saliency {
  std::vector<std::uint32_t> rows, cols;  ///< the mask centres' rows and columns (the stride grid)
  std::size_t outputs = 0;                ///< K
  std::vector<float> base;                ///< (K) f(I), from the first call
  /// (rows.size() x cols.size() x K) S_k at centre (rows[a], cols[b]).
  std::vector<double> values;
  double at(std::size_t a, std::size_t b, std::size_t k) const { return values[(a * cols.size() + b) * outputs + k]; }
};

/// The saliency of f over `image` (channels x rows x cols floats,
/// channel-major, row-major). Calls f in order, deterministically (the same
/// inputs give the same calls). Throws mnav::Error naming `sigma`, `blur`,
/// `stride`, `batch` or `image` for bad values, and `f` when f returns the
/// wrong number of values or a non-finite one.
MNAV_POLICIES_API Saliency map_saliency(const BatchFunction& f, std::span<const float> image, std::uint32_t channels,
                                        std::uint32_t rows, std::uint32_t cols, const SaliencyOptions& options);

/// The same over a 1-D signal (channels x length floats, e.g. laser frames x
/// beams): the image with one row; the mask covers every channel at once
/// (pass one channel to explain one frame).
MNAV_POLICIES_API Saliency signal_saliency(const BatchFunction& f, std::span<const float> signal,
                                           std::uint32_t channels, std::uint32_t length,
                                           const SaliencyOptions& options);

/// A(I, sigma): the blurred copy, as described above (normalised
/// convolution, truncated at ceil(4 sigma)), in double.
MNAV_POLICIES_API std::vector<double> gaussian_blur(std::span<const float> image, std::uint32_t channels,
                                                    std::uint32_t rows, std::uint32_t cols, double sigma);

}  // namespace mnav::policies
