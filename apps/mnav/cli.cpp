#include "cli.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "mnav/baselines/baselines.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/params.hpp"
#include "mnav/core/plugin_loader.hpp"
#include "mnav/maps/maps.hpp"
#include "mnav/policies/policies.hpp"
#include "mnav/sensors/sensors.hpp"

namespace mnav::app {

namespace {
bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}
}  // namespace

Args::Args(const std::vector<std::string>& argv, std::vector<std::string> flags,
           std::vector<std::string> single, std::vector<std::string> multi) {
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.size() < 3 || a.rfind("--", 0) != 0) {
      if (a.size() > 1 && a[0] == '-' && a != "-") throw Error("", a, "unknown option");
      pos_.push_back(a);
      continue;
    }
    std::string name = a, value;
    bool inline_value = false;
    if (auto eq = a.find('='); eq != std::string::npos) {
      name = a.substr(0, eq);
      value = a.substr(eq + 1);
      inline_value = true;
    }
    if (contains(flags, name)) {
      if (inline_value) throw Error("", name, "takes no value");
      opts_[name].push_back("true");
      continue;
    }
    const bool is_single = contains(single, name), is_multi = contains(multi, name);
    if (!is_single && !is_multi) {
      std::string known;
      for (const auto* group : {&flags, &single, &multi})
        for (const auto& o : *group) known += (known.empty() ? "" : " ") + o;
      throw Error("", name, "unknown option (this command takes: " + (known.empty() ? "none" : known) + ")");
    }
    if (!inline_value) {
      if (i + 1 >= argv.size()) throw Error("", name, "needs a value");
      value = argv[++i];
    }
    if (is_single && opts_.count(name)) throw Error("", name, "given twice");
    opts_[name].push_back(value);
  }
}

bool Args::has(const std::string& opt) const { return opts_.count(opt) != 0; }

std::optional<std::string> Args::get(const std::string& opt) const {
  auto it = opts_.find(opt);
  if (it == opts_.end()) return std::nullopt;
  return it->second.back();
}

std::vector<std::string> Args::all(const std::string& opt) const {
  auto it = opts_.find(opt);
  return it == opts_.end() ? std::vector<std::string>{} : it->second;
}

long long Args::get_int(const std::string& opt, long long def, long long lo, long long hi) const {
  auto v = get(opt);
  if (!v) return def;
  long long x = 0;
  if (!parse_integer(*v, x)) throw Error("", opt, "expected an integer, got '" + *v + "'");
  if (x < lo || x > hi)
    throw Error("", opt, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + *v);
  return x;
}

std::vector<std::string> Args::list(const std::string& opt) const {
  std::vector<std::string> out;
  for (const auto& v : all(opt)) {
    std::size_t pos = 0;
    while (pos <= v.size()) {
      const std::size_t end = std::min(v.find(',', pos), v.size());
      if (end > pos) out.push_back(v.substr(pos, end - pos));
      pos = end + 1;
    }
  }
  return out;
}

std::map<std::string, std::string> Args::params() const {
  std::map<std::string, std::string> p;
  for (const auto& kv : all("--param")) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw Error("", "--param", "expected NAME=VALUE, got '" + kv + "'");
    if (!p.emplace(kv.substr(0, eq), kv.substr(eq + 1)).second)
      throw Error("", "--param", "'" + kv.substr(0, eq) + "' given twice");
  }
  return p;
}

std::string metrics_table(const Metrics& m, const std::string& scenario, const std::string& policy,
                          std::uint64_t seed) {
  auto f = [](double v, const char* unit) {
    char b[64];
    if (!std::isfinite(v)) return std::string("-");
    std::snprintf(b, sizeof b, "%.3f%s", v, unit);
    return std::string(b);
  };
  char head[512];
  std::snprintf(head, sizeof head, "scenario %s | policy %s | seed %llu | agents %u | steps %llu | time %.1f s\n",
                scenario.c_str(), policy.c_str(), static_cast<unsigned long long>(seed), m.agents,
                static_cast<unsigned long long>(m.steps), m.sim_time);
  std::string s = head;
  s += "  success rate    " + f(m.success_rate, "") + "\n";
  s += "  collision rate  " + f(m.collision_rate, "") + "\n";
  s += "  stuck rate      " + f(m.stuck_rate, "") + "\n";
  s += "  extra time      " + f(m.extra_time, " s") + "\n";
  s += "  average speed   " + f(m.average_speed, " m/s") + "\n";
  s += "  makespan        " + f(m.makespan, " s") + "\n";
  return s;
}

Registries& registries() {
  static Registries r = [] {
    Registries reg;
    baselines::register_baselines(reg);
    sensors::register_sensors(reg);
    maps::register_maps(reg);
    policies::register_policies(reg);
    return reg;
  }();
  return r;
}

void load_plugins(const std::vector<std::string>& files) {
  if (const char* env = std::getenv("MNAV_PLUGIN_PATH")) load_plugin_path(env, registries());
  for (const auto& f : files) load_plugin(f, registries());
}

}  // namespace mnav::app
