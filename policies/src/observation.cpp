#include "observation.hpp"

#include <algorithm>
#include <cmath>

#include <malloc.h>

namespace mnav::policies {

void tune_allocator() {
  static const bool done = [] {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's maximum on 64-bit
    mallopt(M_MMAP_MAX, 0);               // and above it: the heap too (training batches exceed 32 MB)
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    mallopt(M_TOP_PAD, 64 << 20);
    return true;
  }();
  (void)done;
}

namespace {
maps::MapConfig with_frame(const ObsSpec& s) {
  maps::MapConfig c = s.map;
  c.frame = s.map_encoder == "global-map" ? maps::MapFrame::Global : maps::MapFrame::Local;
  return c;
}
}  // namespace

ObservationBuilder::ObservationBuilder(const ObsSpec& spec) : spec_(spec), laser_(spec.laser) {
  if (spec_.use_map) encoder_.emplace(with_frame(spec_));
}

void ObservationBuilder::reset(const Scene& scene, std::span<const AgentId> agents) {
  laser_.reset(scene, agents);
  if (encoder_) encoder_->reset(scene);
}

void ObservationBuilder::build(const Scene& scene, std::span<const AgentId> agents, std::span<float> vec,
                               std::vector<SparseMap>* maps) {
  const std::size_t n = agents.size(), ss = spec_.scan_size(), vs = spec_.vec_size();
  scan_.resize(n * ss);
  laser_.observe(scene, agents, scan_);
  for (std::size_t k = 0; k < n; ++k) {
    const AgentId i = agents[k];
    float* row = vec.data() + k * vs;
    std::copy_n(scan_.data() + k * ss, ss, row);
    const Vec2 d = scene.goal(i) - scene.position(i);
    row[ss + 0] = static_cast<float>(norm(d));
    row[ss + 1] = static_cast<float>(wrap_angle(std::atan2(d.y, d.x) - scene.theta()[i]));
    row[ss + 2] = static_cast<float>(scene.v()[i]);
    row[ss + 3] = static_cast<float>(scene.w()[i]);
  }
  if (encoder_ && maps) {
    maps->resize(n);
    encoder_->encode(scene, agents, *maps);
  }
}

void RunningNorm::update(std::span<const float> rows, std::size_t width) {
  const std::size_t n = rows.size() / width;
  if (n == 0) return;
  // Batch moments in double, then Chan's combination with the running ones.
  std::vector<double> bm(width, 0.0), bv(width, 0.0);
  for (std::size_t r = 0; r < n; ++r)
    for (std::size_t c = 0; c < width; ++c) bm[c] += rows[r * width + c];
  for (auto& m : bm) m /= static_cast<double>(n);
  for (std::size_t r = 0; r < n; ++r)
    for (std::size_t c = 0; c < width; ++c) {
      const double d = rows[r * width + c] - bm[c];
      bv[c] += d * d;
    }
  for (auto& v : bv) v /= static_cast<double>(n);
  const double na = count, nb = static_cast<double>(n), tot = na + nb;
  for (std::size_t c = 0; c < width; ++c) {
    const double delta = bm[c] - mean[c];
    const double m2 = var[c] * na + bv[c] * nb + delta * delta * na * nb / tot;
    mean[c] += delta * nb / tot;
    var[c] = m2 / tot;
  }
  count = tot;
}

void RunningNorm::apply(std::span<float> rows, std::size_t width) const {
  const std::size_t n = rows.size() / width;
  std::vector<float> m(width), s(width);
  for (std::size_t c = 0; c < width; ++c) {
    m[c] = static_cast<float>(mean[c]);
    s[c] = static_cast<float>(1.0 / std::sqrt(var[c] + 1e-8));
  }
  for (std::size_t r = 0; r < n; ++r)
    for (std::size_t c = 0; c < width; ++c) {
      float& x = rows[r * width + c];
      x = std::clamp((x - m[c]) * s[c], -5.0f, 5.0f);
    }
}

}  // namespace mnav::policies
