// The PPO trainer's collection of experience (trainer.hpp): each
// environment's scenes, observations, sampled actions, rewards and the
// expert's labels over one iteration's horizon, and the advantages (GAE).
#include "trainer.hpp"

namespace mnav::policies::training {

void Trainer::new_episode(Env& e, int it, std::size_t env, int episode, const Stage& st) {
  Rng pick(mix(cfg_.seed, it, env, episode), 21);
  double wsum = 0;
  for (const auto& m : st.scenes) wsum += m.weight;
  double u = pick.uniform() * wsum;
  const SceneMix* m = &st.scenes.back();
  for (const auto& c : st.scenes) {
    if (u < c.weight) {
      m = &c;
      break;
    }
    u -= c.weight;
  }
  const Scenario sc = generate_scenario(m->family, m->agents, mix(cfg_.seed, it, env, episode) & 0xFFFFFFFFFFFFull);
  e.scene = make_scene(sc);
  e.ids.resize(e.scene.num_agents());
  for (std::size_t i = 0; i < e.ids.size(); ++i) e.ids[i] = static_cast<AgentId>(i);
  e.obs = std::make_unique<ObservationBuilder>(cfg_.obs, reg_);
  e.obs->reset(e.scene, e.ids);
  e.path = st.approach_path;
  if (e.path && !cfg_.obs.guide) e.route.reset(e.scene, e.ids, st.approach_clearance);
  e.prev_dist.resize(e.ids.size());
  for (AgentId i : e.ids) e.prev_dist[i] = approach_distance(e, i);
  e.seq.assign(e.ids.size(), -1);
  e.expert.reset();
  if (st.needs_expert()) {
    e.expert = reg_->policies.create(cfg_.expert.policy, cfg_.expert.params, "expert");
    e.expert_seed = mix(cfg_.seed, it, env, episode) ^ 0xE4BE27ull;
    e.expert->reset(e.scene, e.ids, e.expert_seed);
  }
}

std::vector<float> Trainer::values_now(Env& e, const std::vector<AgentId>& agents) {
  const std::size_t vs = cfg_.obs.vec_size();
  std::vector<float> vec(agents.size() * vs);
  std::vector<SparseMap> maps;
  e.obs->build(e.scene, agents, vec, cfg_.obs.use_map ? &maps : nullptr);
  norm_.apply(vec, vs);
  torch::NoGradGuard ng;
  auto v = net_->value(to_tensor(vec, agents.size()), map_tensor(maps, nullptr)).contiguous();
  return {v.data_ptr<float>(), v.data_ptr<float>() + agents.size()};
}

MapWindow Trainer::map_tensor(const std::vector<SparseMap>& maps, const std::vector<std::size_t>* idx) {
  if (!cfg_.obs.use_map) return {};
  const int cells = static_cast<int>(cfg_.obs.map.cells), ch = cfg_.obs.map_channels();
  if (!idx) return make_window(maps, cells, ch);
  std::vector<SparseMap> pick;
  pick.reserve(idx->size());
  for (std::size_t k : *idx) pick.push_back(maps[k]);
  return make_window(pick, cells, ch);
}

Rollout Trainer::collect(int it, const Stage& st) {
  Rollout ro;
  ro.vs = cfg_.obs.vec_size();
  const std::size_t E = static_cast<std::size_t>(st.envs > 0 ? st.envs : cfg_.envs);
  const int horizon = st.horizon > 0 ? st.horizon : cfg_.horizon;
  std::vector<Env> envs(E);
  std::vector<int> episode(E, 0);
  // Environment e is this rank's when e % size == rank (all of them in
  // one process). Each draws its own noise and imitation choices, so
  // that a rank can run its environments alone.
  for (std::size_t e = 0; e < E; ++e)
    if (owns(e)) new_episode(envs[e], it, e, 0, st);
  std::vector<Rng> noise, choose;  // choose: imitation, whose action is executed
  for (std::size_t e = 0; e < E; ++e) {
    noise.emplace_back(mix(cfg_.seed, it, 0xAC7, e), 31);
    choose.emplace_back(mix(cfg_.seed, it, 0xDA66E5, e), 37);
  }
  const bool labels = st.needs_labels(), from_expert = st.needs_expert();
  double beta = 0.0;
  if (st.imitation) {
    const int first_it = cfg_.stage_start(cfg_.stage_of(it));
    const double frac = std::min(1.0, static_cast<double>(it - first_it) / st.anneal);
    beta = st.beta + (st.beta_end - st.beta) * frac;
  }
  const std::size_t newest = static_cast<std::size_t>(cfg_.obs.laser.frames - 1) * cfg_.obs.laser.beams;
  torch::NoGradGuard ng;
  const double sd0 = std::exp(net_->log_std[0].item<double>()), sd1 = std::exp(net_->log_std[1].item<double>());
  const double ls0 = net_->log_std[0].item<double>(), ls1 = net_->log_std[1].item<double>();
  std::vector<float> vec;
  std::vector<SparseMap> maps;
  for (int t = 0; t < horizon; ++t) {
    // Observe every active agent of every env, then one batched forward.
    std::vector<std::pair<std::size_t, AgentId>> who;
    std::size_t first = ro.size();
    for (std::size_t e = 0; e < E; ++e) {
      if (!owns(e)) continue;
      std::vector<AgentId> act;
      for (AgentId i : envs[e].ids)
        if (envs[e].scene.status(i) == AgentStatus::Active) act.push_back(i);
      if (act.empty()) continue;
      vec.resize(act.size() * ro.vs);
      envs[e].obs->build(envs[e].scene, act, vec, cfg_.obs.use_map ? &maps : nullptr);
      ro.raw.insert(ro.raw.end(), vec.begin(), vec.end());
      norm_.apply(vec, ro.vs);
      ro.vec.insert(ro.vec.end(), vec.begin(), vec.end());
      if (cfg_.obs.use_map) ro.maps.insert(ro.maps.end(), maps.begin(), maps.end());
      for (std::size_t k = 0; k < act.size(); ++k) {
        // Proximity: from the newest raw frame (normalised ranges from the centre).
        const float* fr = ro.raw.data() + ro.raw.size() - (act.size() - k) * ro.vs + newest;
        ro.proximity.push_back(static_cast<float>(
            proximity_term({fr, cfg_.obs.laser.beams}, cfg_.obs.laser.range, envs[e].scene.radius(act[k]),
                           cfg_.r_proximity, cfg_.proximity_distance)));
      }
      for (AgentId i : act) who.emplace_back(e, i);
      ro.logp.resize(ro.logp.size() + act.size());
      ro.slot.insert(ro.slot.end(), act.size(), static_cast<std::int64_t>(t) * static_cast<std::int64_t>(E) +
                                                    static_cast<std::int64_t>(e));
    }
    const std::size_t n = who.size();
    // One forward per environment: an environment's actions are then the
    // same bits whichever rank runs it, and with whichever others (a
    // batch's rows can round differently with the batch's size).
    std::vector<float> mean_all(2 * n), value_all(n);
    for (std::size_t k0 = 0; k0 < n;) {
      std::size_t k1 = k0;
      while (k1 < n && who[k1].first == who[k0].first) ++k1;
      std::vector<float> batch(ro.vec.begin() + static_cast<std::ptrdiff_t>((first + k0) * ro.vs),
                               ro.vec.begin() + static_cast<std::ptrdiff_t>((first + k1) * ro.vs));
      std::vector<std::size_t> idx;
      if (cfg_.obs.use_map)
        for (std::size_t k = k0; k < k1; ++k) idx.push_back(first + k);
      const auto out = net_->forward(to_tensor(batch, k1 - k0), map_tensor(ro.maps, &idx));
      const auto mean = out.mean.contiguous();
      const auto val = out.value.contiguous();
      std::copy_n(mean.data_ptr<float>(), 2 * (k1 - k0), mean_all.data() + 2 * k0);
      std::copy_n(val.data_ptr<float>(), k1 - k0, value_all.data() + k0);
      k0 = k1;
    }
    const float* m = mean_all.data();
    const float* v = value_all.data();
    std::vector<std::vector<Action>> actions(E), expert(E);
    for (std::size_t e = 0; e < E; ++e)
      if (owns(e)) actions[e].assign(envs[e].scene.num_agents(), Action{});
    if (from_expert) {
      // The expert acts on the same state (its whole group: every agent of the scene).
      for (std::size_t e = 0; e < E; ++e) {
        if (!owns(e)) continue;
        expert[e].assign(envs[e].scene.num_agents(), Action{});
        if (envs[e].scene.done()) continue;
        // The scene's own neighbour index, if the expert asks.
        const StepContext ctx{envs[e].scene, pool_, envs[e].expert_seed};
        envs[e].expert->act(ctx, envs[e].ids, expert[e]);
      }
    }
    for (std::size_t k = 0; k < n; ++k) {
      const auto [e, i] = who[k];
      const double z0 = noise[e].normal(), z1 = noise[e].normal();
      double a0 = m[2 * k] + sd0 * z0, a1 = m[2 * k + 1] + sd1 * z1;
      // The newest raw laser frame of this agent-step (the guard's input).
      const std::span<const float> frame{ro.raw.data() + (first + k) * ro.vs + newest, cfg_.obs.laser.beams};
      if (labels) {
        const AgentParams& p = envs[e].scene.params(i);
        double e0, e1;
        if (from_expert) {
          const Action x = expert[e][i];
          e0 = std::clamp(std::isfinite(x.a) ? x.a / p.max_speed : 0.0, 0.0, 1.0);
          e1 = std::clamp(std::isfinite(x.b) ? x.b / p.max_angular : 0.0, -1.0, 1.0);
        } else {
          // The learner's mean command through the guard: only a brake
          // moves the label off the mean.
          e0 = m[2 * k], e1 = m[2 * k + 1];
          const double v0 = std::clamp(e0, 0.0, 1.0);
          const double s = guard_.scale(frame, p.radius, v0 * p.max_speed,
                                        std::clamp(e1, -1.0, 1.0) * p.max_angular, envs[e].scene.config().dt,
                                        st.self_guard);
          if (s < 1.0) e0 = v0 * s;
        }
        ro.expert.push_back(static_cast<float>(e0));
        ro.expert.push_back(static_cast<float>(e1));
        // The disagreement with the mean the learner acted with.
        const double gap = std::hypot(e0 - m[2 * k], e1 - m[2 * k + 1]);
        ro.emphasis.push_back(static_cast<float>(1.0 + st.emphasis * std::min(1.0, gap / 0.25)));
        if (st.imitation && choose[e].uniform() < beta) a0 = e0, a1 = e1;
      }
      ro.act.push_back(static_cast<float>(a0));
      ro.act.push_back(static_cast<float>(a1));
      ro.logp[first + k] = static_cast<float>(-0.5 * (z0 * z0 + z1 * z1) - ls0 - ls1 - 2 * 0.91893853320467274178);
      ro.value.push_back(v[k]);
      const AgentParams& p = envs[e].scene.params(i);
      Action cmd = Action::unicycle(std::clamp(a0, 0.0, 1.0) * p.max_speed, std::clamp(a1, -1.0, 1.0) * p.max_angular);
      if (cfg_.guard > 0.0) {
        cmd.a *= guard_.scale(frame, p.radius, cmd.a, cmd.b, envs[e].scene.config().dt, cfg_.guard);
      }
      actions[e][i] = cmd;
      Env& en = envs[e];
      if (en.seq[i] < 0) {
        en.seq[i] = static_cast<long>(ro.seqs.size());
        ro.seqs.emplace_back();
        ro.bootstrap.push_back(0.0f);
      }
      ro.seqs[static_cast<std::size_t>(en.seq[i])].push_back(first + k);
    }
    // Step every env and score the outcome (paper eq. 2-5).
    ro.reward.resize(ro.size());
    ro.terminal.resize(ro.size());
    for (std::size_t k = 0; k < n;) {
      const std::size_t e = who[k].first;
      Env& en = envs[e];
      en.scene.step(actions[e]);
      std::vector<AgentId> stuck;
      for (; k < n && who[k].first == e; ++k) {
        const AgentId i = who[k].second;
        const AgentStatus s = en.scene.status(i);
        const double d = approach_distance(en, i);
        double r;
        if (s == AgentStatus::Arrived) r = cfg_.r_arrival;
        else if (s == AgentStatus::Collided) r = cfg_.r_collision;
        else r = cfg_.r_approaching * (en.prev_dist[i] - d);
        r += ro.proximity[first + k];
        const AgentParams& p = en.scene.params(i);
        const double w = std::clamp(static_cast<double>(ro.act[2 * (first + k) + 1]) * p.max_angular,
                                    -p.max_angular, p.max_angular);
        if (std::abs(w) > cfg_.smooth_threshold) r += cfg_.r_smooth * std::abs(w);
        en.prev_dist[i] = d;
        ro.reward[first + k] = static_cast<float>(r);
        ro.terminal[first + k] = s == AgentStatus::Arrived || s == AgentStatus::Collided;
        if (s != AgentStatus::Active) {
          ro.arrived += s == AgentStatus::Arrived;
          ro.collided += s == AgentStatus::Collided;
          if (s == AgentStatus::Stuck) stuck.push_back(i);
          else en.seq[i] = -1;
        }
      }
      // Time limit: not a terminal state; bootstrap from the value there.
      if (!stuck.empty()) {
        const auto vals = values_now(en, stuck);
        for (std::size_t j = 0; j < stuck.size(); ++j) {
          ro.bootstrap[static_cast<std::size_t>(en.seq[stuck[j]])] = vals[j];
          en.seq[stuck[j]] = -1;
        }
      }
      if (en.scene.done()) new_episode(en, it, e, ++episode[e], cfg_.stages[cfg_.stage_of(it)]);
    }
    first = ro.size();
  }
  // Horizon reached: bootstrap every sequence still open.
  for (std::size_t e = 0; e < E; ++e) {
    if (!owns(e)) continue;
    std::vector<AgentId> open;
    for (AgentId i : envs[e].ids)
      if (envs[e].seq[i] >= 0) open.push_back(i);
    if (open.empty()) continue;
    const auto vals = values_now(envs[e], open);
    for (std::size_t j = 0; j < open.size(); ++j)
      ro.bootstrap[static_cast<std::size_t>(envs[e].seq[open[j]])] = vals[j];
  }
  return ro;
}

void Trainer::gae(Rollout& ro) const {
  ro.adv.assign(ro.size(), 0.0f);
  ro.ret.assign(ro.size(), 0.0f);
  for (std::size_t s = 0; s < ro.seqs.size(); ++s) {
    const auto& q = ro.seqs[s];
    double next_v = ro.bootstrap[s], next_adv = 0.0;
    for (std::size_t k = q.size(); k-- > 0;) {
      const std::size_t j = q[k];
      const double nonterm = ro.terminal[j] ? 0.0 : 1.0;
      const double delta = ro.reward[j] + cfg_.gamma * next_v * nonterm - ro.value[j];
      next_adv = delta + cfg_.gamma * cfg_.lambda * nonterm * next_adv;
      ro.adv[j] = static_cast<float>(next_adv);
      ro.ret[j] = static_cast<float>(next_adv + ro.value[j]);
      next_v = ro.value[j];
    }
  }
}

}  // namespace mnav::policies::training
