// mnav check: a scenario's errors and warnings, and its drawing, without a run.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>

#include "cli.hpp"
#include "mnav/core/check.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/io.hpp"
#include "mnav/core/policy.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/simulation.hpp"

namespace mnav::app {

namespace {

// Each robot's shortest path as a trajectory of `samples` points spaced
// evenly along it, so the renderer draws starts, paths and goals.
Trajectory paths_as_trajectory(const std::vector<std::vector<Vec2>>& paths) {
  constexpr std::size_t samples = 200;
  Trajectory tr;
  tr.agents = paths.size();
  for (std::size_t k = 0; k < samples; ++k) tr.t.push_back(static_cast<double>(k));
  const std::size_t total = samples * paths.size();
  tr.x.resize(total);
  tr.y.resize(total);
  tr.theta.assign(total, 0.0f);
  tr.v.assign(total, 0.0f);
  tr.w.assign(total, 0.0f);
  tr.status.assign(total, AgentStatus::Active);
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const auto& p = paths[i];
    std::vector<double> at{0.0};  // length along the path at each vertex
    for (std::size_t q = 1; q < p.size(); ++q) at.push_back(at.back() + norm(p[q] - p[q - 1]));
    std::size_t leg = 0;
    for (std::size_t k = 0; k < samples; ++k) {
      const double d = at.back() * static_cast<double>(k) / static_cast<double>(samples - 1);
      while (leg + 2 < p.size() && at[leg + 1] < d) ++leg;
      const double len = at[leg + 1] - at[leg];
      const double u = len > 0.0 ? std::clamp((d - at[leg]) / len, 0.0, 1.0) : 1.0;
      const Vec2 q = p[leg] + (p[leg + 1] - p[leg]) * u;
      tr.x[k * paths.size() + i] = static_cast<float>(q.x);
      tr.y[k * paths.size() + i] = static_cast<float>(q.y);
    }
    tr.status[(samples - 1) * paths.size() + i] = AgentStatus::Arrived;
  }
  return tr;
}

// The policies the file names, built as a run builds them (each distinct
// type and parameters once): an unknown policy, a bad parameter or weights
// that do not load are the file's errors too.
void check_policies(const Scenario& s, const std::string& path) {
  std::set<std::pair<std::string, std::map<std::string, std::string>>> seen;
  auto build = [&](const PolicySpec& spec, const std::string& field) {
    if (!seen.insert({spec.type, spec.params}).second) return;
    try {
      registries().policies.create(spec.type, spec.params, field);
    } catch (const Error& e) {
      throw e.in_file(path);
    } catch (const std::bad_alloc&) {
      throw;
    } catch (const std::exception& e) {
      throw Error(path, field, "policy '" + spec.type + "' could not be created: " + e.what());
    }
  };
  for (std::size_t i = 0; i < s.agents.size(); ++i)
    if (s.agents[i].policy) build(*s.agents[i].policy, "agents[" + std::to_string(i) + "].policy");
    else build(s.policy, "policy");
}

}  // namespace

int cmd_check(const std::vector<std::string>& argv) {
  Args a(argv, {"--strict"}, {"--out"}, {});
  if (a.positional().size() != 1) throw Error("", "SCENARIO", "mnav check needs one scenario file");
  const std::string path = a.positional()[0];
  const auto out = a.get("--out");
  const bool svg = out && out->size() > 4 && out->compare(out->size() - 4, 4, ".svg") == 0;
  const bool png = out && out->size() > 4 && out->compare(out->size() - 4, 4, ".png") == 0;
  if (out && !svg && !png) throw Error("", "--out", "a .png or .svg file, got '" + *out + "'");
  if (out) renderer();  // before the work: a missing renderer costs nothing
  const Scenario s = load_scenario(path);  // the file's errors: one line, exit 2
  check_policies(s, path);
  const auto warnings = check_scenario(s);
  std::printf("%s: %zu robots, %zu obstacles: valid\n", path.c_str(), s.agents.size(), s.obstacles.size());
  for (const auto& w : warnings) std::printf("warning: %s: %s: %s\n", path.c_str(), w.field.c_str(), w.message.c_str());
  std::printf("%zu warning%s\n", warnings.size(), warnings.size() == 1 ? "" : "s");
  if (out) {
    const Scene scene = make_scene(s);
    const Trajectory tr = paths_as_trajectory(shortest_paths(s));
    const std::string title = s.name + " | shortest paths | " + std::to_string(warnings.size()) + " warnings";
    OutputFiles files;
    files.add(*out, svg ? renderer().trajectory_svg(scene, tr, title) : renderer().trajectory_png(scene, tr, title));
    files.commit();
  }
  return a.has("--strict") && !warnings.empty() ? 1 : 0;
}

}  // namespace mnav::app
