#include "cli.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "mnav/core/error.hpp"
#include "mnav/core/params.hpp"
#include "mnav/core/plugin_loader.hpp"
#include "mnav/maps/maps.hpp"
#include "mnav/sensors/sensors.hpp"
#if MNAV_FULL_TOOL
#include "mnav/baselines/baselines.hpp"
#if MNAV_HAVE_POLICIES
#include "mnav/policies/policies.hpp"
#endif
#endif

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
    // Every item named: an empty list or an empty item (a stray comma) is a
    // typo, not a request for the default.
    std::size_t pos = 0;
    while (pos <= v.size()) {
      const std::size_t end = std::min(v.find(',', pos), v.size());
      if (end == pos)
        throw Error("", opt, v.empty() ? "an empty list" : "an empty item in '" + v + "' (a stray comma?)");
      out.push_back(v.substr(pos, end - pos));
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

std::vector<PolicyVariant> policy_variants(const std::vector<std::string>& items, const std::string& flag) {
  std::vector<PolicyVariant> out;
  auto add_param = [&](PolicyVariant& v, const std::string& kv) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw Error("", flag, "expected NAME:PARAM=VALUE, got '" + v.label + "' ('" + kv + "' is not PARAM=VALUE)");
    if (!v.params.emplace(kv.substr(0, eq), kv.substr(eq + 1)).second)
      throw Error("", flag, "'" + v.label + "': parameter '" + kv.substr(0, eq) + "' given twice");
  };
  for (const auto& item : items) {
    const auto colon = item.find(':'), eq = item.find('=');
    if (eq != std::string::npos && (colon == std::string::npos || eq < colon)) {
      // K=V after a comma: more parameters of the variant before it.
      if (out.empty()) throw Error("", flag, "'" + item + "' is a parameter, but no policy comes before it");
      out.back().label += "," + item;
      add_param(out.back(), item);
      continue;
    }
    PolicyVariant v;
    v.label = item;
    v.name = item.substr(0, colon);
    if (v.name.empty()) throw Error("", flag, "'" + item + "': no policy name before ':'");
    if (colon != std::string::npos) {
      std::size_t pos = colon + 1;
      while (pos <= item.size()) {
        const std::size_t end = std::min(item.find(':', pos), item.size());
        add_param(v, item.substr(pos, end - pos));
        pos = end + 1;
      }
    }
    out.push_back(std::move(v));
  }
  for (std::size_t i = 0; i < out.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (out[i].label == out[j].label) throw Error("", flag, "'" + out[i].label + "' given twice");
  return out;
}

void resolve_variant(PolicyVariant& v, const std::map<std::string, std::string>& common, const std::string& flag,
                     std::map<std::string, bool>* declared) {
  const auto& entry = registries().policies.at(v.name, flag);
  auto declares = [&](const std::string& k) {
    return std::any_of(entry.params.begin(), entry.params.end(), [&](const ParamSpec& p) { return p.name == k; });
  };
  for (const auto& [k, val] : v.params)
    if (!declares(k))
      throw Error("", flag, "'" + v.label + "': policy '" + v.name + "' has no parameter '" + k + "'");
  // Validate the variant's own values, then --param's, each naming its flag.
  Params::resolve(entry.params, v.params, flag + "[" + v.label + "].");
  std::map<std::string, std::string> merged = v.params;
  for (const auto& [k, val] : common)
    if (declares(k)) {
      Params::resolve(entry.params, {{k, val}}, "--param ");
      merged.emplace(k, val);
      if (declared) (*declared)[k] = true;
    }
  v.params = std::move(merged);
  // A declared policy's module (libtorch for the learned ones) is opened
  // here, on the main thread, before any episode runs.
  registries().policies.load(v.name, flag);
}

void check_common_params(const std::map<std::string, std::string>& common, const std::map<std::string, bool>& declared,
                         const std::vector<PolicyVariant>& variants) {
  std::string names;
  for (const auto& v : variants)
    if (names.find(v.name) == std::string::npos) names += (names.empty() ? "" : ", ") + v.name;
  for (const auto& [k, v] : common)
    if (!declared.count(k))
      throw Error("", "--param", "'" + k + "' is not a parameter of any of the policies given (" + names + ")");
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
  static Registries reg;
  static const bool once = [] {
#if MNAV_FULL_TOOL
    // mnav-learned (train, saliency): every family linked and registered.
    sensors::register_sensors(reg);
    maps::register_maps(reg);
    baselines::register_baselines(reg);
#if MNAV_HAVE_POLICIES
    policies::register_policies(reg);
#endif
#else
    // mnav: the families (policies, maps, the laser) are plugin modules, declared from their
    // manifests and opened on first use (docs/plugins.md, "Built-in modules").
    declare_builtin_plugins(reg);
#endif
    return true;
  }();
  (void)once;
  return reg;
}

void load_plugins(const std::vector<std::string>& files) {
  if (const char* env = std::getenv("MNAV_PLUGIN_PATH")) load_plugin_path(env, registries());
  for (const auto& f : files) load_plugin(f, registries());
}

double step_timeout_option(const Args& a) {
  const auto v = a.get("--step-timeout");
  if (!v) return 0.0;
  double x = 0.0;
  if (!parse_number(*v, x) || !(x > 0.0 && x <= 1e6))
    throw Error("", "--step-timeout", "expected seconds in (0, 1e6], got '" + *v + "'");
  return x;
}

}  // namespace mnav::app
