// mnav scenario / mnav plugins
#include <cstdio>

#include "cli.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/limits.hpp"
#include "mnav/core/params.hpp"
#include "mnav/core/policy.hpp"
#include "mnav/core/scenario.hpp"

namespace mnav::app {

int cmd_scenario(const std::vector<std::string>& argv) {
  Args a(argv, {"--compact"}, {"--agents", "--seed", "--policy"}, {"--param"});
  if (a.positional().size() != 1)
    throw Error("", "FAMILY", "mnav scenario needs one family: circle, corridor, room, random, evacuation");
  const std::string family = a.positional()[0];
  paper_agent_counts(family);  // unknown family -> error listing them
  if (!a.has("--agents")) throw Error("", "--agents", "missing (number of agents)");
  const int n = static_cast<int>(a.get_int("--agents", 0, 1, static_cast<long long>(limits::kMaxAgents)));
  const auto seed = static_cast<std::uint64_t>(a.get_int("--seed", 0, 0, static_cast<long long>(limits::kMaxSeed)));
  Scenario s = generate_scenario(family, n, seed);
  if (auto p = a.get("--policy")) {
    // Built as a run builds it: the file written is one it takes.
    Params::resolve(registries().policies.at(*p, "--policy").params, a.params(), "--param.");
    try {
      registries().policies.create(*p, a.params(), "--param");
    } catch (const Error& e) {
      // A factory's own fields are its parameters' ("params.laser.sensor").
      const std::string f = e.field();
      if (!e.file().empty() || f.rfind("--", 0) == 0) throw;
      throw Error("", "--param." + (f.rfind("params.", 0) == 0 ? f.substr(7) : f), e.message());
    }
    s.policy = PolicySpec{*p, a.params()};
  } else if (!a.params().empty()) {
    throw Error("", "--param", "needs --policy (the parameters are the policy's)");
  }
  // Beyond 100 000 agents the agent list would pass the file-size limit
  // of a scenario: the compact form (the generator and its parameters).
  const bool compact = a.has("--compact") || n > 100000;
  if (compact && !a.has("--compact"))
    std::fprintf(stderr, "mnav scenario: %d agents: written in the compact form (generate:)\n", n);
  std::fputs((compact ? to_yaml_generated(s, family, n, seed) : to_yaml(s)).c_str(), stdout);
  return 0;
}

namespace {

template <class T>
void list(const Registry<T>& reg, const char* heading) {
  std::printf("%s:\n", heading);
  const auto entries = reg.entries();
  if (entries.empty()) std::printf("  (none)\n");
  for (const auto* e : entries) {
    std::printf("  %-14s %s  [%s]\n", e->name.c_str(), e->description.c_str(), e->origin.c_str());
    for (const auto& p : e->params) {
      std::string range;
      if (p.type == ParamType::Int || p.type == ParamType::Double) {
        char b[96];
        std::snprintf(b, sizeof b, " in [%g, %g]", p.min, p.max);
        range = b;
      } else if (!p.choices.empty()) {
        range = " one of {";
        for (std::size_t k = 0; k < p.choices.size(); ++k) range += (k ? ", " : "") + p.choices[k];
        range += "}";
      }
      std::printf("      %-18s %-6s default %s%s%s  %s\n", p.name.c_str(), to_string(p.type),
                  to_string(p.default_value).c_str(), range.c_str(),
                  p.unit.empty() ? "" : (" " + p.unit).c_str(), p.description.c_str());
    }
  }
}

}  // namespace

int cmd_plugins(const std::vector<std::string>& argv) {
  Args a(argv, {}, {}, {});
  if (!a.positional().empty()) throw Error("", a.positional()[0], "unexpected argument");
  list(registries().policies, "policies");
  list(registries().maps, "map encoders");
  list(registries().sensors, "sensors");
  return 0;
}

}  // namespace mnav::app
