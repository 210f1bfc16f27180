// Perturbation saliency (saliency.hpp). No libtorch here: the function
// being explained is a callback.
#include "mnav/policies/saliency.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "mnav/core/error.hpp"

namespace mnav::policies {

namespace {

void check_positive(double v, const char* field) {
  if (!(std::isfinite(v) && v > 0.0))
    throw Error("", field, "must be a finite number > 0, got " + std::to_string(v));
}

void check_shape(std::span<const float> image, std::uint32_t channels, std::uint32_t rows, std::uint32_t cols) {
  if (channels == 0 || rows == 0 || cols == 0)
    throw Error("", "image", "channels, rows and columns must be >= 1");
  const std::size_t want = std::size_t{channels} * rows * cols;
  if (image.size() != want)
    throw Error("", "image",
                "expected " + std::to_string(want) + " values (" + std::to_string(channels) + " x " +
                    std::to_string(rows) + " x " + std::to_string(cols) + "), got " + std::to_string(image.size()));
}

// One pass of the normalised 1-D convolution along an axis of `n` cells
// with stride `step` between them, for `lines` lines starting at `first[l]`.
void blur_axis(std::vector<double>& x, std::size_t n, std::size_t step, const std::vector<std::size_t>& first,
               const std::vector<double>& w, std::vector<double>& tmp) {
  const auto radius = static_cast<std::ptrdiff_t>(w.size()) - 1;
  tmp.resize(n);
  for (const std::size_t f : first) {
    for (std::size_t p = 0; p < n; ++p) {
      const auto pi = static_cast<std::ptrdiff_t>(p);
      const std::ptrdiff_t lo = std::max<std::ptrdiff_t>(0, pi - radius);
      const std::ptrdiff_t hi = std::min<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(n) - 1, pi + radius);
      double sum = 0.0, norm = 0.0;
      for (std::ptrdiff_t q = lo; q <= hi; ++q) {
        const double wq = w[static_cast<std::size_t>(std::abs(q - pi))];
        sum += wq * x[f + static_cast<std::size_t>(q) * step];
        norm += wq;
      }
      tmp[p] = sum / norm;
    }
    for (std::size_t p = 0; p < n; ++p) x[f + p * step] = tmp[p];
  }
}

}  // namespace

std::vector<double> gaussian_blur(std::span<const float> image, std::uint32_t channels, std::uint32_t rows,
                                  std::uint32_t cols, double sigma) {
  check_shape(image, channels, rows, cols);
  check_positive(sigma, "blur");
  // The half kernel w[d] = exp(-d^2 / (2 sigma^2)), d = 0 .. ceil(4 sigma);
  // at most as long as the longer axis needs.
  const double r = std::ceil(4.0 * sigma);
  const std::size_t radius = static_cast<std::size_t>(std::min<double>(r, std::max(rows, cols)));
  std::vector<double> w(radius + 1);
  for (std::size_t d = 0; d <= radius; ++d)
    w[d] = std::exp(-static_cast<double>(d * d) / (2.0 * sigma * sigma));
  std::vector<double> x(image.begin(), image.end()), tmp;
  // The image is a rectangle, so renormalising each 1-D pass over its
  // in-image taps equals renormalising the 2-D kernel over its in-image part.
  std::vector<std::size_t> first;
  for (std::size_t ch = 0; ch < channels; ++ch)
    for (std::size_t rr = 0; rr < rows; ++rr) first.push_back((ch * rows + rr) * cols);
  blur_axis(x, cols, 1, first, w, tmp);  // along each row
  first.clear();
  for (std::size_t ch = 0; ch < channels; ++ch)
    for (std::size_t cc = 0; cc < cols; ++cc) first.push_back(ch * rows * cols + cc);
  blur_axis(x, rows, cols, first, w, tmp);  // along each column
  return x;
}

Saliency map_saliency(const BatchFunction& f, std::span<const float> image, std::uint32_t channels,
                      std::uint32_t rows, std::uint32_t cols, const SaliencyOptions& o) {
  check_shape(image, channels, rows, cols);
  check_positive(o.sigma, "sigma");
  check_positive(o.blur, "blur");
  if (o.stride < 1) throw Error("", "stride", "must be >= 1");
  if (o.batch < 2) throw Error("", "batch", "must be >= 2 (the unperturbed image and one perturbed)");
  const std::vector<double> blurred = gaussian_blur(image, channels, rows, cols, o.blur);
  const std::size_t size = image.size(), plane = std::size_t{rows} * cols;

  Saliency s;
  for (std::uint32_t r = 0; r < rows; r += o.stride) s.rows.push_back(r);
  for (std::uint32_t c = 0; c < cols; c += o.stride) s.cols.push_back(c);
  const std::size_t centres = s.rows.size() * s.cols.size();

  // g[d] = exp(-d^2 / (2 sigma^2)), d = 0 .. max(rows, cols) - 1: the mask
  // is g(|r - i|) g(|c - j|).
  std::vector<double> g(std::max(rows, cols));
  for (std::size_t d = 0; d < g.size(); ++d)
    g[d] = std::exp(-static_cast<double>(d * d) / (2.0 * o.sigma * o.sigma));

  std::vector<float> batch;
  const std::size_t per_call = o.batch - 1;
  for (std::size_t first = 0; first < centres; first += per_call) {
    const std::size_t m = std::min(per_call, centres - first), n = m + 1;
    batch.resize(n * size);
    std::copy(image.begin(), image.end(), batch.begin());
    for (std::size_t e = 0; e < m; ++e) {
      const std::size_t centre = first + e;
      const std::uint32_t i = s.rows[centre / s.cols.size()], j = s.cols[centre % s.cols.size()];
      float* out = batch.data() + (e + 1) * size;
      for (std::uint32_t r = 0; r < rows; ++r) {
        const double gr = g[static_cast<std::size_t>(r > i ? r - i : i - r)];
        for (std::uint32_t c = 0; c < cols; ++c) {
          const double mask = gr * g[static_cast<std::size_t>(c > j ? c - j : j - c)];
          for (std::uint32_t ch = 0; ch < channels; ++ch) {
            const std::size_t idx = ch * plane + std::size_t{r} * cols + c;
            const double v = image[idx];
            out[idx] = static_cast<float>(v + mask * (blurred[idx] - v));
          }
        }
      }
    }
    const std::vector<float> y = f(std::span<const float>(batch), n);
    if (y.empty() || y.size() % n != 0 || (s.outputs != 0 && y.size() != n * s.outputs))
      throw Error("", "f", "returned " + std::to_string(y.size()) + " values for " + std::to_string(n) + " inputs");
    if (s.outputs == 0) {
      s.outputs = y.size() / n;
      s.base.assign(y.begin(), y.begin() + static_cast<std::ptrdiff_t>(s.outputs));
      s.values.resize(centres * s.outputs);
    }
    for (const float v : y)
      if (!std::isfinite(v)) throw Error("", "f", "returned a non-finite value");
    const std::size_t K = s.outputs;
    for (std::size_t e = 0; e < m; ++e)
      for (std::size_t k = 0; k < K; ++k) {
        const double d = static_cast<double>(y[k]) - static_cast<double>(y[(e + 1) * K + k]);
        s.values[(first + e) * K + k] = 0.5 * d * d;
      }
  }
  return s;
}

Saliency signal_saliency(const BatchFunction& f, std::span<const float> signal, std::uint32_t channels,
                         std::uint32_t length, const SaliencyOptions& options) {
  return map_saliency(f, signal, channels, 1, length, options);
}

}  // namespace mnav::policies
