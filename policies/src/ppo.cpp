// PPO training (Schulman et al. 2017) as in Long et al. 2018 and the
// DeepMNavigate paper: many agents in several scenes share one policy; GAE;
// clipped surrogate; minibatches; Adam; gradient clipping; entropy bonus;
// a curriculum of stages; atomic checkpoints and exact resume.
//
// Determinism: every iteration's randomness (scenes, action noise,
// minibatch order) derives from (seed, iteration) through mnav::Rng, and the
// state carried between iterations (network, optimiser, normalisation
// statistics) is exactly what a checkpoint holds, so a resumed run computes
// the same numbers as an uninterrupted one (at a fixed thread count).
// The training directory itself (lock, log, checkpoints' names) is
// train_dir.cpp's.
#include "trainer.hpp"

namespace mnav::policies {

namespace training {

Trainer::Trainer(TrainConfig cfg, std::string out, bool quiet, const Registries* reg, Collective* coll)
    : cfg_(std::move(cfg)), out_(std::move(out)), quiet_(quiet), reg_(reg), coll_(coll), norm_(cfg_.obs.vec_size()) {
  if (coll_ && coll_->size() > 1) rank_ = coll_->rank(), size_ = coll_->size();
  else coll_ = nullptr;
  quiet_ = quiet_ || rank_ != 0;
  bool labels = false;
  for (const auto& st : cfg_.stages) labels = labels || st.needs_expert();
  // An expert the recipe names is checked even if no stage asks for it:
  // a typo there is still a typo.
  if (labels || !cfg_.expert.policy.empty()) {
    if (!reg_)
      throw Error(cfg_.source, "expert", "an expert is built from a policy registry, and none was given (run it "
                                         "through mnav train)");
    try {
      reg_->policies.create(cfg_.expert.policy, cfg_.expert.params, "expert");  // checked now, not hours later
    } catch (const Error& e) {
      throw Error(cfg_.source, e.field(), e.message());
    }
  }
  NetConfig nc;
  nc.network = cfg_.network;
  nc.frames = static_cast<int>(cfg_.obs.laser.frames);
  nc.beams = static_cast<int>(cfg_.obs.laser.beams);
  nc.map_cells = cfg_.obs.use_map ? static_cast<int>(cfg_.obs.map.cells) : 0;
  nc.map_channels = cfg_.obs.use_map ? cfg_.obs.map_channels() : 1;
  nc.init_log_std = cfg_.init_log_std;
  torch::manual_seed(cfg_.seed);  // initial weights
  net_ = ActorCritic(nc);
  if (!cfg_.init.empty()) init_from(cfg_.init);
  opt_ = std::make_unique<torch::optim::Adam>(net_->parameters(), torch::optim::AdamOptions(cfg_.lr));
}

void Trainer::resume() {
  const fs::path root = fs::path(out_) / "checkpoints";
  const std::string name = detail::checkpoint_to_resume(root);
  if (name.empty()) {
    if (!quiet_) std::printf("no checkpoint in %s yet: starting at iteration 0\n", root.string().c_str());
    return;
  }
  const fs::path dir = root / name;
  LoadedWeights w = load_weights((dir / "model.pt").string(), cfg_.network);
  torch::NoGradGuard ng;
  auto dst = net_->named_parameters();
  for (auto& p : w.net->named_parameters()) {
    if (!dst.contains(p.key()) || dst[p.key()].sizes() != p.value().sizes())
      throw Error((dir / "model.pt").string(), "", "checkpoint does not match the configured network");
    dst[p.key()].copy_(p.value());
  }
  norm_ = w.meta.norm;
  try {
    torch::load(*opt_, (dir / "optim.pt").string());
  } catch (const c10::Error& e) {
    throw Error((dir / "optim.pt").string(), "", "cannot load optimiser state (corrupt checkpoint)");
  }
  // The checkpoint's iteration and the log are checked, not trusted
  // (a garbage log line, a string or out-of-range iteration).
  const std::string side = (dir / "model.json").string();
  const auto& it = w.meta.provenance.contains("iteration") ? w.meta.provenance["iteration"] : nlohmann::json();
  if (!it.is_number_integer()) throw Error(side, "provenance.iteration", "missing or not an integer");
  const auto iter = it.get<std::int64_t>();
  if (iter < 0 || iter > cfg_.total_iterations())
    throw Error(side, "provenance.iteration",
                std::to_string(iter) + " is outside the configuration's 0.." + std::to_string(cfg_.total_iterations()));
  start_ = static_cast<int>(iter);
  // The run goes on exactly only under the configuration it ran with.
  if (w.meta.provenance.contains("resume_key")) {
    detail::check_resume_key(w.meta.provenance["resume_key"], cfg_, start_, to_json(cfg_.obs), side);
  } else {
    // Written before checkpoints recorded their configuration: its seed at least.
    const auto& seed = w.meta.provenance.contains("seed") ? w.meta.provenance["seed"] : nlohmann::json();
    if (seed.is_number_unsigned() && seed.get<std::uint64_t>() != cfg_.seed)
      throw Error(cfg_.source, "seed",
                  "differs from the run being resumed (" + side + ": " + seed.dump() + ", now " +
                      std::to_string(cfg_.seed) + "), so it would not continue exactly; restore it, or train into "
                      "a new directory");
  }
  if (const auto& th = w.meta.provenance.contains("threads") ? w.meta.provenance["threads"] : nlohmann::json();
      th.is_number_integer() && th.get<int>() != cfg_.threads && !quiet_)
    std::printf("note: the run being resumed used %d libtorch threads, this one %d: it continues, but not "
                "bit-identically to an uninterrupted run\n",
                th.get<int>(), cfg_.threads);
  const auto& steps = w.meta.provenance.contains("agent_steps") ? w.meta.provenance["agent_steps"] : nlohmann::json(0.0);
  if (!steps.is_number() || !(steps.get<double>() >= 0.0) || !std::isfinite(steps.get<double>()))
    throw Error(side, "provenance.agent_steps", "must be a finite number >= 0");
  agent_steps_ = steps.get<double>();
  // Keep the log rows of the iterations the checkpoint covers.
  log_rows_ = detail::log_rows_before((fs::path(out_) / "log.csv").string(), start_);
  if (!quiet_) std::printf("resuming %s at iteration %d\n", name.c_str(), start_);
}

void Trainer::run() {
  std::error_code ec;
  if (root()) fs::create_directories(fs::path(out_) / "checkpoints", ec);
  if (ec) throw Error(out_, "--out", "cannot create directory: " + ec.message());
  const int total = cfg_.total_iterations();
  for (int it = start_; it < total; ++it) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t si = cfg_.stage_of(it);
    // The stage's learning rate (Adam keeps its moments across stages).
    const double lr = cfg_.stages[si].lr > 0 ? cfg_.stages[si].lr : cfg_.lr;
    for (auto& g : opt_->param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
    Rollout ro = collect(it, cfg_.stages[si]);
    gae(ro);
    // Statistics change only between iterations, from this iteration's data.
    if (coll_) update_norm_over_ranks(ro);
    else norm_.update(ro.raw, ro.vs);
    const auto st = update(ro, it);
    // Per agent-episode of this iteration (episodes cut by the horizon count
    // as not arrived; their return is what they collected so far), over
    // every rank's environments.
    double rsum = 0;
    for (float r : ro.reward) rsum += r;
    std::vector<double> tot{static_cast<double>(ro.size()), static_cast<double>(ro.seqs.size()), rsum,
                            static_cast<double>(ro.arrived), static_cast<double>(ro.collided)};
    sum(tot);
    const double samples = tot[0], eps = tot[1];
    rsum = tot[2];
    ro.arrived = static_cast<decltype(ro.arrived)>(tot[3]);
    ro.collided = static_cast<decltype(ro.collided)>(tot[4]);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    agent_steps_ += samples;
    char row[512];
    const double mean_ret = eps ? rsum / eps : NAN;
    std::snprintf(row, sizeof row, "%d,%s,%.0f,%.1f,%.4f,%.4f,%.4f,%.0f,%.5f,%.5f,%.5f,%.6f,%.3f,%.5f", it,
                  cfg_.stages[si].name.c_str(), agent_steps_, samples / secs, mean_ret,
                  eps ? ro.arrived / eps : NAN, eps ? ro.collided / eps : NAN, eps, st.pi, st.v, st.ent, st.kl, secs,
                  cfg_.stages[si].needs_labels() ? st.bc : NAN);
    log_rows_.emplace_back(row);
    if (!quiet_) {
      std::printf("[%s] it %d/%d  %.0f agent-steps/s  return %.2f  success %.3f  collision %.3f  "
                  "pi %.4f  v %.3f  ent %.3f  kl %.5f  bc %.4f\n",
                  cfg_.stages[si].name.c_str(), it + 1, total, samples / secs, mean_ret,
                  eps ? ro.arrived / eps : NAN, eps ? ro.collided / eps : NAN, st.pi, st.v, st.ent, st.kl,
                  cfg_.stages[si].needs_labels() ? st.bc : NAN);
      std::fflush(stdout);
    }
    if (root()) write_log();
    if (root() && ((it + 1) % cfg_.checkpoint_every == 0 || it + 1 == total)) checkpoint(it + 1);
  }
  if (coll_) check_same_weights();
  if (!root()) return;
  save_weights((fs::path(out_) / "model.pt").string(), net_, meta(total));
  write_log();
  plot();
}

void Trainer::init_from(const std::string& file) {
  LoadedWeights w = load_weights(file);
  const bool same = w.meta.net.network == cfg_.network;
  if (!same && !(w.meta.net.network == "local-drl" && cfg_.network == "deepmnavigate"))
    throw Error(file, "network", "cannot initialise " + cfg_.network + " from " + w.meta.net.network);
  if (w.meta.obs.laser.beams != cfg_.obs.laser.beams || w.meta.obs.laser.frames != cfg_.obs.laser.frames)
    throw Error(file, "obs.laser", "laser configuration differs from the training configuration");
  if (same) {
    torch::NoGradGuard ng;
    auto dst = net_->named_parameters();
    for (auto& p : w.net->named_parameters()) {
      if (!dst.contains(p.key()) || dst[p.key()].sizes() != p.value().sizes())
        throw Error(file, "", "weights do not match the configured network shape");
      dst[p.key()].copy_(p.value());
    }
  } else {
    net_->init_from_local(*w.net);
  }
  norm_ = w.meta.norm;
}

WeightsMeta Trainer::meta(int iteration) const {
  WeightsMeta m;
  m.net = net_->cfg;
  m.obs = cfg_.obs;
  m.norm = norm_;
  m.provenance = {{"config", cfg_.source}, {"iteration", iteration}, {"agent_steps", agent_steps_},
                  {"seed", cfg_.seed}, {"init", cfg_.init}, {"threads", cfg_.threads},
                  {"resume_key", detail::resume_key(cfg_, iteration, to_json(cfg_.obs))}};
  return m;
}

void Trainer::checkpoint(int iteration) {
  char name[32];
  std::snprintf(name, sizeof name, "ckpt-%07d", iteration);
  const fs::path root = fs::path(out_) / "checkpoints", dir = root / name, tmp = root / (std::string(name) + ".tmp");
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);
  if (ec) throw Error(tmp.string(), "", "cannot create checkpoint directory: " + ec.message());
  try {
    // In memory first: a full disk is one error, and the previous
    // checkpoint stays the latest.
    std::ostringstream optim(std::ios::binary);
    torch::save(*opt_, optim);
    save_weights((tmp / "model.pt").string(), net_, meta(iteration));
    write_file_atomic((tmp / "optim.pt").string(), optim.str());
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  fs::remove_all(dir, ec);
  fs::rename(tmp, dir, ec);
  if (ec) throw Error(dir.string(), "", "cannot move checkpoint into place: " + ec.message());
  detail::commit_checkpoint(root, name);
}

Trainer::Stats Trainer::update(Rollout& ro, int it) {
  const Stage& stage = cfg_.stages[cfg_.stage_of(it)];
  const bool labels = stage.needs_labels();
  Stats st;
  // Over several ranks, the samples are numbered as one process numbers
  // them (step, then environment, then agent), from every rank's count
  // per (step, environment); n is then every rank's samples, nl this
  // rank's, and global_of[k] the number of local sample k.
  const std::size_t nl = ro.size();
  std::vector<std::size_t> global_of(nl);
  for (std::size_t k = 0; k < nl; ++k) global_of[k] = k;
  std::size_t n = nl;
  if (coll_) n = number_over_ranks(ro, global_of);
  if (n == 0) return st;
  double m = 0, v = 0;
  for (float a : ro.adv) m += a;
  if (coll_) sum1(m);
  m /= static_cast<double>(n);
  for (float a : ro.adv) v += (a - m) * (a - m);
  if (coll_) sum1(v);
  const double sdev = std::sqrt(v / static_cast<double>(n)) + 1e-8;
  std::vector<float> adv(nl);
  for (std::size_t k = 0; k < nl; ++k) adv[k] = static_cast<float>((ro.adv[k] - m) / sdev);
  // local_of[g]: the local sample numbered g, or -1 (another rank's).
  std::vector<std::int64_t> local_of;
  if (coll_) {
    local_of.assign(n, -1);
    for (std::size_t k = 0; k < nl; ++k) local_of[global_of[k]] = static_cast<std::int64_t>(k);
  }
  Rng order(mix(cfg_.seed, it, 0x5EED), 41);
  std::vector<std::size_t> idx(n);
  for (std::size_t k = 0; k < n; ++k) idx[k] = k;
  const std::size_t mb = std::min<std::size_t>(static_cast<std::size_t>(cfg_.minibatch), n);
  int batches = 0;
  net_->train();
  std::vector<torch::Tensor> held;  // critic_only: the actor's parameters (all but critic_*)
  if (stage.critic_only)
    for (const auto& kv : net_->named_parameters())
      if (kv.key().rfind("critic_", 0) != 0) held.push_back(kv.value());
  for (int ep = 0; ep < cfg_.epochs; ++ep) {
    for (std::size_t k = n; k > 1; --k) std::swap(idx[k - 1], idx[order.below(k)]);
    for (std::size_t b = 0; b + mb <= n || (b == 0 && n < mb); b += mb) {
      const std::size_t e = std::min(n, b + mb);
      std::vector<std::size_t> sel;
      if (!coll_) {
        sel.assign(idx.begin() + static_cast<std::ptrdiff_t>(b), idx.begin() + static_cast<std::ptrdiff_t>(e));
      } else {
        // This rank's part of the minibatch, in the minibatch's order.
        for (std::size_t q = b; q < e; ++q)
          if (local_of[idx[q]] >= 0) sel.push_back(static_cast<std::size_t>(local_of[idx[q]]));
      }
      const std::size_t B = sel.size();
      const double Bg = static_cast<double>(e - b);  // the whole minibatch, every rank's part
      if (coll_ && B == 0) {
        // Nothing of this minibatch here: a zero gradient, the same steps.
        opt_->zero_grad();
        for (auto& p : held) p.mutable_grad() = torch::Tensor();
        reduce_gradients(held, true);
        torch::nn::utils::clip_grad_norm_(net_->parameters(), cfg_.max_grad_norm);
        opt_->step();
        ++batches;
        if (e == n) break;
        continue;
      }
      std::vector<float> vec(B * ro.vs), act(2 * B), oldlp(B), A(B), R(B), X(labels ? 2 * B : 0), W(labels ? B : 0);
      for (std::size_t j = 0; j < B; ++j) {
        const std::size_t s = sel[j];
        if (labels) {
          X[2 * j] = ro.expert[2 * s];
          X[2 * j + 1] = ro.expert[2 * s + 1];
          W[j] = ro.emphasis[s];
        }
        std::copy_n(ro.vec.data() + s * ro.vs, ro.vs, vec.data() + j * ro.vs);
        act[2 * j] = ro.act[2 * s];
        act[2 * j + 1] = ro.act[2 * s + 1];
        oldlp[j] = ro.logp[s];
        A[j] = adv[s];
        R[j] = ro.ret[s];
      }
      const auto Bi = static_cast<int64_t>(B);
      auto tv = to_tensor(vec, B);
      auto ta = torch::from_blob(act.data(), {Bi, 2}, torch::kFloat32);
      auto tol = torch::from_blob(oldlp.data(), {Bi}, torch::kFloat32);
      auto tA = torch::from_blob(A.data(), {Bi}, torch::kFloat32);
      auto tR = torch::from_blob(R.data(), {Bi}, torch::kFloat32);
      const auto out = net_->forward(tv, map_tensor(ro.maps, &sel));
      auto lp = gaussian_log_prob(out.mean, net_->log_std, ta);
      auto ratio = torch::exp(lp - tol);
      auto surr = torch::min(ratio * tA, torch::clamp(ratio, 1.0 - cfg_.clip, 1.0 + cfg_.clip) * tA);
      // Means over the minibatch; over several ranks, this rank's sum over
      // the whole minibatch's size (the ranks' parts add up to the mean).
      auto mean_of = [&](const torch::Tensor& x) { return coll_ ? x.sum() / Bg : x.mean(); };
      auto pi_loss = -mean_of(surr);
      auto v_loss = mean_of((out.value - tR).pow(2));
      // The entropy depends on the parameters alone: counted once, at rank 0.
      auto entropy = (net_->log_std + 0.5 * std::log(2.0 * M_PI * M_E)).sum();
      if (coll_ && !root()) entropy = entropy * 0.0;
      // Imitation: the expert's action's negative log-likelihood (fits the
      // mean to the labels and the std to what is left).
      torch::Tensor bc_loss;
      // Weighted by the disagreement (1 everywhere without emphasis). The
      // guard's own labels fit the mean only: where the guard does not
      // brake the label is the mean itself, and a likelihood there would
      // only narrow the exploration.
      if (labels)
        bc_loss = mean_of(imitation_nll(out.mean, net_->log_std, torch::from_blob(X.data(), {Bi, 2}),
                                        !(stage.self_guard > 0.0)) *
                          torch::from_blob(W.data(), {Bi}, torch::kFloat32));
      torch::Tensor loss = stage.imitation     ? bc_loss + cfg_.value_coef * v_loss
                           : stage.critic_only ? cfg_.value_coef * v_loss
                                               : pi_loss + cfg_.value_coef * v_loss - cfg_.entropy * entropy;
      if (!stage.imitation && stage.bc > 0.0) loss = loss + stage.bc * bc_loss;
      opt_->zero_grad();
      loss.backward();
      // Critic only: no gradient at all for the actor, so that Adam (whose
      // moments would move a parameter even on a zero gradient) skips it.
      if (stage.critic_only)
        for (auto& p : held) p.mutable_grad() = torch::Tensor();
      if (coll_) reduce_gradients(held, false);
      torch::nn::utils::clip_grad_norm_(net_->parameters(), cfg_.max_grad_norm);
      opt_->step();
      st.pi += pi_loss.item<double>();
      st.v += v_loss.item<double>();
      st.ent += entropy.item<double>();
      st.kl += mean_of(tol - lp).item<double>();
      if (labels) st.bc += bc_loss.item<double>();
      ++batches;
      if (e == n) break;
    }
  }
  net_->eval();
  if (coll_) {
    std::vector<double> parts{st.pi, st.v, st.ent, st.kl, st.bc};
    sum(parts);
    st.pi = parts[0], st.v = parts[1], st.ent = parts[2], st.kl = parts[3], st.bc = parts[4];
  }
  if (batches) {
    st.pi /= batches;
    st.v /= batches;
    st.ent /= batches;
    st.kl /= batches;
    st.bc /= batches;
  }
  return st;
}

std::size_t Trainer::number_over_ranks(const Rollout& ro, std::vector<std::size_t>& global_of) {
  std::int64_t slots = 0;
  for (std::int64_t x : ro.slot) slots = std::max(slots, x + 1);
  const double most = static_cast<double>(slots);
  // The number of slots: the largest over the ranks (each rank sends its
  // own in its own entry).
  std::vector<double> per_rank(static_cast<std::size_t>(size_), 0.0);
  per_rank[static_cast<std::size_t>(rank_)] = most;
  sum(per_rank);
  std::size_t total_slots = 0;
  for (double x : per_rank) total_slots = std::max(total_slots, static_cast<std::size_t>(x));
  std::vector<double> count(total_slots, 0.0);
  for (std::int64_t x : ro.slot) count[static_cast<std::size_t>(x)] += 1.0;
  sum(count);
  std::vector<std::size_t> first(total_slots + 1, 0);
  for (std::size_t q = 0; q < total_slots; ++q) first[q + 1] = first[q] + static_cast<std::size_t>(count[q]);
  std::vector<std::size_t> next(first.begin(), first.end() - 1);
  for (std::size_t k = 0; k < ro.slot.size(); ++k) global_of[k] = next[static_cast<std::size_t>(ro.slot[k])]++;
  return first.back();
}

void Trainer::reduce_gradients(const std::vector<torch::Tensor>& held, bool zero) {
  std::vector<torch::Tensor> params;
  for (auto& p : net_->parameters()) {
    bool frozen = false;
    for (const auto& h : held) frozen = frozen || h.is_same(p);
    if (!frozen) params.push_back(p);
  }
  std::size_t total = 0;
  for (auto& p : params) total += static_cast<std::size_t>(p.numel());
  std::vector<float> flat(total, 0.0f);
  std::size_t at = 0;
  for (auto& p : params) {
    const auto k = static_cast<std::size_t>(p.numel());
    if (!zero && p.grad().defined()) {
      const auto g = p.grad().contiguous();
      std::copy_n(g.data_ptr<float>(), k, flat.data() + at);
    }
    at += k;
  }
  coll_->sum(flat.data(), flat.size());
  at = 0;
  for (auto& p : params) {
    const auto k = static_cast<std::size_t>(p.numel());
    p.mutable_grad() = torch::from_blob(flat.data() + at, p.sizes(), torch::kFloat32).clone();
    at += k;
  }
}

void Trainer::update_norm_over_ranks(const Rollout& ro) {
  const std::size_t w = ro.vs, nl = ro.raw.size() / w;
  std::vector<double> mean(w + 1, 0.0);
  for (std::size_t r = 0; r < nl; ++r)
    for (std::size_t c = 0; c < w; ++c) mean[c] += ro.raw[r * w + c];
  mean[w] = static_cast<double>(nl);
  sum(mean);
  const double n = mean[w];
  if (n == 0) return;
  for (std::size_t c = 0; c < w; ++c) mean[c] /= n;
  std::vector<double> var(w, 0.0);
  for (std::size_t r = 0; r < nl; ++r)
    for (std::size_t c = 0; c < w; ++c) {
      const double d = ro.raw[r * w + c] - mean[c];
      var[c] += d * d;
    }
  sum(var);
  for (auto& x : var) x /= n;
  mean.resize(w);
  norm_.combine(mean, var, n);
}

void Trainer::check_same_weights() {
  std::string bytes;
  for (const auto& p : net_->parameters()) {
    const auto c = p.contiguous();
    bytes.append(reinterpret_cast<const char*>(c.data_ptr<float>()), static_cast<std::size_t>(c.numel()) * 4);
  }
  const std::string mine = sha256_hex(bytes);
  const auto all = coll_->all_gather(mine);
  for (std::size_t r = 0; r < all.size(); ++r)
    if (all[r] != all[0])
      throw Error(out_, "mpi", "rank " + std::to_string(r) + " holds other weights than rank 0 (sha256 " + all[r] +
                                   " against " + all[0] + ")");
  if (!quiet_)
    std::printf("all %d ranks hold the same weights (sha256 %s)\n", size_, mine.c_str());
}

}  // namespace training

void train(const TrainOptions& o) {
  tune_allocator();
  TrainConfig cfg = load_train_config(o.config);
  // The sensor and map encoder through the registry, before anything is
  // written: a plugin encoder's shape is known only once it is built.
  resolve_plugins(cfg.obs, o.registries, cfg.source, "");
  if (o.threads > 0) cfg.threads = o.threads;
  torch::set_num_threads(cfg.threads);
  if (o.out_dir.empty()) throw Error("", "--out", "missing output directory");
  // Over several ranks: every rank has read its configuration before rank 0
  // touches the directory (a rank that could not has ended the job).
  if (o.collective && o.collective->size() > 1) {
    double ready = 1.0;
    o.collective->sum(&ready, 1);
  }
  // One trainer per directory (over MPI: rank 0 holds the lock and writes).
  const bool root = !o.collective || o.collective->rank() == 0;
  std::optional<detail::DirLock> lock;
  if (root) lock.emplace(o.out_dir);
  if (!o.resume && root) detail::check_fresh_directory(o.out_dir);
  training::Trainer t(cfg, o.out_dir, o.quiet, o.registries, o.collective);
  if (o.resume) t.resume();
  t.run();
}

}  // namespace mnav::policies
