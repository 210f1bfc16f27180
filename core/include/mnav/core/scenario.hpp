// Scenario files (YAML; schema in docs/scenario-format.md) and the paper's
// five benchmark families.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mnav/core/export.hpp"
#include "mnav/core/limits.hpp"
#include "mnav/core/scene.hpp"
#include "mnav/core/types.hpp"

namespace mnav {

/// A policy by registry name with parameter values as text; validated
/// against the registry's declared parameters when the simulation is built.
struct PolicySpec {
  std::string type = "straight";
  std::map<std::string, std::string> params;
  bool operator==(const PolicySpec&) const = default;
};

struct AgentSpec {
  Vec2 start;
  double theta = 0.0;  ///< rad, initial heading
  Vec2 goal;
  AgentParams params;
  std::optional<PolicySpec> policy;  ///< overrides the scenario's policy
};

struct Scenario {
  std::string name = "scenario";
  std::string source;  ///< file it came from ("" for generated), used in errors
  SceneConfig config;
  AgentParams robot;   ///< defaults for every agent
  std::vector<AgentSpec> agents;
  std::vector<Polygon> obstacles;  ///< normalised, CCW
  PolicySpec policy;
  std::uint64_t seed = 0;
};

/// Limits that keep absurd files from exhausting the machine.
struct ScenarioLimits {
  /// The defaults are the limits of every way in (mnav/core/limits.hpp): a
  /// caller may lower them for one read; the scene itself refuses beyond them.
  std::size_t max_agents = limits::kMaxAgents;
  std::size_t max_obstacles = limits::kMaxObstacles;
  std::size_t max_vertices = limits::kMaxVertices;  ///< summed over obstacles
  double max_coordinate = limits::kMaxCoordinate;   ///< m
  double max_steps = limits::kMaxSteps;             ///< time_limit / dt
  std::size_t max_file_bytes = limits::kMaxFileBytes;
};

/// Parses YAML text. `source` names the file in error messages. Throws
/// mnav::Error naming the field for syntax errors, missing, mistyped or
/// unknown fields, non-finite or out-of-range numbers, invalid polygons,
/// overlapping starts and starts or goals inside obstacles.
MNAV_CORE_API Scenario parse_scenario(const std::string& yaml, const std::string& source,
                                      const ScenarioLimits& limits = {});
/// Refuses YAML text that yaml-cpp 0.7 would loop on forever instead of
/// reporting (found by fuzzing, docs/reliability.md): a ',' that begins a
/// token outside any flow collection (",a", "[a]\n,'b'"), which YAML does
/// not allow anyway (',' cannot start a plain scalar), and lines holding
/// more than 20 000 flow items (yaml-cpp keeps a whole line's tokens in
/// memory, about 300 bytes each). Throws mnav::Error naming `source` and
/// the line. Every mnav YAML reader calls it first.
MNAV_CORE_API void check_yaml_text(const std::string& yaml, const std::string& source);
/// Reads and parses a file.
MNAV_CORE_API Scenario load_scenario(const std::string& path, const ScenarioLimits& limits = {});
/// Checks a scenario built in code the same way parse_scenario checks files.
MNAV_CORE_API void validate_scenario(const Scenario& s, const ScenarioLimits& limits = {});
/// Writes YAML that parse_scenario reads back to the same Scenario
/// (numbers printed with 17 significant digits).
MNAV_CORE_API std::string to_yaml(const Scenario& s);
/// The compact form of generate_scenario(family, agents, seed) (or of `s`
/// made from it with another name, policy, robot or timing): `s`'s header
/// and `generate: {family, agents, seed}` instead of the agent and obstacle
/// lists. Loading it runs the generator, so a million agents load as fast
/// as the generator places them.
MNAV_CORE_API std::string to_yaml_generated(const Scenario& s, const std::string& family, int agents,
                                            std::uint64_t seed);

/// Builds the Scene of a scenario (no policies).
MNAV_CORE_API Scene make_scene(const Scenario& s);

// ---- the paper's benchmark families (geometry in docs/scenarios.md) -------

/// Names: circle, corridor, room, random, evacuation.
MNAV_CORE_API const std::vector<std::string>& scenario_families();
/// Training-only families (the paper's curriculum, Section IV-D, and the
/// tight-space situations it lacks): `free`, `passage`, `passages`, `swap`,
/// `hallway`, `junction`, `doorway`, `clutter` (docs/scenarios.md). Not part
/// of the benchmark tables, and never the tight-space test scenes.
MNAV_CORE_API const std::vector<std::string>& training_families();
/// The paper's agent counts for a family (Tables II and III); for the
/// training families, their default size.
MNAV_CORE_API std::vector<int> paper_agent_counts(const std::string& family);
/// Generates a family member. Same (family, agents, seed) -> same scenario.
/// Throws mnav::Error for an unknown family or an unsupported agent count.
MNAV_CORE_API Scenario generate_scenario(const std::string& family, int agents,
                                         std::uint64_t seed);

}  // namespace mnav
