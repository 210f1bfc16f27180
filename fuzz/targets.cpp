#include "targets.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <optional>
#include <fstream>

#include <unistd.h>

#include "mnav/baselines/baselines.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/metrics.hpp"
#include "mnav/core/plugin_loader.hpp"
#include "mnav/core/registry.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/maps/maps.hpp"
#include "mnav/policies/policies.hpp"
#include "mnav/sensors/sensors.hpp"
#include "train_config.hpp"
#include "weights.hpp"

namespace fs = std::filesystem;

namespace mnav::fuzz {

namespace {

void write(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

void scratch(Context& c, const char* name) {
  c.dir = (fs::temp_directory_path() / ("mnav-fuzz-" + std::string(name) + "-" + std::to_string(::getpid()))).string();
  fs::remove_all(c.dir);
  fs::create_directories(c.dir);
}

// A tiny local-drl training run (64 beams, one iteration, a checkpoint):
// the weights for the sidecar target and the directory for resume.
const char* kTinyConfig =
    "network: local-drl\nseed: 1\nthreads: 1\ncheckpoint_every: 1\nenvs: 1\nhorizon: 8\n"
    "laser: {beams: 64, frames: 3}\nppo: {epochs: 1, minibatch: 8}\n"
    "stages: [{iterations: 1, scenes: [{family: free, agents: 2}]}]\n";

void train_tiny(const Context& c) {
  write(fs::path(c.dir) / "tiny.yaml", kTinyConfig);
  policies::train({(fs::path(c.dir) / "tiny.yaml").string(), (fs::path(c.dir) / "run").string(), false, 1, true});
}

template <class F>
bool refused_or(F&& f) {
  try {
    f();
    return true;
  } catch (const Error&) {
    return false;
  }
}

// --- targets ---------------------------------------------------------------

void setup_plain(Context& c) { scratch(c, "parse"); }

bool run_scenario(Context&, const std::string& in) {
  return refused_or([&] { parse_scenario(in, "fuzz.yaml"); });
}

bool run_train_config(Context& c, const std::string& in) {
  const std::string p = (fs::path(c.dir) / "config.yaml").string();
  write(p, in);
  return refused_or([&] { policies::load_train_config(p); });
}

void setup_sidecar(Context& c) {
  scratch(c, "sidecar");
  train_tiny(c);
}

bool run_sidecar(Context& c, const std::string& in) {
  const fs::path run = fs::path(c.dir) / "run";
  write(run / "fuzz.json", in);
  fs::copy_file(run / "model.pt", run / "fuzz.pt", fs::copy_options::overwrite_existing);
  return refused_or([&] { policies::load_weights((run / "fuzz.pt").string()); });
}

void setup_resume(Context& c) {
  scratch(c, "resume");
  train_tiny(c);
}

// The input's first line is checkpoints/latest, the rest log.csv; then the
// run resumes (with nothing left to train it writes the final model).
bool run_resume(Context& c, const std::string& in) {
  const fs::path run = fs::path(c.dir) / "run";
  const std::size_t nl = in.find('\n');
  write(run / "checkpoints" / "latest", in.substr(0, nl));
  write(run / "log.csv", nl == std::string::npos ? "" : in.substr(nl + 1));
  return refused_or([&] {
    policies::train({(fs::path(c.dir) / "tiny.yaml").string(), run.string(), true, 1, true});
  });
}

// Plugin directories: the input is a MNAV_PLUGIN_PATH-style list whose
// entries name directories of the scratch directory (no '/': a fuzzer must
// not dlopen the system's libraries), each holding a mix of files a user
// may have lying about: a good plugin, one with the wrong ABI, text named
// .so, an empty .so, plugins cut short (a copy interrupted: its segments
// would be mapped past the file's end), a loop of links.
void setup_plugin_path(Context& c) {
  scratch(c, "plugins");
  const fs::path d(c.dir);
  for (const char* sub : {"good", "bad", "mixed", "empty"}) fs::create_directories(d / sub);
  fs::copy_file(MNAV_FUZZ_GOOD_PLUGIN, d / "good" / "good.so");
  fs::copy_file(MNAV_FUZZ_WRONG_ABI_PLUGIN, d / "bad" / "wrong_abi.so");
  write(d / "bad" / "text.so", "not a plugin\n");
  write(d / "bad" / "zero.so", "");
  fs::copy_file(MNAV_FUZZ_GOOD_PLUGIN, d / "mixed" / "a_good.so");
  write(d / "mixed" / "b_text.so", "\x7f" "ELF garbage");
  write(d / "mixed" / "notes.txt", "ignored: not .so\n");
  fs::create_directories(d / "cut");
  std::ifstream good(MNAV_FUZZ_WRONG_ABI_PLUGIN, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(good)), std::istreambuf_iterator<char>());
  for (std::size_t n : {std::size_t{64}, std::size_t{1000}, std::size_t{5000}, bytes.size() * 3 / 4})
    write(d / "cut" / ("cut" + std::to_string(n) + ".so"), bytes.substr(0, std::min(n, bytes.size())));
  fs::create_directories(d / "loop");
  fs::create_symlink("b.so", d / "loop" / "a.so");
  fs::create_symlink("a.so", d / "loop" / "b.so");
}

bool run_plugin_path(Context& c, const std::string& in) {
  std::string list;
  std::size_t pos = 0;
  while (pos <= in.size()) {
    const std::size_t end = std::min(in.find(':', pos), in.size());
    std::string entry = in.substr(pos, end - pos);
    pos = end + 1;
    std::erase(entry, '/');
    std::erase(entry, '\0');
    if (entry == "." || entry == "..") entry.clear();
    if (!list.empty() || pos > 1) list += ':';
    if (!entry.empty()) list += (fs::path(c.dir) / entry).string();
  }
  Registries reg;
  return refused_or([&] { load_plugin_path(list, reg); });
}

// The live API: the input is a program. Its first byte seeds a small
// scene; then each operation is an opcode byte followed by argument bytes
// that pick agent ids and numbers from the edges (0, +-1e6 and just past
// it, +-1e300, NaN, +-inf, huge ids) or read raw doubles. Every call must
// either work or be refused with mnav::Error, and the scene must stay
// consistent for the queries and steps that follow.
struct LiveInput {
  const std::string& in;
  std::size_t at = 0;
  bool more() const { return at < in.size(); }
  unsigned byte() { return at < in.size() ? static_cast<unsigned char>(in[at++]) : 0u; }
  double number() {
    static const double edge[] = {0.0, 1.0, -1.0, 0.5, 2.5, 1e6, -1e6, 1e6 + 1.0, -1e6 - 1.0, 1e300, -1e300,
                                  1e-300, NAN, INFINITY, -INFINITY, 1e308, 3.14159, 0.12, 1e3, 1e3 + 1.0};
    const unsigned b = byte();
    if (b < 200) return edge[b % (sizeof edge / sizeof edge[0])];
    double v = 0.0;
    std::uint64_t bits = 0;
    for (int k = 0; k < 8; ++k) bits = bits << 8 | byte();
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  AgentId agent(std::size_t n) {
    const unsigned b = byte();
    switch (b % 8) {
      case 0: return n ? static_cast<AgentId>(n - 1) : 0;
      case 1: return static_cast<AgentId>(n);
      case 2: return static_cast<AgentId>(n + 1);
      case 3: return 0xFFFFFFFFu;
      case 4: return 0x80000000u;
      default: return static_cast<AgentId>(n ? (b / 8) % n : 0);
    }
  }
};

Registries& live_registries() {
  static Registries* reg = [] {
    auto* r = new Registries;
    baselines::register_baselines(*r);
    sensors::register_sensors(*r);
    maps::register_maps(*r);
    return r;
  }();
  return *reg;
}

void setup_live_api(Context& c) {
  scratch(c, "live");
  live_registries();
}

bool run_live_api(Context&, const std::string& in) {
  LiveInput x{in};
  static const char* kPolicies[] = {"straight", "orca", "nh-orca", "no-such-policy"};
  const unsigned first = x.byte();
  Scenario sc;
  try {
    sc = generate_scenario(first % 2 ? "circle" : "room", 4 + first % 5, first);
  } catch (const Error&) {
    return false;
  }
  RunOptions opt;
  opt.policy = kPolicies[(first / 8) % 3];
  Simulation sim(sc, live_registries(), opt);
  bool accepted = true;
  int steps = 0;
  auto call = [&](auto&& f) {
    try {
      f();
    } catch (const Error&) {
      accepted = false;
    }
  };
  while (x.more()) {
    const std::size_t n = sim.scene().num_agents();
    const unsigned op = x.byte() % 14;
    switch (op) {
      case 0: {
        AgentSpec a;
        a.start = {x.number(), x.number()};
        a.goal = {x.number(), x.number()};
        a.theta = x.number();
        a.params = sc.robot;
        if (x.byte() % 4 == 0) a.params.radius = x.number();
        if (x.byte() % 4 == 0) a.policy = PolicySpec{kPolicies[x.byte() % 4], {}};
        call([&] { sim.add_agent(a); });
        break;
      }
      case 1: call([&] { sim.remove_agent(x.agent(n)); }); break;
      case 2: {
        const AgentId i = x.agent(n);
        const Vec2 p{x.number(), x.number()};
        const double th = x.number();
        call([&] { sim.set_pose(i, p, th); });
        break;
      }
      case 3: {
        const AgentId i = x.agent(n);
        const Vec2 g{x.number(), x.number()};
        call([&] { sim.set_goal(i, g); });
        break;
      }
      case 4: {
        const AgentId i = x.agent(n);
        const double v = x.number(), w = x.number();
        call([&] { sim.set_velocity(i, v, w); });
        break;
      }
      case 5: {
        const AgentId i = x.agent(n);
        AgentParams p = sc.robot;
        p.radius = x.number();
        p.max_speed = x.number();
        p.max_angular = x.number();
        if (x.byte() % 2) p.kinematics = Kinematics::Holonomic;
        call([&] { sim.set_params(i, p); });
        break;
      }
      case 6: {
        const AgentId i = x.agent(n);
        PolicySpec spec{kPolicies[x.byte() % 4], {}};
        if (x.byte() % 3 == 0) spec.params["time_horizon"] = std::to_string(x.number());
        call([&] { sim.set_policy(i, spec); });
        break;
      }
      case 7:
      case 8:
        if (steps < 40) {
          ++steps;
          call([&] { sim.step(); });
        }
        break;
      case 9: call([&] { sim.scene().contacts(); }); break;
      case 10: {
        const Vec2 p{x.number(), x.number()};
        const double r = x.number();
        call([&] { sim.scene().agents_within(p, r, std::nullopt); });
        break;
      }
      case 11: {
        const Vec2 p{x.number(), x.number()};
        const std::size_t k = x.byte();
        call([&] { sim.scene().nearest_agents(p, k, std::nullopt); });
        break;
      }
      case 12: {
        const Vec2 o{x.number(), x.number()}, d{x.number(), x.number()};
        const double range = x.number();
        call([&] { sim.scene().ray_cast(o, d, range, std::nullopt); });
        break;
      }
      default:
        call([&] {
          compute_metrics(sim.scene());
          sim.scene().state_hash();
        });
        break;
    }
  }
  // Whatever was accepted, the scene still steps and is measured.
  call([&] { sim.step(); });
  compute_metrics(sim.scene());
  return accepted;
}

}  // namespace

const std::vector<Target>& targets() {
  static const std::vector<Target> all = {
      {"scenario", setup_plain, run_scenario,
       {"agents:", "obstacles:", "policy:", "params:", "start:", "goal:", "radius:", "dt:", "time_limit:",
        "robot:", "kinematics:", "holonomic", "seed:", "name:", "- ", "[", "]", "{", "}", ",", ": ", "\n", "  ",
        "...", "---", "%YAML 1.2", "!!str ", "!!int ", "&a ", "*a", "<<: ", "\"", "'", ".nan", ".inf", "-1",
        "1e308", "1e-310", "0x10", "+5", "\\u2028", "#"}},
      {"train_config", setup_plain, run_train_config,
       {"network:", "local-drl", "deepmnavigate", "stages:", "iterations:", "scenes:", "family:", "agents:",
        "weight:", "imitation:", "beta:", "bc:", "critic_only:", "true", "guide:", "reward:", "approach:", "path",
        "map:", "cells:", "extent:", "extra:", "motion", "laser:", "beams:", "ppo:", "lr:", "expert:", "{", "}",
        "[", "]", ",", ": ", "\n", "  ", "- ", "1e9", "-1", ".nan"}},
      {"sidecar", setup_sidecar, run_sidecar,
       {"\"format\"", "\"mnav-weights\"", "\"version\"", "\"network\"", "\"net\"", "\"map_cells\"", "\"beams\"",
        "\"obs\"", "\"laser\"", "\"guide\"", "\"obs_norm\"", "\"mean\"", "\"var\"", "\"count\"", "\"provenance\"",
        "\"model_bytes\"", "\"model_fnv1a64\"", "{", "}", "[", "]", ",", ":", "null", "true", "-1", "1e400",
        "4294967296", "512.7", "\"\""}},
      {"resume_log", setup_resume, run_resume,
       {"ckpt-0000001", "ckpt-", "../", "\n", ",", "0,", "1,", "-1,", "x,", "iteration,stage", "nan", "1e12"}},
      {"plugin_path", setup_plugin_path, run_plugin_path, {"good", "bad", "mixed", "empty", ":", "nosuch", "."}},
      {"live_api", setup_live_api, run_live_api,
       {std::string("\x00", 1), "\x07", "\x08", "\x09", "\x0a", "\x0d", "\xc8", "\xff", "\x0c", "\x0b",
        "\x10", "\x1b"}},
  };
  return all;
}

}  // namespace mnav::fuzz
