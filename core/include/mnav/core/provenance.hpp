// What every result records about where it came from: the mnav version and
// commit, the scenario file and its hash, each policy's parameters as
// written and as resolved, its plugin module and weights with their hashes,
// and each robot's outcome (docs/results.md, "Provenance").
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "mnav/core/export.hpp"
#include "mnav/core/metrics.hpp"
#include "mnav/core/scene.hpp"
#include "mnav/core/simulation.hpp"

namespace mnav {

/// The version of this mnav (project(VERSION)), e.g. "0.2.0".
MNAV_CORE_API const char* version();
/// The git commit it was built from, with "-dirty" when the tree had
/// uncommitted changes; "unknown" outside a git checkout.
MNAV_CORE_API const char* git_commit();

/// Where a run's scenario came from: a file (with the SHA-256 of its bytes)
/// or a generated family (with the SHA-256 of its YAML, to_yaml).
struct ScenarioSource {
  std::string file;    ///< the path as given, or "" for a generated scene
  std::string family;  ///< the family of a generated scene, or ""
  std::string embedded;  ///< the name of the scenario built into mnav (mnav compare without a file), or ""
  int agents = 0;      ///< a generated scene's count
  std::string sha256;  ///< of the file, or of the generated YAML
};

/// The source of a scenario file (hashing it).
MNAV_CORE_API ScenarioSource scenario_file_source(const std::string& path);
/// The source of a generated family scene.
MNAV_CORE_API ScenarioSource family_source(const std::string& family, int agents, const Scenario& generated);

/// A shell command that reruns the episode: `mnav run FILE --policy SPEC
/// --seed S`; for a generated scene `mnav scenario FAMILY --agents N
/// --seed S > F && mnav run F ...`; for the built-in one `mnav compare
/// --policies SPEC --seed S`.
MNAV_CORE_API std::string rerun_command(const ScenarioSource& src, const std::vector<PolicyProvenance>& policies,
                                        bool policy_overridden, std::uint64_t seed);

/// metrics.json: the metrics (as to_json), then "provenance" (version,
/// commit, scenario source, every policy group, the rerun command) and
/// "robots" (per robot: outcome, end time, path length, what it hit), and
/// last, with a finite `wall_seconds`, the wall time as to_json writes it.
MNAV_CORE_API std::string run_json(const Metrics& m, const Scene& scene, const std::string& scenario_name,
                                   const std::string& policy_label, std::uint64_t seed, const ScenarioSource& src,
                                   const std::vector<PolicyProvenance>& policies, bool policy_overridden,
                                   double wall_seconds = std::numeric_limits<double>::quiet_NaN());

/// The provenance columns of episodes.csv and summary.csv, in order, and
/// one row's values (CSV-quoted where needed).
MNAV_CORE_API std::string provenance_csv_header();
MNAV_CORE_API std::string provenance_csv_row(const ScenarioSource& src, const std::vector<PolicyProvenance>& policies);

}  // namespace mnav
