// Provenance of results (provenance.hpp): version, commit, sources and their
// hashes, each policy group, each robot's outcome.
#include "mnav/core/provenance.hpp"

#include <cctype>
#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "mnav/core/hash.hpp"
#include "mnav/core/scenario.hpp"
#include "metrics_json.hpp"
#include "mnav_build_info.h"

namespace mnav {

const char* version() { return MNAV_VERSION_STRING; }
const char* git_commit() { return MNAV_GIT_COMMIT; }

ScenarioSource scenario_file_source(const std::string& path) {
  ScenarioSource s;
  s.file = path;
  s.sha256 = sha256_file(path);
  return s;
}

ScenarioSource family_source(const std::string& family, int agents, const Scenario& generated) {
  ScenarioSource s;
  s.family = family;
  s.agents = agents;
  s.sha256 = sha256_hex(to_yaml(generated));
  return s;
}

namespace {

// Single-quoted for a POSIX shell.
std::string shell_quote(const std::string& s) {
  bool plain = !s.empty();
  for (char c : s)
    plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || std::string("-_./:=,+@%").find(c) != std::string::npos);
  if (plain) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string pairs_text(const std::vector<std::pair<std::string, std::string>>& kv) {
  std::string s;
  for (const auto& [k, v] : kv) s += (s.empty() ? "" : ";") + k + "=" + v;
  return s;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string extra_value(const PolicyProvenance& p, const std::string& key) {
  for (const auto& [k, v] : p.extra)
    if (k == key) return v;
  return "";
}

}  // namespace

std::string rerun_command(const ScenarioSource& src, const std::vector<PolicyProvenance>& policies,
                          bool policy_overridden, std::uint64_t seed) {
  const bool one = policy_overridden && policies.size() == 1;
  if (!src.embedded.empty())
    return "mnav compare --policies " + shell_quote(one ? policies[0].spec() : std::string("straight")) + " --seed " +
           std::to_string(seed);
  std::string file = src.file, cmd;
  if (file.empty()) {
    file = src.family + "-" + std::to_string(src.agents) + ".yaml";
    cmd = "mnav scenario " + shell_quote(src.family) + " --agents " + std::to_string(src.agents) + " --seed " +
          std::to_string(seed) + " > " + shell_quote(file) + " && ";
  }
  cmd += "mnav run " + shell_quote(file);
  // One group given on the command line: its spec. Several (per-agent
  // policies of the file): the file says them.
  if (one) cmd += " --policy " + shell_quote(policies[0].spec());
  return cmd + " --seed " + std::to_string(seed);
}

std::string run_json(const Metrics& m, const Scene& scene, const std::string& scenario_name,
                     const std::string& policy_label, std::uint64_t seed, const ScenarioSource& src,
                     const std::vector<PolicyProvenance>& policies, bool policy_overridden, double wall_seconds) {
  using json = nlohmann::ordered_json;
  // The metrics; the wall time (a measurement) goes last, after the robots.
  json j = metrics_object(m, scenario_name, policy_label, seed);
  json pv;
  pv["mnav_version"] = version();
  pv["git_commit"] = git_commit();
  json sc;
  if (!src.file.empty()) {
    sc["file"] = src.file;
  } else if (!src.embedded.empty()) {
    sc["embedded"] = src.embedded;
  } else {
    sc["family"] = src.family;
    sc["agents"] = src.agents;
  }
  sc["sha256"] = src.sha256;
  pv["scenario"] = sc;
  pv["policies"] = json::array();
  for (const auto& p : policies) {
    json q;
    q["spec"] = p.spec();
    q["type"] = p.type;
    q["given"] = json::object();
    for (const auto& [k, v] : p.given) q["given"][k] = v;
    q["resolved"] = json::object();
    for (const auto& [k, v] : p.resolved) q["resolved"][k] = v;
    q["plugin"] = p.plugin;
    q["plugin_id"] = p.plugin_id;
    for (const auto& [k, v] : p.extra) q[k] = v;
    q["agents"] = p.agents;
    pv["policies"].push_back(std::move(q));
  }
  pv["rerun"] = rerun_command(src, policies, policy_overridden, seed);
  j["provenance"] = pv;
  json robots = json::array();
  for (AgentId i = 0; i < scene.num_agents(); ++i) {
    json r;
    r["id"] = i;
    r["outcome"] = to_string(scene.status(i));
    const double t = scene.end_time(i);
    r["time"] = t >= 0.0 && std::isfinite(t) ? json(t) : json(nullptr);
    r["path_length"] = scene.path_length(i);
    const CollisionPartner h = scene.collision_partner(i);
    if (h.kind == CollisionPartner::Kind::Agent)
      r["hit"] = {{"agent", h.index}};
    else if (h.kind == CollisionPartner::Kind::Obstacle)
      r["hit"] = {{"obstacle", h.index}};
    else
      r["hit"] = nullptr;
    robots.push_back(std::move(r));
  }
  j["robots"] = std::move(robots);
  add_wall_time(j, m, wall_seconds);
  return j.dump(2) + "\n";
}

std::string provenance_csv_header() {
  return "policy_spec,policy_params,plugin,plugin_id,weights,weights_sha256,scenario,scenario_sha256,mnav_version,"
         "git_commit";
}

std::string provenance_csv_row(const ScenarioSource& src, const std::vector<PolicyProvenance>& policies) {
  // Several groups (per-agent policies): their values joined with " + ".
  std::string spec, params, plugin, id, weights, wsha;
  for (const auto& p : policies) {
    const std::string sep = spec.empty() ? "" : " + ";
    spec += sep + p.spec();
    params += sep + pairs_text(p.resolved);
    plugin += sep + p.plugin;
    id += sep + p.plugin_id;
    weights += sep + extra_value(p, "weights");
    wsha += sep + extra_value(p, "weights_sha256");
  }
  const std::string scenario = !src.file.empty()       ? src.file
                               : !src.embedded.empty() ? "embedded:" + src.embedded
                                                       : src.family + "-" + std::to_string(src.agents);
  std::string row;
  for (const std::string& f : {spec, params, plugin, id, weights, wsha, scenario, src.sha256, std::string(version()),
                               std::string(git_commit())})
  {
    if (!row.empty()) row += ',';
    row += csv_field(f);
  }
  return row;
}

}  // namespace mnav
