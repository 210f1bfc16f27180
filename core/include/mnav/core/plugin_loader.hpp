// Loading shared-library plugins (see <mnav/plugin/plugin.hpp> for the
// plugin side of the contract).
#pragma once

#include <string>
#include <vector>

#include "mnav/core/export.hpp"
#include "mnav/core/registry.hpp"

namespace mnav {

/// Version of the C entry-point contract. A plugin reporting another value
/// is refused. Bump when Registries, Policy, Sensor or MapEncoder change in
/// a binary-incompatible way.
inline constexpr unsigned kPluginAbiVersion = 2;  // 2: Policy::on_change (issue 13)

/// Opens one plugin file, checks its ABI version and lets it register its
/// entries into `registries`. Throws mnav::Error naming the file when it
/// cannot be opened, is not an mnav plugin, reports another ABI version, or
/// its registration fails. Loading the same file twice is a no-op.
MNAV_CORE_API void load_plugin(const std::string& path, Registries& registries);

/// Loads every `*.so` file (sorted by name) in the directories of a
/// colon-separated path list, e.g. the value of MNAV_PLUGIN_PATH. Missing
/// directories are skipped; a broken file is an error as in load_plugin.
/// Returns the files loaded.
MNAV_CORE_API std::vector<std::string> load_plugin_path(const std::string& path_list,
                                                        Registries& registries);

}  // namespace mnav
