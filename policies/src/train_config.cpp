#include "train_config.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "mnav/core/error.hpp"
#include "mnav/core/parallel.hpp"
#include "mnav/core/params.hpp"
#include "mnav/core/scenario.hpp"

namespace mnav::policies {

int TrainConfig::total_iterations() const {
  int n = 0;
  for (const auto& s : stages) n += s.iterations;
  return n;
}

std::size_t TrainConfig::stage_of(int it) const {
  int acc = 0;
  for (std::size_t k = 0; k < stages.size(); ++k) {
    acc += stages[k].iterations;
    if (it < acc) return k;
  }
  return stages.size() - 1;
}

int TrainConfig::stage_start(std::size_t k) const {
  int acc = 0;
  for (std::size_t j = 0; j < k && j < stages.size(); ++j) acc += stages[j].iterations;
  return acc;
}

namespace {

struct In {
  std::string file;
  [[noreturn]] void fail(const std::string& f, const std::string& m) const { throw Error(file, f, m); }
  void keys(const YAML::Node& n, const std::string& f, std::initializer_list<const char*> known) const {
    if (!n.IsMap()) fail(f, "expected a mapping");
    std::set<std::string> seen;
    for (const auto& kv : n) {
      const std::string k = kv.first.Scalar();
      if (!seen.insert(k).second) fail(f.empty() ? k : f + "." + k, "given twice");
      bool ok = false;
      for (const char* c : known) ok = ok || k == c;
      if (!ok) {
        std::string list;
        for (const char* c : known) list += (list.empty() ? "" : ", ") + std::string(c);
        fail(f.empty() ? k : f + "." + k, "unknown field (known: " + list + ")");
      }
    }
  }
  double num(const YAML::Node& n, const std::string& f, double lo, double hi) const {
    if (!n.IsScalar()) fail(f, "expected a number");
    const std::string& t = n.Scalar();
    if (n.Tag() != "?" && n.Tag() != "tag:yaml.org,2002:int" && n.Tag() != "tag:yaml.org,2002:float")
      fail(f, "expected a number, got the string '" + t + "'");
    double v = 0;
    if (!parse_number(t, v)) fail(f, "expected a finite decimal number, got '" + t + "'");
    if (v < lo || v > hi) {
      std::ostringstream os;
      os << "must be in [" << lo << ", " << hi << "], got " << t;
      fail(f, os.str());
    }
    return v;
  }
  int integer(const YAML::Node& n, const std::string& f, int lo, int hi) const {
    const double v = num(n, f, lo, hi);
    if (v != std::floor(v)) fail(f, "expected an integer");
    return static_cast<int>(v);
  }
  std::string text(const YAML::Node& n, const std::string& f) const {
    if (!n.IsScalar()) fail(f, "expected a string");
    return n.Scalar();
  }
  bool boolean(const YAML::Node& n, const std::string& f) const {
    const std::string t = text(n, f);
    if (t == "true") return true;
    if (t == "false") return false;
    fail(f, "expected true or false, got '" + t + "'");
  }
};

}  // namespace

TrainConfig load_train_config(const std::string& path) {
  In in{path};
  YAML::Node root;
  {
    std::ifstream f(path);
    if (!f) in.fail("", "cannot open training configuration");
    std::stringstream ss;
    ss << f.rdbuf();
    try {
      // One document per file: a '---' or '...' line must not end it early.
      check_yaml_text(ss.str(), path);  // inputs yaml-cpp would loop on
      // And under a deadline, for those check_yaml_text does not catch.
      auto job = std::make_shared<std::pair<std::string, std::vector<YAML::Node>>>(ss.str(), std::vector<YAML::Node>{});
      std::exception_ptr err;
      const double budget = 10.0 * deadline_scale();
      if (!run_with_deadline([job] { job->second = YAML::LoadAll(job->first); }, budget, err))
        in.fail("", "not valid YAML: the YAML parser did not finish in " + std::to_string(static_cast<int>(budget)) +
                        " s (yaml-cpp 0.7 loops on some malformed inputs)");
      if (err) std::rethrow_exception(err);
      const std::vector<YAML::Node>& docs = job->second;
      if (docs.size() > 1)
        in.fail("", "the file holds " + std::to_string(docs.size()) +
                        " YAML documents (a '---' or '...' line ends the first); a configuration is one");
      if (!docs.empty()) root = docs.front();
    } catch (const YAML::Exception& e) {
      in.fail("", "YAML syntax error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
    }
  }
  TrainConfig c;
  c.source = path;
  try {
    in.keys(root, "", {"network", "init", "seed", "threads", "checkpoint_every", "envs", "horizon", "laser", "map",
                       "ppo", "reward", "expert", "guard", "guide", "stages", "description"});
    if (root["guard"]) c.guard = in.num(root["guard"], "guard", 0.0, 1.0);
    if (const auto g = root["guide"]; g && !g.IsNull()) {
      in.keys(g, "guide", {"clearance", "lane"});
      c.obs.guide = true;
      if (g["clearance"]) c.obs.guide_clearance = in.num(g["clearance"], "guide.clearance", 0.0, 10.0);
      if (g["lane"]) c.obs.guide_lane = in.num(g["lane"], "guide.lane", 0.0, 10.0);
    }
    if (root["network"]) c.network = in.text(root["network"], "network");
    if (c.network != "local-drl" && c.network != "deepmnavigate")
      in.fail("network", "must be local-drl or deepmnavigate, got '" + c.network + "'");
    if (root["init"] && !root["init"].IsNull()) c.init = in.text(root["init"], "init");
    if (root["seed"]) c.seed = static_cast<std::uint64_t>(in.num(root["seed"], "seed", 0, 9.0e15));
    if (root["threads"]) c.threads = in.integer(root["threads"], "threads", 1, 64);
    if (root["checkpoint_every"]) c.checkpoint_every = in.integer(root["checkpoint_every"], "checkpoint_every", 1, 100000);
    if (root["envs"]) c.envs = in.integer(root["envs"], "envs", 1, 256);
    if (root["horizon"]) c.horizon = in.integer(root["horizon"], "horizon", 1, 100000);
    // A registry entry's parameters (a plugin sensor's or map encoder's),
    // as text, checked by the registry when the trainer builds it.
    auto param_map = [&](const YAML::Node& pp, const std::string& f) {
      std::map<std::string, std::string> out;
      if (!pp.IsMap()) in.fail(f, "expected a mapping");
      for (const auto& kv : pp) {
        const std::string k = kv.first.Scalar();
        if (out.count(k)) in.fail(f + "." + k, "given twice");
        out[k] = in.text(kv.second, f + "." + k);
      }
      return out;
    };
    if (const auto l = root["laser"]) {
      in.keys(l, "laser", {"sensor", "beams", "frames", "range", "fov", "params"});
      if (l["sensor"]) c.obs.laser_sensor = in.text(l["sensor"], "laser.sensor");
      if (l["beams"]) c.obs.laser.beams = static_cast<std::uint32_t>(in.integer(l["beams"], "laser.beams", 11, 8192));
      if (l["frames"]) c.obs.laser.frames = static_cast<std::uint32_t>(in.integer(l["frames"], "laser.frames", 1, 16));
      if (l["range"]) c.obs.laser.range = in.num(l["range"], "laser.range", 1e-3, 1e3);
      if (l["fov"]) c.obs.laser.fov = in.num(l["fov"], "laser.fov", 1e-3, 6.283185307179586);
      if (l["params"]) c.obs.laser_params = param_map(l["params"], "laser.params");
    }
    c.obs.use_map = c.network == "deepmnavigate";
    if (const auto m = root["map"]) {
      if (!c.obs.use_map) in.fail("map", "only deepmnavigate uses a map");
      in.keys(m, "map", {"encoder", "cells", "extent", "extra", "params"});
      if (m["encoder"]) c.obs.map_encoder = in.text(m["encoder"], "map.encoder");
      if (c.obs.map_encoder.empty()) in.fail("map.encoder", "must name a map encoder");
      if (c.obs.builtin_map()) {
        if (m["params"]) in.fail("map.params", "global-map and local-map take cells, extent and extra");
        if (m["cells"]) c.obs.map.cells = static_cast<std::uint32_t>(in.integer(m["cells"], "map.cells", 8, 1024));
        if (m["extent"]) c.obs.map.extent = in.num(m["extent"], "map.extent", 0.1, 1e4);
        if (m["extra"]) {
          const std::string e = in.text(m["extra"], "map.extra");
          if (e != "none" && e != "motion") in.fail("map.extra", "must be none or motion (heading and speed channels)");
          c.obs.map.extra = e == "motion" ? maps::MapExtra::Motion : maps::MapExtra::None;
        }
      } else {
        // A plugin's encoder (docs/plugins.md): its shape is what it
        // reports; the trainer builds it through the registry.
        for (const char* k : {"cells", "extent", "extra"})
          if (m[k])
            in.fail(std::string("map.") + k, "is a parameter of global-map and local-map; give encoder '" +
                                                 c.obs.map_encoder + "' its parameters under map.params");
        if (m["params"]) c.obs.map_params = param_map(m["params"], "map.params");
        c.obs.map.extent = 0.0;
      }
    } else if (c.obs.use_map) {
      c.obs.map.cells = 48;
      c.obs.map.extent = 12.0;
    }
    if (const auto p = root["ppo"]) {
      in.keys(p, "ppo", {"lr", "gamma", "lambda", "clip", "epochs", "minibatch", "entropy", "value_coef",
                         "max_grad_norm", "init_log_std"});
      if (p["lr"]) c.lr = in.num(p["lr"], "ppo.lr", 1e-8, 1.0);
      if (p["gamma"]) c.gamma = in.num(p["gamma"], "ppo.gamma", 0.0, 1.0);
      if (p["lambda"]) c.lambda = in.num(p["lambda"], "ppo.lambda", 0.0, 1.0);
      if (p["clip"]) c.clip = in.num(p["clip"], "ppo.clip", 0.0, 1.0);
      if (p["epochs"]) c.epochs = in.integer(p["epochs"], "ppo.epochs", 1, 1000);
      if (p["minibatch"]) c.minibatch = in.integer(p["minibatch"], "ppo.minibatch", 1, 1 << 20);
      if (p["entropy"]) c.entropy = in.num(p["entropy"], "ppo.entropy", 0.0, 10.0);
      if (p["value_coef"]) c.value_coef = in.num(p["value_coef"], "ppo.value_coef", 0.0, 100.0);
      if (p["max_grad_norm"]) c.max_grad_norm = in.num(p["max_grad_norm"], "ppo.max_grad_norm", 1e-6, 1e6);
      if (p["init_log_std"]) c.init_log_std = in.num(p["init_log_std"], "ppo.init_log_std", -10.0, 2.0);
    }
    if (const auto r = root["reward"]) {
      in.keys(r, "reward", {"arrival", "collision", "approaching", "smooth", "smooth_threshold", "proximity",
                            "proximity_distance", "approach"});
      if (r["arrival"]) c.r_arrival = in.num(r["arrival"], "reward.arrival", -1e6, 1e6);
      if (r["collision"]) c.r_collision = in.num(r["collision"], "reward.collision", -1e6, 1e6);
      if (r["approaching"]) c.r_approaching = in.num(r["approaching"], "reward.approaching", -1e6, 1e6);
      if (r["smooth"]) c.r_smooth = in.num(r["smooth"], "reward.smooth", -1e6, 1e6);
      if (r["smooth_threshold"]) c.smooth_threshold = in.num(r["smooth_threshold"], "reward.smooth_threshold", 0, 1e3);
      if (r["proximity"]) c.r_proximity = in.num(r["proximity"], "reward.proximity", -1e6, 1e6);
      if (r["proximity_distance"])
        c.proximity_distance = in.num(r["proximity_distance"], "reward.proximity_distance", 1e-6, 1e3);
      if (r["approach"]) {
        const std::string a = in.text(r["approach"], "reward.approach");
        if (a != "straight" && a != "path")
          in.fail("reward.approach", "must be straight (the paper's) or path (round the static obstacles)");
        c.approach_path = a == "path";
      }
    }
    if (const auto x = root["expert"]) {
      in.keys(x, "expert", {"policy", "params"});
      if (!x["policy"]) in.fail("expert.policy", "missing (a registered policy name, e.g. nh-orca)");
      c.expert.policy = in.text(x["policy"], "expert.policy");
      if (const auto pp = x["params"]) {
        if (!pp.IsMap()) in.fail("expert.params", "expected a mapping");
        for (const auto& kv : pp) {
          const std::string k = kv.first.Scalar();
          if (c.expert.params.count(k)) in.fail("expert.params." + k, "given twice");
          c.expert.params[k] = in.text(kv.second, "expert.params." + k);
        }
      }
    }
    const auto st = root["stages"];
    if (!st || !st.IsSequence() || st.size() == 0) in.fail("stages", "missing or empty (a sequence of stages)");
    std::int64_t total = 0;
    for (std::size_t k = 0; k < st.size(); ++k) {
      const std::string f = "stages[" + std::to_string(k) + "]";
      in.keys(st[k], f, {"name", "iterations", "envs", "horizon", "lr", "imitation", "bc", "emphasis", "self_guard", "critic_only", "approach",
                              "approach_clearance", "scenes"});
      Stage s;
      s.name = st[k]["name"] ? in.text(st[k]["name"], f + ".name") : "stage" + std::to_string(k + 1);
      if (!st[k]["iterations"]) in.fail(f + ".iterations", "missing");
      s.iterations = in.integer(st[k]["iterations"], f + ".iterations", 1, 10000000);
      // The stages' sum must fit the iteration counter (it wrapped).
      if (total + s.iterations > 100000000)
        in.fail(f + ".iterations", "the stages add up to more than 100000000 iterations");
      total += s.iterations;
      if (st[k]["envs"]) s.envs = in.integer(st[k]["envs"], f + ".envs", 1, 256);
      if (st[k]["horizon"]) s.horizon = in.integer(st[k]["horizon"], f + ".horizon", 1, 100000);
      if (st[k]["lr"]) s.lr = in.num(st[k]["lr"], f + ".lr", 1e-8, 1.0);
      if (const auto im = st[k]["imitation"]) {
        in.keys(im, f + ".imitation", {"beta", "beta_end", "anneal"});
        s.imitation = true;
        if (im["beta"]) s.beta = in.num(im["beta"], f + ".imitation.beta", 0.0, 1.0);
        s.beta_end = im["beta_end"] ? in.num(im["beta_end"], f + ".imitation.beta_end", 0.0, 1.0) : s.beta;
        if (im["anneal"]) s.anneal = in.integer(im["anneal"], f + ".imitation.anneal", 1, 10000000);
      }
      if (st[k]["bc"]) s.bc = in.num(st[k]["bc"], f + ".bc", 0.0, 1e3);
      if (s.imitation && s.bc > 0.0) in.fail(f + ".bc", "an imitation stage has no PPO loss to add it to");
      if (st[k]["emphasis"]) {
        s.emphasis = in.num(st[k]["emphasis"], f + ".emphasis", 0.0, 1e3);
        if (s.emphasis > 0.0 && !s.needs_labels())
          in.fail(f + ".emphasis", "weights the imitation loss: needs imitation or bc in the stage");
      }
      if (st[k]["self_guard"]) {
        s.self_guard = in.num(st[k]["self_guard"], f + ".self_guard", 0.0, 0.49);
        if (s.self_guard > 0.0 && (s.imitation || !(s.bc > 0.0)))
          in.fail(f + ".self_guard", "labels the bc loss of a PPO stage: needs bc > 0 and no imitation");
      }
      if (st[k]["critic_only"]) {
        s.critic_only = in.boolean(st[k]["critic_only"], f + ".critic_only");
        if (s.critic_only && s.needs_labels())
          in.fail(f + ".critic_only", "cannot be combined with imitation or bc (they train the actor)");
      }
      s.approach_path = c.approach_path;
      if (st[k]["approach"]) {
        const std::string a = in.text(st[k]["approach"], f + ".approach");
        if (a != "straight" && a != "path")
          in.fail(f + ".approach", "must be straight (the paper's) or path (round the static obstacles)");
        s.approach_path = a == "path";
      }
      if (st[k]["approach_clearance"]) {
        s.approach_clearance = in.num(st[k]["approach_clearance"], f + ".approach_clearance", 0.0, 10.0);
        if (!s.approach_path || c.obs.guide)
          in.fail(f + ".approach_clearance", "the margin of the reward's own path: needs approach: path and no guide");
      }
      if (s.needs_expert() && c.expert.policy.empty())
        in.fail(f, "imitation needs an expert (top-level `expert: {policy: ..., params: ...}`)");
      const auto sc = st[k]["scenes"];
      if (!sc || !sc.IsSequence() || sc.size() == 0) in.fail(f + ".scenes", "missing or empty");
      for (std::size_t j = 0; j < sc.size(); ++j) {
        const std::string g = f + ".scenes[" + std::to_string(j) + "]";
        in.keys(sc[j], g, {"family", "agents", "weight"});
        SceneMix m;
        if (!sc[j]["family"]) in.fail(g + ".family", "missing");
        m.family = in.text(sc[j]["family"], g + ".family");
        m.agents = sc[j]["agents"] ? in.integer(sc[j]["agents"], g + ".agents", 1, 1000) : 20;
        m.weight = sc[j]["weight"] ? in.num(sc[j]["weight"], g + ".weight", 1e-9, 1e9) : 1.0;
        try {
          generate_scenario(m.family, m.agents, 0);  // checks family and count now, not hours later
        } catch (const Error& e) {
          in.fail(g, e.message());
        }
        s.scenes.push_back(m);
      }
      c.stages.push_back(s);
    }
  } catch (const YAML::Exception& e) {
    in.fail("", std::string("malformed configuration: ") + e.msg);
  }
  return c;
}

}  // namespace mnav::policies
