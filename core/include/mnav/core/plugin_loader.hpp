// Loading shared-library plugins (see <mnav/plugin/plugin.hpp> for the
// plugin side of the contract).
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "mnav/core/export.hpp"
#include "mnav/core/registry.hpp"

namespace mnav {

/// Version of the C entry-point contract. A plugin reporting another value
/// is refused. Bump when Registries, Policy, Sensor or MapEncoder change in
/// a binary-incompatible way.
inline constexpr unsigned kPluginAbiVersion = 5;  // 2: Policy::on_change; 3: declared entries;
                                                  // 4: Params::registries, Sensor::forget;
                                                  // 5: StepContext::neighbor_cache (0.2.0)

/// What must match between mnav and a plugin besides the ABI version, as
/// "key=value" words: the compiler's C++ ABI (__GXX_ABI_VERSION), the
/// standard library's string ABI (_GLIBCXX_USE_CXX11_ABI), and the sizes
/// of the types that cross the boundary (std::string, std::vector, std::map,
/// std::function, ParamSpec, the registry entries, Registries). Inline, so a
/// plugin computes it with its own compiler and headers (MNAV_PLUGIN exports
/// it as mnav_plugin_build_abi) and the loader with mnav's.
inline std::string plugin_build_abi_string();

/// Opens one plugin file, checks its ABI version and lets it register its
/// entries into `registries`. Throws mnav::Error naming the file when it
/// cannot be opened, is not an mnav plugin, reports another ABI version, or
/// its registration fails. Loading the same file twice is a no-op.
MNAV_CORE_API void load_plugin(const std::string& path, Registries& registries);

/// Loads every `*.so` file (sorted by name) in the directories of a
/// colon-separated path list, e.g. the value of MNAV_PLUGIN_PATH. A file
/// with a manifest beside it (manifest_path) is declared from the manifest
/// and opened on first use; others are loaded now. A directory that does
/// not exist is an error naming MNAV_PLUGIN_PATH; a broken file is an error
/// as in load_plugin. Returns the files loaded or declared.
MNAV_CORE_API std::vector<std::string> load_plugin_path(const std::string& path_list,
                                                        Registries& registries);

// ---- manifests (docs/plugins.md, "Manifests") ----------------------------
// A manifest is a JSON file beside a plugin module, `NAME.manifest.json`
// for `NAME.so`, listing what the module registers: each entry's kind,
// name, description and declared parameters, and the ABI version. Reading
// it declares those entries (Registry::declare) without opening the module,
// so listing and checking parameters cost no dlopen; the module is opened
// when an entry is first created. Manifests are written at build time by
// `mnav plugins --write-manifest MODULE.so` (mnav_add_plugin does it).

/// Which build of a module file this is: "build-id:HEX" (its ELF GNU build
/// id, which installing keeps) or, for a file without one, "sha256:HEX".
/// A manifest records it; when the module's differs, the manifest is stale
/// and the module is opened instead (with a one-line warning on stderr).
MNAV_CORE_API std::string module_identity(const std::string& module);

/// `dir/NAME.manifest.json` for `dir/NAME.so`.
MNAV_CORE_API std::string manifest_path(const std::string& module);

/// The manifest of what `module` registers: the module is loaded into a
/// fresh Registries and its entries written out.
MNAV_CORE_API std::string make_manifest(const std::string& module);

/// Declares the entries of a manifest (the module is the file it names,
/// beside it). mnav::Error naming the manifest file and field when it is
/// not valid JSON, has another ABI version, names no module file or one
/// that does not exist, or an entry is malformed. Nothing is declared then.
MNAV_CORE_API void declare_from_manifest(const std::string& manifest, Registries& registries);

/// Where mnav's own plugin modules are: `mnav/plugins` beside the core
/// library this code was loaded from (build tree or any install prefix), or
/// MNAV_BUILTIN_PLUGIN_DIR when set.
MNAV_CORE_API std::string builtin_plugin_dir();

/// Declares the entries of every manifest in builtin_plugin_dir(); returns
/// how many modules were declared (0 when the directory does not exist).
MNAV_CORE_API std::size_t declare_builtin_plugins(Registries& registries);

inline std::string plugin_build_abi_string() {
  std::string s;
  auto add = [&](const char* key, unsigned long long v) {
    if (!s.empty()) s += ' ';
    s += key;
    s += '=';
    s += std::to_string(v);
  };
#ifdef __GXX_ABI_VERSION
  add("gxx_abi", __GXX_ABI_VERSION);
#else
  add("gxx_abi", 0);
#endif
#ifdef _GLIBCXX_USE_CXX11_ABI
  add("cxx11_abi", _GLIBCXX_USE_CXX11_ABI);
#else
  add("cxx11_abi", 2);  // not libstdc++
#endif
  add("string", sizeof(std::string));
  add("vector", sizeof(std::vector<int>));
  add("map", sizeof(std::map<std::string, std::string>));
  add("function", sizeof(std::function<void()>));
  add("param_spec", sizeof(ParamSpec));
  add("params", sizeof(Params));
  add("entry", sizeof(RegistryEntry<Policy>));
  add("registries", sizeof(Registries));
  return s;
}

}  // namespace mnav
