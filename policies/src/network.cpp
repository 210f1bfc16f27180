#include "network.hpp"

#include <algorithm>
#include <cmath>

namespace mnav::policies {

namespace F = torch::nn::functional;

std::unique_lock<std::mutex> blas_lock() {
  static std::mutex m;
  return std::unique_lock<std::mutex>(m);
}

torch::Tensor locked_linear(const torch::nn::Linear& layer, const torch::Tensor& x) {
  return locked_linear(x, layer->weight, layer->bias);
}

torch::Tensor locked_linear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias) {
  if (!torch::GradMode::is_enabled() && x.size(0) > 0) {
    // Inference: oneDNN's inner product, which is safe on any number of
    // threads at once (and about as fast as OpenBLAS's GEMM here).
    return torch::mkldnn_linear(x.contiguous().to_mkldnn(), weight.contiguous(), bias).to_dense();
  }
  const auto lock = blas_lock();
  return F::linear(x, weight, bias);
}

torch::Tensor max_pool_3x3s2(const torch::Tensor& x, int pad) {
  const auto torch_pool = [&] { return F::max_pool2d(x, F::MaxPool2dFuncOptions(3).stride(2).padding(pad)); };
  if (torch::GradMode::is_enabled() || x.dim() != 4 || x.scalar_type() != torch::kFloat32 ||
      x.size(2) + 2 * pad < 3 || x.size(3) + 2 * pad < 3)
    return torch_pool();
  const auto in = x.contiguous();
  const int64_t planes = in.size(0) * in.size(1), H = in.size(2), W = in.size(3);
  const float* src = in.data_ptr<float>();
  {
    // A NaN anywhere: libtorch's kernel, which propagates it (the loops
    // below would drop it).
    const int64_t total = planes * H * W;
    int nan = 0;
    for (int64_t i = 0; i < total; ++i) nan |= src[i] != src[i];
    if (nan) return torch_pool();
  }
  const int64_t Ho = (H + 2 * pad - 3) / 2 + 1, Wo = (W + 2 * pad - 3) / 2 + 1;
  auto out = torch::empty({in.size(0), in.size(1), Ho, Wo});
  float* dst = out.data_ptr<float>();
  std::vector<float> col(static_cast<std::size_t>(W));
  float* v = col.data();
  for (int64_t p = 0; p < planes; ++p) {
    const float* plane = src + p * H * W;
    for (int64_t oy = 0; oy < Ho; ++oy) {
      // The maxima down each column over the window's (up to) three rows
      // (contiguous: vectorised), then across each output cell's (up to)
      // three columns.
      const int64_t y0 = std::max<int64_t>(0, 2 * oy - pad), y1 = std::min<int64_t>(H, 2 * oy - pad + 3);
      std::copy_n(plane + y0 * W, W, v);
      for (int64_t y = y0 + 1; y < y1; ++y) {
        const float* r = plane + y * W;
        for (int64_t i = 0; i < W; ++i) v[i] = r[i] > v[i] ? r[i] : v[i];
      }
      float* o = dst + (p * Ho + oy) * Wo;
      for (int64_t ox = 0; ox < Wo; ++ox) {
        const int64_t lo = std::max<int64_t>(0, 2 * ox - pad), hi = std::min<int64_t>(W, 2 * ox - pad + 3);
        float m = v[lo];
        for (int64_t i = lo + 1; i < hi; ++i) m = v[i] > m ? v[i] : m;
        o[ox] = m;
      }
    }
  }
  return out;
}

ScanBranchImpl::ScanBranchImpl(int frames, int beams) {
  conv1 = register_module("conv1", torch::nn::Conv1d(torch::nn::Conv1dOptions(frames, 32, 5).stride(2)));
  conv2 = register_module("conv2", torch::nn::Conv1d(torch::nn::Conv1dOptions(32, 32, 3).stride(2)));
  const int l1 = (beams - 5) / 2 + 1, l2 = (l1 - 3) / 2 + 1;
  fc = register_module("fc", torch::nn::Linear(32 * l2, 256));
}

torch::Tensor ScanBranchImpl::forward(const torch::Tensor& scan) {
  torch::Tensor x;
  {
    // A batch of one is convolved by libtorch's own im2col + BLAS GEMM
    // (larger ones by oneDNN).
    std::unique_lock<std::mutex> lock;
    if (scan.size(0) < 2) lock = blas_lock();
    x = torch::relu(conv1(scan));
    x = torch::relu(conv2(x));
  }
  return torch::relu(locked_linear(fc, x.flatten(1)));
}

int MapBranchImpl::pooled(int cells) {
  // 3x3 stride-2 'SAME' pooling: ceil(n / 2), three times (250 -> 125 -> 63 -> 32).
  int n = cells;
  for (int k = 0; k < 3; ++k) n = (n + 1) / 2;
  return n;
}

MapBranchImpl::MapBranchImpl(int channels, int cells_) : cells(cells_) {
  auto conv = [](int in, int out) { return torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 7).padding(3)); };
  conv1 = register_module("conv1", conv(channels, 8));
  conv2 = register_module("conv2", conv(8, 12));
  conv3 = register_module("conv3", conv(12, 20));
  const int p = pooled(cells);
  fc = register_module("fc", torch::nn::Linear(20 * p * p, 128));
}

torch::Tensor MapBranchImpl::forward(const torch::Tensor& map) {
  if (!torch::GradMode::is_enabled() && map.dim() == 4 && map.scalar_type() == torch::kFloat32 &&
      map.size(1) <= 2 && map.size(2) == cells && map.size(3) == cells &&
      4 * torch::count_nonzero(map).item<int64_t>() <= map.numel())
    return forward_after_first(first_layer_scattered(map));
  return forward_after_first(conv1(map));
}

torch::Tensor MapBranchImpl::first_layer_scattered(const torch::Tensor& map) {
  const auto in = map.contiguous(), w = conv1->weight.contiguous(), bias = conv1->bias.contiguous();
  const int64_t N = in.size(0), ci = in.size(1), co = w.size(0), n = cells, per = n * n;
  auto out = torch::empty({N, co, n, n});
  const float* src = in.data_ptr<float>();
  const float* wp = w.data_ptr<float>();
  const float* bp = bias.data_ptr<float>();
  float* dst = out.data_ptr<float>();
  for (int64_t k = 0; k < N; ++k) {
    for (int64_t o = 0; o < co; ++o) std::fill_n(dst + (k * co + o) * per, per, bp[o]);
    // Every non-zero input cell adds its value times the kernel, mirrored,
    // to the 7 x 7 outputs it reaches; cells in index order.
    for (int64_t c = 0; c < ci; ++c)
      for (int64_t cell = 0; cell < per; ++cell) {
        const float v = src[(k * ci + c) * per + cell];
        if (v == 0.0f) continue;
        const int64_t r = cell / n, col = cell % n;
        for (int64_t o = 0; o < co; ++o) {
          float* plane = dst + (k * co + o) * per;
          const float* kern = wp + (o * ci + c) * 49;
          for (int64_t ky = 0; ky < 7; ++ky) {
            const int64_t y = r - ky + 3;
            if (y < 0 || y >= n) continue;
            for (int64_t kx = 0; kx < 7; ++kx) {
              const int64_t x = col - kx + 3;
              if (x >= 0 && x < n) plane[y * n + x] += v * kern[ky * 7 + kx];
            }
          }
        }
      }
  }
  return out;
}

torch::Tensor MapBranchImpl::forward_after_first(const torch::Tensor& first) {
  auto x = max_pool_3x3s2(torch::relu(first), 1);
  x = max_pool_3x3s2(torch::relu(conv2(x)), 1);
  x = max_pool_3x3s2(torch::relu(conv3(x)), 1);
  return torch::relu(locked_linear(fc, x.flatten(1)));
}

namespace {

// Rows [a, b) of the input a 7x7 'SAME' convolution needs for output rows
// [a, b), clipped to [0, n), and the zero padding that replaces the clipped
// part.
struct Span {
  int64_t lo, hi, pad_lo, pad_hi;
};
Span conv_input(int64_t a, int64_t b, int64_t n) {
  const int64_t lo = a - 3, hi = b + 3;
  return {std::max<int64_t>(lo, 0), std::min(hi, n), std::max<int64_t>(0, -lo), std::max<int64_t>(0, hi - n)};
}
// Output rows of a 3x3/2 pool (padding 1) that see input rows [a, b).
std::pair<int64_t, int64_t> pool_output(int64_t a, int64_t b, int64_t n_out) {
  return {std::max<int64_t>(0, a / 2), std::min(n_out, b / 2 + 1)};
}
// Input rows that pool output rows [a, b) read: [2a - 1, 2b), clipped.
Span pool_input(int64_t a, int64_t b, int64_t n) {
  const int64_t lo = 2 * a - 1, hi = 2 * b;
  return {std::max<int64_t>(lo, 0), std::min(hi, n), std::max<int64_t>(0, -lo), std::max<int64_t>(0, hi - n)};
}

// Layer input on rows [r.lo, r.hi) x cols [c.lo, c.hi): the background
// there, with the window's values pasted over their part.
torch::Tensor assemble(const torch::Tensor& bg, const torch::Tensor& win, int64_t wr0, int64_t wc0, const Span& r,
                       const Span& c, int64_t batch) {
  auto x = bg.slice(2, r.lo, r.hi).slice(3, c.lo, c.hi).expand({batch, -1, -1, -1});
  const int64_t a0 = wr0 - r.lo, b0 = wc0 - c.lo;
  if (win.size(2) == x.size(2) && win.size(3) == x.size(3) && a0 == 0 && b0 == 0) return win;
  // cat along rows then columns keeps this differentiable without in-place writes.
  auto mid = torch::cat({x.slice(2, a0, a0 + win.size(2)).slice(3, 0, b0), win,
                         x.slice(2, a0, a0 + win.size(2)).slice(3, b0 + win.size(3), x.size(3))},
                        3);
  return torch::cat({x.slice(2, 0, a0), mid, x.slice(2, a0 + win.size(2), x.size(2))}, 2);
}

}  // namespace

const MapBranchImpl::Background& MapBranchImpl::background() {
  int64_t version = 0;
  for (const auto& p : parameters()) version += p._version();
  const bool grad = torch::GradMode::is_enabled();
  if (!grad && bg_.version == version && !bg_.act.empty()) return bg_;
  Background b;
  auto x = torch::zeros({1, conv1->options.in_channels(), cells, cells});
  x = max_pool_3x3s2(torch::relu(conv1(x)), 1);
  b.act.push_back(x);
  x = max_pool_3x3s2(torch::relu(conv2(x)), 1);
  b.act.push_back(x);
  x = max_pool_3x3s2(torch::relu(conv3(x)), 1);
  b.act.push_back(x);
  b.fc_out = locked_linear(fc, x.flatten(1));
  b.version = grad ? -1 : version;
  bg_ = std::move(b);
  return bg_;
}

torch::Tensor MapBranchImpl::forward(const MapWindow& w) {
  if (w.sparse) return forward_sparse(*w.sparse);
  const int64_t batch = w.crop.size(0);
  if (w.crop.size(2) == cells && w.crop.size(3) == cells) return forward(w.crop);  // dense
  const Background& bg = background();
  if (w.empty()) return torch::relu(bg.fc_out).expand({batch, -1});
  namespace F = torch::nn::functional;
  torch::Tensor x = w.crop;  // layer input on rows [r0, r1) x cols [c0, c1)
  int64_t r0 = w.r0, r1 = w.r0 + w.crop.size(2), c0 = w.c0, c1 = w.c0 + w.crop.size(3), n = cells;
  torch::Tensor in_bg = torch::zeros({1, x.size(1), n, n});
  torch::nn::Conv2d convs[3] = {conv1, conv2, conv3};
  for (int layer = 0; layer < 3; ++layer) {
    // Convolution output rows that can differ: the window grown by 3.
    const int64_t a = std::max<int64_t>(0, r0 - 3), b = std::min(n, r1 + 3);
    const int64_t ac = std::max<int64_t>(0, c0 - 3), bc = std::min(n, c1 + 3);
    // Pool output rows that see those, and the conv rows those pools read.
    const int64_t n_out = (n + 1) / 2;
    const auto [pa, pb] = pool_output(a, b, n_out);
    const auto [pc, pd] = pool_output(ac, bc, n_out);
    const Span pr = pool_input(pa, pb, n), pcs = pool_input(pc, pd, n);
    // Conv outputs needed: rows [pr.lo, pr.hi); their inputs:
    const Span cr = conv_input(pr.lo, pr.hi, n), cc = conv_input(pcs.lo, pcs.hi, n);
    auto inp = assemble(in_bg, x, r0, c0, cr, cc, batch);
    inp = F::pad(inp, F::PadFuncOptions({cc.pad_lo, cc.pad_hi, cr.pad_lo, cr.pad_hi}));
    auto conv = convs[layer];
    auto y = torch::relu(F::conv2d(inp, conv->weight, F::Conv2dFuncOptions().bias(conv->bias)));
    // Pool with -inf padding where the pool window leaves the map.
    y = F::pad(y, F::PadFuncOptions({pcs.pad_lo, pcs.pad_hi, pr.pad_lo, pr.pad_hi}).value(-INFINITY));
    x = max_pool_3x3s2(y, 0);
    r0 = pa; r1 = pb; c0 = pc; c1 = pd; n = n_out;
    in_bg = bg.act[static_cast<std::size_t>(layer)];
  }
  // FC over the full flattened map = FC(empty) + W[:, window] (x - empty)[window].
  const int64_t C = x.size(1);
  auto delta = (x - in_bg.slice(2, r0, r1).slice(3, c0, c1)).flatten(1);  // [N, C*h*w]
  auto ch = torch::arange(C, torch::kLong).view({C, 1, 1}) * (n * n);
  auto rr = torch::arange(r0, r1, torch::kLong).view({1, -1, 1}) * n;
  auto cc = torch::arange(c0, c1, torch::kLong).view({1, 1, -1});
  auto idx = (ch + rr + cc).flatten();
  auto wsub = fc->weight.index_select(1, idx);  // [128, C*h*w]
  return torch::relu(bg.fc_out + locked_linear(delta, wsub, torch::Tensor()));
}

ActorCriticImpl::ActorCriticImpl(const NetConfig& c) : cfg(c) {
  actor_scan = register_module("actor_scan", ScanBranch(c.frames, c.beams));
  critic_scan = register_module("critic_scan", ScanBranch(c.frames, c.beams));
  const int in = 256 + (c.has_map() ? 128 : 0) + 4;
  if (c.has_map()) {
    actor_map = register_module("actor_map", MapBranch(c.map_channels, c.map_cells));
    critic_map = register_module("critic_map", MapBranch(c.map_channels, c.map_cells));
  }
  actor_fc = register_module("actor_fc", torch::nn::Linear(in, 128));
  actor_out = register_module("actor_out", torch::nn::Linear(128, 2));
  critic_fc = register_module("critic_fc", torch::nn::Linear(in, 128));
  critic_out = register_module("critic_out", torch::nn::Linear(128, 1));
  log_std = register_parameter("log_std", torch::full({2}, c.init_log_std));
  // Small initial actor output: the first policy is near (v, w) = (0.5, 0).
  {
    torch::NoGradGuard ng;
    actor_out->weight.mul_(0.1);
    actor_out->bias.zero_();
  }
}

torch::Tensor ActorCriticImpl::features(ScanBranch& scan, MapBranch& map, const torch::Tensor& vec,
                                        const MapWindow& m) {
  const int ss = cfg.frames * cfg.beams;
  auto s = vec.slice(1, 0, ss).reshape({vec.size(0), cfg.frames, cfg.beams});
  auto other = vec.slice(1, ss, ss + 4);
  auto f = scan(s);
  if (cfg.has_map()) return torch::cat({f, map->forward(m), other}, 1);
  return torch::cat({f, other}, 1);
}

torch::Tensor ActorCriticImpl::mean(const torch::Tensor& vec, const MapWindow& map) {
  auto a = torch::relu(locked_linear(actor_fc, features(actor_scan, actor_map, vec, map)));
  auto o = locked_linear(actor_out, a);
  return torch::stack({torch::sigmoid(o.select(1, 0)), torch::tanh(o.select(1, 1))}, 1);
}

void ActorCriticImpl::prepare_inference() {
  if (cfg.has_map()) actor_map->prepare();
}

ActorCriticImpl::Output ActorCriticImpl::forward(const torch::Tensor& vec, const MapWindow& map) {
  return {mean(vec, map), value(vec, map)};
}

torch::Tensor ActorCriticImpl::value(const torch::Tensor& vec, const MapWindow& map) {
  auto c = torch::relu(locked_linear(critic_fc, features(critic_scan, critic_map, vec, map)));
  return locked_linear(critic_out, c).squeeze(1);
}

void ActorCriticImpl::init_from_local(ActorCriticImpl& local) {
  torch::NoGradGuard ng;
  auto copy_module = [](torch::nn::Module& dst, torch::nn::Module& src) {
    auto sp = src.named_parameters();
    for (auto& p : dst.named_parameters()) p.value().copy_(sp[p.key()]);
  };
  copy_module(*actor_scan, *local.actor_scan);
  copy_module(*critic_scan, *local.critic_scan);
  copy_module(*actor_out, *local.actor_out);
  copy_module(*critic_out, *local.critic_out);
  log_std.copy_(local.log_std);
  // First FC: [scan 256 | map 128 | other 4] from local's [scan 256 | other 4].
  for (auto [dst, src] : {std::pair{actor_fc, local.actor_fc}, std::pair{critic_fc, local.critic_fc}}) {
    dst->weight.zero_();
    dst->weight.slice(1, 0, 256).copy_(src->weight.slice(1, 0, 256));
    const int64_t in = dst->weight.size(1);
    dst->weight.slice(1, in - 4, in).copy_(src->weight.slice(1, 256, 260));
    dst->bias.copy_(src->bias);
  }
}

MapWindow make_window(std::span<const SparseMap> maps, int cells, int channels, bool crop) {
  auto b = std::make_shared<SparseMapBatch>();
  b->cells = cells;
  b->channels = channels;
  b->n = static_cast<int64_t>(maps.size());
  std::size_t total = 0;
  for (const auto& m : maps) total += m.entries.size();
  b->begin.reserve(maps.size() + 1);
  b->index.reserve(total);
  b->value.reserve(total);
  const std::uint32_t lim = static_cast<std::uint32_t>(channels) * static_cast<std::uint32_t>(cells) * static_cast<std::uint32_t>(cells);
  for (const auto& m : maps) {
    for (const auto& [idx, v] : m.entries)
      if (idx < lim) {
        b->index.push_back(idx);
        b->value.push_back(v);
      }
    b->begin.push_back(static_cast<int64_t>(b->index.size()));
  }
  if (!crop) return {b->dense(), 0, 0, nullptr};
  MapWindow w;
  w.sparse = std::move(b);
  return w;
}

torch::Tensor SparseMapBatch::dense() const {
  auto t = torch::zeros({n, channels, cells, cells});
  float* d = t.data_ptr<float>();
  const int64_t per = int64_t{channels} * cells * cells;
  for (int64_t k = 0; k < n; ++k)
    for (int64_t e = begin[static_cast<std::size_t>(k)]; e < begin[static_cast<std::size_t>(k + 1)]; ++e)
      d[k * per + index[static_cast<std::size_t>(e)]] = value[static_cast<std::size_t>(e)];
  return t;
}

MapWindow make_crop(std::span<const SparseMap> maps, int cells, int channels) {
  const bool crop = true;
  const auto n = static_cast<int64_t>(maps.size());
  const int64_t C = channels;
  int64_t r0 = cells, r1 = 0, c0 = cells, c1 = 0;
  const std::uint32_t per = static_cast<std::uint32_t>(cells) * static_cast<std::uint32_t>(cells);
  for (const auto& m : maps)
    for (const auto& [idx, v] : m.entries) {
      const int64_t rc = idx % per, r = rc / cells, c = rc % cells;
      r0 = std::min(r0, r); r1 = std::max(r1, r + 1);
      c0 = std::min(c0, c); c1 = std::max(c1, c + 1);
    }
  if (r1 <= r0) r0 = c0 = 0, r1 = c1 = 1;  // all empty: any 1-cell window
  // A window over half the map saves little: evaluate densely.
  if (!crop || 2 * (r1 - r0) * (c1 - c0) > int64_t{cells} * cells) r0 = c0 = 0, r1 = c1 = cells;
  const int64_t h = r1 - r0, w = c1 - c0;
  auto t = torch::zeros({n, C, h, w});
  float* d = t.data_ptr<float>();
  for (int64_t k = 0; k < n; ++k)
    for (const auto& [idx, v] : maps[static_cast<std::size_t>(k)].entries) {
      const int64_t ch = idx / per, rc = idx % per, r = rc / cells - r0, c = rc % cells - c0;
      if (ch < C) d[((k * C + ch) * h + r) * w + c] = v;
    }
  return {t, r0, c0, nullptr};
}

torch::Tensor gaussian_log_prob(const torch::Tensor& mean, const torch::Tensor& log_std, const torch::Tensor& a) {
  const double log_sqrt_2pi = 0.91893853320467274178;
  auto z = (a - mean) * torch::exp(-log_std);
  return (-0.5 * z * z - log_std - log_sqrt_2pi).sum(1);
}

torch::Tensor imitation_nll(const torch::Tensor& mean, const torch::Tensor& log_std, const torch::Tensor& label,
                            bool fit_std) {
  return -gaussian_log_prob(mean, fit_std ? log_std : log_std.detach(), label);
}

}  // namespace mnav::policies
