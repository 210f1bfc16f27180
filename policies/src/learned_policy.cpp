// The `local-drl` and `deepmnavigate` policy entries: load weights, then one
// batched forward per step for every agent of the group.
#include <torch/torch.h>

#include <dlfcn.h>

#include <filesystem>
#include <algorithm>
#include <memory>
#include <mutex>
#include <optional>

#include "mnav/core/error.hpp"
#include "mnav/core/parallel.hpp"
#include "mnav/core/policy.hpp"
#include "mnav/core/rng.hpp"
#include "mnav/maps/maps.hpp"
#include "mnav/policies/observer.hpp"
#include "mnav/policies/policies.hpp"
#include "mnav/policies/policy_network.hpp"
#include "assist.hpp"
#include "observation.hpp"
#include "weights.hpp"

#ifndef MNAV_SOURCE_MODELS_DIR
#define MNAV_SOURCE_MODELS_DIR ""
#endif
#ifndef MNAV_INSTALL_MODELS_DIR
#define MNAV_INSTALL_MODELS_DIR ""
#endif
#ifndef MNAV_LIB_TO_MODELS
#define MNAV_LIB_TO_MODELS ""
#endif

namespace mnav::policies {

std::string default_weights(const std::string& network) {
  namespace fs = std::filesystem;
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("MNAV_MODELS_DIR")) dirs.emplace_back(env);
  // Beside the library this code was loaded from, so an installed tree
  // finds its own models wherever it was installed or moved to.
  Dl_info info{};
  if (*MNAV_LIB_TO_MODELS && dladdr(reinterpret_cast<void*>(&default_weights), &info) && info.dli_fname)
    dirs.push_back((fs::path(info.dli_fname).parent_path() / MNAV_LIB_TO_MODELS).lexically_normal().string());
  dirs.emplace_back(MNAV_INSTALL_MODELS_DIR);
  dirs.emplace_back(MNAV_SOURCE_MODELS_DIR);
  for (const auto& d : dirs) {
    if (d.empty()) continue;
    const fs::path p = fs::path(d) / network / "model.pt";
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p.string();
  }
  return "";
}

std::mutex& forward_mutex() {
  static std::mutex m;
  return m;
}

LoadedWeights load_plugin_weights(const std::string& network, const Params& p) {
  std::string file = p.get_string("weights");
  if (file.empty()) file = default_weights(network);
  if (file.empty())
    throw Error("", "params.weights",
                "no weights given and no shipped " + network + " model found (set weights=FILE.pt or MNAV_MODELS_DIR)");
  tune_allocator();
  LoadedWeights w;
  {
    // Building and loading the network under the forward lock too: it is
    // libtorch's shared state (its allocator and deserialiser), and with
    // concurrent loads ThreadSanitizer reported races inside libtorch that
    // it cannot see the synchronisation of (libtorch is not instrumented).
    // A load is once per policy, so the lock costs nothing measurable.
    std::lock_guard<std::mutex> lock(forward_mutex());
    w = load_weights(file, network);
  }
  w.file = file;
  // The guide: as the network was trained (`model`: its sidecar's), on
  // with this plugin's clearance and lane (`roadmap`), or off (also with
  // assist=none).
  AssistConfig::from_params(p).apply_guide(w.meta.obs);
  // The sensor and the map encoder: as the network was trained (`model`:
  // its sidecar's) or another registry entry that gives the same shape.
  ObsSpec& o = w.meta.obs;
  const std::string sidecar = sidecar_path(file);
  std::string laser_file = sidecar, laser_prefix = "obs.", map_file = sidecar, map_prefix = "obs.";
  if (const std::string l = p.get_string("laser"); l != "model") {
    o.laser_sensor = l;
    laser_file.clear();
    laser_prefix = "params.";
  }
  if (const std::string m = p.get_string("map"); m != "model") {
    if (!o.use_map) throw Error("", "params.map", network + " has no map");
    map_file.clear();
    map_prefix = "params.";
    const bool to_builtin = m == "global-map" || m == "local-map";
    if (to_builtin && !o.builtin_map())
      throw Error("", "params.map",
                  "the model reads the map of encoder '" + o.map_encoder + "'; only a plugin encoder can replace it");
    if (!to_builtin) {
      // The model's map parameters, as text, for the encoder that declares them.
      const std::map<std::string, std::string> from = o.builtin_map() ? builtin_map_params(o) : o.map_params;
      if (o.builtin_map()) o.plugin_channels = static_cast<std::uint32_t>(o.map_channels());
      const Registries* given = p.registries();
      const Registries& reg = given && given->maps.contains(m) ? *given : builtin_sensing_registries();
      if (!reg.maps.contains(m) && given) given->maps.at(m, "params.map");  // the error lists the given ones
      const auto& entry = reg.maps.at(m, "params.map");
      o.map_params.clear();
      for (const auto& spec : entry.params)
        if (auto it = from.find(spec.name); it != from.end()) o.map_params.insert(*it);
    }
    o.map_encoder = m;
  }
  make_laser(o, p.registries(), laser_file, laser_prefix);
  if (o.use_map) make_map_encoder(o, p.registries(), map_file, map_prefix);
  return w;
}

namespace {



class LearnedPolicy final : public Policy {
 public:
  LearnedPolicy(const std::string& network, const Params& p)
      : stochastic_(p.get_bool("stochastic")),
        noise_(p.get_double("noise")),
        assist_config_(AssistConfig::from_params(p)),
        torch_threads_(static_cast<int>(p.get_int("torch_threads"))),
        registries_(p.registries()) {
    w_ = load_plugin_weights(network, p);
    assist_.emplace(assist_config_, w_.meta.obs.laser);
  }

  std::vector<std::pair<std::string, std::string>> provenance() const override {
    return {{"weights", w_.file}, {"weights_sha256", weights_sha256(w_.file)}};
  }

  void reset(const Scene& scene, std::span<const AgentId> agents, std::uint64_t seed) override {
    obs_ = std::make_unique<ObservationBuilder>(w_.meta.obs, registries_);
    obs_->reset(scene, agents);
    rng_ = Rng(seed, 11);
    assist_->reset(scene.num_agents());
  }

  void on_change(const Scene& scene, std::span<const AgentId> agents, const SceneChange& c) override {
    if (!obs_) return;  // not reset yet
    obs_->on_change(scene, agents, c);
    if (c.kind != SceneChange::Kind::Left) assist_->forget(c.agent);
  }

  void act(const StepContext& ctx, std::span<const AgentId> agents, std::span<Action> actions) override {
    const Scene& s = ctx.scene;
    active_.clear();
    std::vector<std::size_t> slot;
    for (std::size_t k = 0; k < agents.size(); ++k) {
      actions[k] = {};
      if (s.status(agents[k]) == AgentStatus::Active) {
        active_.push_back(agents[k]);
        slot.push_back(k);
      }
    }
    if (active_.empty()) return;
    const std::size_t n = active_.size(), vs = w_.meta.obs.vec_size();
    vec_.resize(n * vs);
    obs_->build(s, active_, vec_, w_.meta.obs.use_map ? &maps_ : nullptr, &ctx.pool);
    const std::size_t beams = w_.meta.obs.laser.beams, newest = w_.meta.obs.scan_size() - beams;
    const bool frames = assist_->needs_frame();
    if (frames) frames_.resize(n * beams);
    // The newest raw frames kept for the additions, then the rows
    // normalised, row by row (the same floats however the rows are split).
    const auto normalise = [&](std::size_t b, std::size_t e) {
      if (frames)
        for (std::size_t k = b; k < e; ++k)
          std::copy_n(vec_.data() + k * vs + newest, beams, frames_.data() + k * beams);
      w_.meta.norm.apply(std::span<float>(vec_).subspan(b * vs, (e - b) * vs), vs);
    };
    if (ctx.pool.size() > 1 && n > kFinishGrain) ctx.pool.parallel_for(n, kFinishGrain, normalise);
    else normalise(0, n);
    forward_chunks(ctx.pool, n, vs);
    const float* m = mean_.data();
    torch::Tensor std_dev;
    {
      torch::NoGradGuard ng;
      std_dev = torch::exp(w_.net->log_std).contiguous();
    }
    const float* sd = std_dev.data_ptr<float>();
    // The sampled commands in agent order, from the policy's one stream;
    // then the run-time additions, each agent's its own, on the threads.
    cmd_.resize(2 * n);
    for (std::size_t k = 0; k < n; ++k) {
      double v = m[2 * k], w = m[2 * k + 1];
      if (stochastic_) {
        v += noise_ * sd[0] * rng_.normal();
        w += noise_ * sd[1] * rng_.normal();
      }
      cmd_[2 * k] = v;
      cmd_[2 * k + 1] = w;
    }
    assist_->reserve(s.num_agents());
    const auto finish = [&](std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k) {
        const AgentParams& p = s.params(active_[k]);
        const Action a = Action::unicycle(std::clamp(cmd_[2 * k], 0.0, 1.0) * p.max_speed,
                                          std::clamp(cmd_[2 * k + 1], -1.0, 1.0) * p.max_angular);
        const std::span<const float> frame = frames ? std::span<const float>{frames_.data() + k * beams, beams}
                                                    : std::span<const float>{};
        actions[slot[k]] = assist_->apply(s, active_[k], frame, a);  // the run-time additions
      }
    };
    if (ctx.pool.size() > 1 && n > kFinishGrain) ctx.pool.parallel_for(n, kFinishGrain, finish);
    else finish(0, n);
  }

 private:
  // The network's mean for the n agents of vec_ (and maps_) into mean_.
  // The batch is cut into chunks of kChunk agents, in agent order, that are
  // evaluated on the pool's threads: a chunk's result depends on its
  // agents alone, never on which thread ran it, so the actions are the
  // same at any thread count. Only the BLAS calls take turns (blas_lock).
  void forward_chunks(ThreadPool& pool, std::size_t n, std::size_t vs) {
    static constexpr std::size_t kChunk = 64;
    mean_.resize(2 * n);
    const std::size_t chunks = (n + kChunk - 1) / kChunk;
    const bool map = w_.meta.obs.use_map;
    const int cells = static_cast<int>(w_.meta.obs.map.cells), channels = w_.meta.obs.map_channels();
    if (chunks > 1) w_.net->prepare_inference();  // the caches the chunks then only read
    auto run = [&](std::size_t c) {
      const std::size_t a = c * kChunk, b = std::min(n, a + kChunk);
      // Intra-op threads are a per-thread setting of OpenMP's.
      if (torch::get_num_threads() != torch_threads_) torch::set_num_threads(torch_threads_);
      torch::NoGradGuard ng;
      auto vec = torch::from_blob(vec_.data() + a * vs, {static_cast<int64_t>(b - a), static_cast<int64_t>(vs)},
                                  torch::kFloat32);
      MapWindow window;
      if (map) window = make_window(std::span<const SparseMap>(maps_).subspan(a, b - a), cells, channels);
      const torch::Tensor mean = w_.net->mean(vec, window).contiguous();
      std::copy_n(mean.data_ptr<float>(), 2 * (b - a), mean_.data() + 2 * a);
    };
    if (chunks <= 1 || pool.size() <= 1) {
      for (std::size_t c = 0; c < chunks; ++c) run(c);
      return;
    }
    // One chunk at a time to whichever thread is free: a thread the
    // machine slows down takes fewer.
    pool.parallel_for(chunks, 1, [&](std::size_t lo, std::size_t) { run(lo); });
  }

  static constexpr std::size_t kFinishGrain = 64;  // agents per range of the additions
  LoadedWeights w_;
  std::vector<float> mean_;
  std::vector<double> cmd_;  // (2 n) the sampled commands, before the additions
  bool stochastic_;
  double noise_;
  AssistConfig assist_config_;
  std::optional<Assist> assist_;
  int torch_threads_;
  const Registries* registries_;  // where the sensor and map encoder are looked up (outlives the policy)
  std::vector<float> frames_;
  std::unique_ptr<ObservationBuilder> obs_;
  Rng rng_;
  std::vector<AgentId> active_;
  std::vector<float> vec_;
  std::vector<SparseMap> maps_;
};

// deepmnavigate runs with the guide by default (its global part: the path
// the paper's global map implies, docs/learning.md "Guide"); local-drl, the
// local-only policy of Long et al., as its weights were trained (none).
}  // namespace

std::vector<ParamSpec> learned_params(const std::string& guide) {
  std::vector<ParamSpec> out = {ParamSpec::text("weights", "", {}, "weights file (model.pt with its model.json); default: the shipped model"),
          ParamSpec::boolean("stochastic", true,
                             "sample actions from the trained Gaussian policy (seeded by the episode seed); "
                             "false: its mean"),
          ParamSpec::real("noise", 1.0, 0.0, 4.0, "",
                          "when sampling: multiple of the trained standard deviation (1 = the trained policy)"),
          ParamSpec::text("laser", "model", {},
                          "sensor (registry name) for the scans; model: the one the weights were trained with; "
                          "another must give frames x beams ranges / max range, oldest frame first"),
          ParamSpec::text("map", "model", {},
                          "deepmnavigate: map encoder (registry name); model: the one the weights were trained "
                          "with; another must give the same cells and channels (a plugin encoder gets the model's "
                          "map parameters it declares)"),
          ParamSpec::integer("torch_threads", 1, 1, 64,
                             "libtorch intra-op threads (results are bit-identical only at a fixed value)")};
  const auto extra = assist_params(guide);  // the run-time additions
  out.insert(out.begin() + 3, extra.begin(), extra.end());
  return out;
}

void register_policies(Registries& r) {
  r.policies.add({"local-drl", "Long et al. 2018: laser + goal + velocity, PPO-trained (libtorch)",
                  learned_params("model"),
                  [](const Params& p) -> std::unique_ptr<Policy> {
                    return std::make_unique<LearnedPolicy>("local-drl", p);
                  }});
  r.policies.add({"deepmnavigate", "DeepMNavigate: local-drl + motion-information map CNN + global guide (libtorch)",
                  learned_params("roadmap"), [](const Params& p) -> std::unique_ptr<Policy> {
                    return std::make_unique<LearnedPolicy>("deepmnavigate", p);
                  }});
}

// ---- Observer (mnav/policies/observer.hpp): here rather than in a file of
// its own, to keep libtorch's headers in few translation units. ----------

struct Observer::Impl {
  ObsSpec spec;
  RunningNorm norm;
  std::unique_ptr<ObservationBuilder> builder;
  std::vector<SparseMap> sparse;
  const Registries* registries = nullptr;
};

Observer::Observer(const std::string& network, const std::map<std::string, std::string>& params,
                   const Registries* registries)
    : impl_(std::make_unique<Impl>()) {
  if (network != "local-drl" && network != "deepmnavigate")
    throw Error("", "network", "unknown learned network '" + network + "' (local-drl, deepmnavigate)");
  // The plugin's parameters and defaults (deepmnavigate: the guide on).
  Params p = Params::resolve(learned_params(network == "deepmnavigate" ? "roadmap" : "model"), params, "params.");
  p.set_registries(registries);
  LoadedWeights w = load_plugin_weights(network, p);
  impl_->registries = registries;
  impl_->spec = w.meta.obs;
  impl_->norm = w.meta.norm;
  impl_->builder = std::make_unique<ObservationBuilder>(impl_->spec, registries);
}

Observer::~Observer() = default;
Observer::Observer(Observer&&) noexcept = default;
Observer& Observer::operator=(Observer&&) noexcept = default;

std::size_t Observer::vec_size() const { return impl_->spec.vec_size(); }
std::size_t Observer::map_size() const { return impl_->spec.map_size(); }
std::uint32_t Observer::map_cells() const { return impl_->spec.use_map ? impl_->spec.map.cells : 0; }
double Observer::map_extent() const {
  return impl_->spec.use_map && impl_->spec.builtin_map() ? impl_->spec.map.extent : 0.0;
}
bool Observer::map_local() const { return impl_->spec.use_map && impl_->spec.map_encoder != "global-map"; }
std::uint32_t Observer::map_channels() const { return static_cast<std::uint32_t>(impl_->spec.map_channels()); }
std::uint32_t Observer::laser_frames() const { return static_cast<std::uint32_t>(impl_->spec.laser.frames); }
std::uint32_t Observer::laser_beams() const { return static_cast<std::uint32_t>(impl_->spec.laser.beams); }
double Observer::laser_fov() const { return impl_->spec.laser.fov; }
double Observer::laser_range() const { return impl_->spec.laser.range; }

void Observer::reset(const Scene& scene, std::span<const AgentId> agents) {
  impl_->builder = std::make_unique<ObservationBuilder>(impl_->spec, impl_->registries);
  impl_->builder->reset(scene, agents);
}

void Observer::on_change(const Scene& scene, std::span<const AgentId> agents, const SceneChange& change) {
  impl_->builder->on_change(scene, agents, change);
}

void Observer::observe(const Scene& scene, std::span<const AgentId> agents, std::vector<float>& raw,
                       std::vector<float>& input, std::vector<float>* maps) {
  observe(scene, agents, raw, maps);
  input = raw;
  impl_->norm.apply(input, vec_size());
}

void Observer::observe(const Scene& scene, std::span<const AgentId> agents, std::vector<float>& raw,
                       std::vector<float>* maps) {
  raw.resize(agents.size() * vec_size());
  const bool with_maps = maps && impl_->spec.use_map;
  if (with_maps) maps->resize(agents.size() * map_size());
  observe_into(scene, agents, raw, with_maps ? std::span<float>(*maps) : std::span<float>());
}

void Observer::observe_into(const Scene& scene, std::span<const AgentId> agents, std::span<float> raw,
                            std::span<float> maps) {
  if (raw.size() != agents.size() * vec_size())
    throw Error("", "raw", "expected room for " + std::to_string(agents.size()) + " x " +
                               std::to_string(vec_size()) + " floats, got " + std::to_string(raw.size()));
  const bool with_maps = !maps.empty() && impl_->spec.use_map;
  if (with_maps && maps.size() != agents.size() * map_size())
    throw Error("", "maps", "expected room for " + std::to_string(agents.size()) + " x " +
                                std::to_string(map_size()) + " floats, got " + std::to_string(maps.size()));
  impl_->builder->build(scene, agents, raw, with_maps ? &impl_->sparse : nullptr);
  if (with_maps) {
    std::fill(maps.begin(), maps.end(), 0.0f);
    maps::materialize(impl_->sparse, maps);
  }
}

// ---- PolicyNetwork (mnav/policies/policy_network.hpp): here too, for the
// same reason. -----------------------------------------------------------

struct PolicyNetwork::Impl {
  LoadedWeights w;
  int torch_threads = 1;
};

PolicyNetwork::PolicyNetwork(const std::string& network, const std::map<std::string, std::string>& params,
                             const Registries* registries)
    : impl_(std::make_unique<Impl>()) {
  if (network != "local-drl" && network != "deepmnavigate")
    throw Error("", "network", "unknown learned network '" + network + "' (local-drl, deepmnavigate)");
  Params p = Params::resolve(learned_params(network == "deepmnavigate" ? "roadmap" : "model"), params, "params.");
  p.set_registries(registries);
  impl_->w = load_plugin_weights(network, p);
  impl_->torch_threads = static_cast<int>(p.get_int("torch_threads"));
}

PolicyNetwork::~PolicyNetwork() = default;
PolicyNetwork::PolicyNetwork(PolicyNetwork&&) noexcept = default;
PolicyNetwork& PolicyNetwork::operator=(PolicyNetwork&&) noexcept = default;

std::size_t PolicyNetwork::vec_size() const { return impl_->w.meta.obs.vec_size(); }
std::size_t PolicyNetwork::map_size() const { return impl_->w.meta.obs.map_size(); }

std::vector<float> PolicyNetwork::evaluate(std::span<const float> raw, std::span<const float> maps,
                                           std::size_t n) const {
  const ObsSpec& spec = impl_->w.meta.obs;
  const std::size_t vs = spec.vec_size(), ms = spec.map_size();
  if (raw.size() != n * vs)
    throw Error("", "raw", "expected " + std::to_string(n) + " x " + std::to_string(vs) + " floats, got " +
                               std::to_string(raw.size()));
  if (maps.size() != n * ms)
    throw Error("", "maps", "expected " + std::to_string(n) + " x " + std::to_string(ms) + " floats, got " +
                                std::to_string(maps.size()));
  std::vector<float> out(n * kOutputs);
  if (n == 0) return out;
  std::vector<float> vec(raw.begin(), raw.end());
  impl_->w.meta.norm.apply(vec, vs);
  std::vector<float> dense(maps.begin(), maps.end());
  const auto N = static_cast<int64_t>(n);
  std::lock_guard<std::mutex> lock(forward_mutex());
  if (torch::get_num_threads() != impl_->torch_threads) torch::set_num_threads(impl_->torch_threads);
  torch::NoGradGuard ng;
  const auto v = torch::from_blob(vec.data(), {N, static_cast<int64_t>(vs)}, torch::kFloat32);
  MapWindow map;
  if (spec.use_map) {
    const int64_t cells = spec.map.cells;
    map.crop = torch::from_blob(dense.data(), {N, static_cast<int64_t>(spec.map_channels()), cells, cells},
                                torch::kFloat32);
  }
  const auto o = impl_->w.net->forward(v, map);
  const auto mean = o.mean.contiguous(), value = o.value.contiguous();
  const float* m = mean.data_ptr<float>();
  const float* val = value.data_ptr<float>();
  for (std::size_t k = 0; k < n; ++k) {
    out[k * kOutputs + 0] = m[2 * k];
    out[k * kOutputs + 1] = m[2 * k + 1];
    out[k * kOutputs + 2] = val[k];
  }
  return out;
}

}  // namespace mnav::policies
