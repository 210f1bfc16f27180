#include "network.hpp"

namespace mnav::policies {

namespace F = torch::nn::functional;

ScanBranchImpl::ScanBranchImpl(int frames, int beams) {
  conv1 = register_module("conv1", torch::nn::Conv1d(torch::nn::Conv1dOptions(frames, 32, 5).stride(2)));
  conv2 = register_module("conv2", torch::nn::Conv1d(torch::nn::Conv1dOptions(32, 32, 3).stride(2)));
  const int l1 = (beams - 5) / 2 + 1, l2 = (l1 - 3) / 2 + 1;
  fc = register_module("fc", torch::nn::Linear(32 * l2, 256));
}

torch::Tensor ScanBranchImpl::forward(const torch::Tensor& scan) {
  auto x = torch::relu(conv1(scan));
  x = torch::relu(conv2(x));
  return torch::relu(fc(x.flatten(1)));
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
  const auto pool = F::MaxPool2dFuncOptions(3).stride(2).padding(1);
  auto x = F::max_pool2d(torch::relu(conv1(map)), pool);
  x = F::max_pool2d(torch::relu(conv2(x)), pool);
  x = F::max_pool2d(torch::relu(conv3(x)), pool);
  return torch::relu(fc(x.flatten(1)));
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
                                        const torch::Tensor& m) {
  const int ss = cfg.frames * cfg.beams;
  auto s = vec.slice(1, 0, ss).reshape({vec.size(0), cfg.frames, cfg.beams});
  auto other = vec.slice(1, ss, ss + 4);
  auto f = scan(s);
  if (cfg.has_map()) return torch::cat({f, map(m), other}, 1);
  return torch::cat({f, other}, 1);
}

ActorCriticImpl::Output ActorCriticImpl::forward(const torch::Tensor& vec, const torch::Tensor& map) {
  auto a = torch::relu(actor_fc(features(actor_scan, actor_map, vec, map)));
  auto o = actor_out(a);
  auto mean = torch::stack({torch::sigmoid(o.select(1, 0)), torch::tanh(o.select(1, 1))}, 1);
  return {mean, value(vec, map)};
}

torch::Tensor ActorCriticImpl::value(const torch::Tensor& vec, const torch::Tensor& map) {
  auto c = torch::relu(critic_fc(features(critic_scan, critic_map, vec, map)));
  return critic_out(c).squeeze(1);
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

torch::Tensor gaussian_log_prob(const torch::Tensor& mean, const torch::Tensor& log_std, const torch::Tensor& a) {
  const double log_sqrt_2pi = 0.91893853320467274178;
  auto z = (a - mean) * torch::exp(-log_std);
  return (-0.5 * z * z - log_std - log_sqrt_2pi).sum(1);
}

}  // namespace mnav::policies
