// Command-line parsing and shared helpers of the mnav tool.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mnav/core/metrics.hpp"
#include "mnav/core/registry.hpp"

namespace mnav::app {

/// Parsed arguments of one subcommand: positionals and --options.
/// Every option must be declared; an unknown one is an error naming it.
class Args {
 public:
  /// `flags`: options without a value; `single`: options taking one value;
  /// `multi`: options that may repeat.
  Args(const std::vector<std::string>& argv, std::vector<std::string> flags,
       std::vector<std::string> single, std::vector<std::string> multi);

  const std::vector<std::string>& positional() const { return pos_; }
  bool has(const std::string& opt) const;
  std::optional<std::string> get(const std::string& opt) const;
  std::vector<std::string> all(const std::string& opt) const;

  long long get_int(const std::string& opt, long long def, long long lo, long long hi) const;
  /// "a,b,c" -> {a, b, c}
  std::vector<std::string> list(const std::string& opt) const;
  /// --param k=v ... -> {k: v}
  std::map<std::string, std::string> params() const;

 private:
  std::vector<std::string> pos_;
  std::map<std::string, std::vector<std::string>> opts_;
};

/// Human-readable metrics block.
std::string metrics_table(const Metrics& m, const std::string& scenario, const std::string& policy,
                          std::uint64_t seed);

/// Registries with every built-in plus plugins from MNAV_PLUGIN_PATH and
/// --plugin files.
Registries& registries();
void load_plugins(const std::vector<std::string>& files);

int cmd_run(const std::vector<std::string>& argv);
int cmd_compare(const std::vector<std::string>& argv);
int cmd_bench(const std::vector<std::string>& argv);
int cmd_scenario(const std::vector<std::string>& argv);
int cmd_plugins(const std::vector<std::string>& argv);
int cmd_observe(const std::vector<std::string>& argv);
int cmd_train(const std::vector<std::string>& argv);

}  // namespace mnav::app
