// The PPO trainer (internal to the policies module): its state and the
// declarations of its steps. ppo.cpp holds its life cycle (construction,
// resume, the iterations, checkpoints), the update and the MPI sums;
// ppo_rollout.cpp the collection of experience and GAE.
#pragma once

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>

#include "mnav/core/error.hpp"
#include "mnav/core/hash.hpp"
#include "mnav/core/io.hpp"
#include "mnav/core/parallel.hpp"
#include "mnav/core/policy.hpp"
#include "mnav/core/rng.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/maps/maps.hpp"
#include "mnav/policies/policies.hpp"
#include "assist.hpp"
#include "observation.hpp"
#include "train_config.hpp"
#include "train_dir.hpp"
#include "weights.hpp"

namespace mnav::policies::training {

namespace fs = std::filesystem;
using nlohmann::json;

inline std::uint64_t mix(std::uint64_t a, std::uint64_t b, std::uint64_t c = 0, std::uint64_t d = 0) {
  std::uint64_t s = a ^ 0x243F6A8885A308D3ull;
  for (std::uint64_t v : {b, c, d}) {
    s ^= v + 0x9E3779B97F4A7C15ull;
    splitmix64(s);
  }
  return splitmix64(s);
}

// One iteration's experience, flat; sequences are per agent-episode.
struct Rollout {
  std::vector<std::int64_t> slot;    // (nsample) step * envs + env: the one-process order of the samples
  std::size_t vs = 0;
  std::vector<float> vec, raw;       // (nsample x vs) normalised / raw
  std::vector<SparseMap> maps;       // (nsample) when the network has a map
  std::vector<float> act, logp, value, reward;  // act: (nsample x 2)
  std::vector<float> expert;                    // (nsample x 2) the expert's action, normalised; when labelled
  std::vector<float> emphasis;                  // (nsample) weight in the imitation loss; when labelled
  std::vector<float> proximity;                 // (nsample) proximity term of the state observed
  std::vector<std::uint8_t> terminal;           // (nsample)
  std::vector<std::vector<std::size_t>> seqs;   // sample indices in time order
  std::vector<float> bootstrap;                 // (nseq) value after the last sample
  std::vector<float> adv, ret;                  // (nsample)
  // Agent-episodes of this iteration that arrived / collided.
  double arrived = 0, collided = 0;
  std::size_t size() const { return logp.size(); }
};

struct Env {
  Scene scene;
  std::unique_ptr<ObservationBuilder> obs;
  std::vector<AgentId> ids;
  std::vector<double> prev_dist;
  std::vector<long> seq;  // current sequence of each agent, -1 when none
  std::unique_ptr<Policy> expert;  // labels (imitation stages, bc); null otherwise
  std::uint64_t expert_seed = 0;
  // The approaching term's distance: along a path round the static
  // obstacles (the stage's approach: path), else the straight line. Without
  // the guide the path is this roadmap's (the observation does not show it).
  bool path = false;
  PathDistance route;
};

class Trainer {
 public:
  Trainer(TrainConfig cfg, std::string out, bool quiet, const Registries* reg, Collective* coll);

  void resume();

  void run();

 private:
  struct Stats {
    double pi = 0, v = 0, ent = 0, kl = 0, bc = 0;
  };

  // The approaching term's distance: the straight line (the paper's), or
  // along the shortest path round the static obstacles (approach: path):
  // the guide's when there is one, else the environment's own roadmap.
  double approach_distance(Env& e, AgentId i) const {
    if (!e.path) return norm(e.scene.goal(i) - e.scene.position(i));
    return cfg_.obs.guide ? e.obs->goal_distance(e.scene, i) : e.route(e.scene, i);
  }

  void init_from(const std::string& file);

  WeightsMeta meta(int iteration) const;

  void checkpoint(int iteration);

  void write_log() const { detail::write_log(out_, log_rows_); }
  void plot() const { detail::plot_log(out_, cfg_.network + " training (" + cfg_.source + ")", log_rows_); }

  void new_episode(Env& e, int it, std::size_t env, int episode, const Stage& st);

  // Values of the current observations of `agents` of one env (for bootstrapping).
  std::vector<float> values_now(Env& e, const std::vector<AgentId>& agents);

  torch::Tensor to_tensor(std::vector<float>& vec, std::size_t n) const {
    return torch::from_blob(vec.data(), {static_cast<int64_t>(n), static_cast<int64_t>(cfg_.obs.vec_size())},
                            torch::kFloat32);
  }

  // The window of the maps (all of `maps`, or the listed indices).
  MapWindow map_tensor(const std::vector<SparseMap>& maps, const std::vector<std::size_t>* idx);

  Rollout collect(int it, const Stage& st);

  void gae(Rollout& ro) const;

  Stats update(Rollout& ro, int it);

  bool owns(std::size_t env) const { return env % static_cast<std::size_t>(size_) == static_cast<std::size_t>(rank_); }
  bool root() const { return rank_ == 0; }
  void sum(std::vector<double>& v) {
    if (coll_) coll_->sum(v.data(), v.size());
  }
  void sum1(double& x) {
    if (coll_) coll_->sum(&x, 1);
  }

  // Every rank's count per (step, environment) slot, so that each numbers
  // its samples as one process would; returns the number of all samples.
  std::size_t number_over_ranks(const Rollout& ro, std::vector<std::size_t>& global_of);

  // The minibatch's gradient: every rank's part, summed (a rank with no part
  // sends zeros). `held`: the critic-only stage's frozen parameters, which
  // keep no gradient.
  void reduce_gradients(const std::vector<torch::Tensor>& held, bool zero);

  // Normalisation statistics of every rank's samples: the batch's mean and
  // variance over all of them, then Chan's combination as in one process.
  void update_norm_over_ranks(const Rollout& ro);

  // Every rank must hold the same weights after each update; checked at the
  // end by their SHA-256.
  void check_same_weights();

  TrainConfig cfg_;
  std::string out_;
  bool quiet_;
  const Registries* reg_;
  Collective* coll_ = nullptr;
  int rank_ = 0, size_ = 1;
  ThreadPool pool_{1};
  LaserGuard guard_{cfg_.obs.laser};  // the expert's act() (one thread: labels independent of the machine)
  RunningNorm norm_;
  ActorCritic net_{nullptr};
  std::unique_ptr<torch::optim::Adam> opt_;
  int start_ = 0;
  double agent_steps_ = 0;
  std::vector<std::string> log_rows_;
};

}  // namespace mnav::policies::training
