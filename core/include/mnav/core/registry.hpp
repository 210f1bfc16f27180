// Registries of extension points: policies, map encoders, sensors.
//
// An entry is a name, a description, declared parameters and a factory.
// Built-ins are added by explicit register_* functions (no static
// self-registration, which static archives drop); shared-library plugins add
// theirs through the C entry point in <mnav/plugin/plugin.hpp>.
#pragma once

#include <algorithm>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mnav/core/error.hpp"
#include "mnav/core/export.hpp"
#include "mnav/core/params.hpp"

namespace mnav {

class Policy;
class Sensor;
class MapEncoder;

template <class T>
struct RegistryEntry {
  using Factory = std::unique_ptr<T> (*)(const Params&);
  std::string name;
  std::string description;
  std::vector<ParamSpec> params;
  Factory factory = nullptr;
  std::string origin = "built-in";  ///< set by the registry: "built-in" or the plugin file
};

/// Name -> entry. Registering the same name twice is allowed only with the
/// same factory (idempotent re-registration); otherwise it is an error naming
/// both origins.
template <class T>
class Registry {
 public:
  explicit Registry(std::string kind) : kind_(std::move(kind)) {}

  void add(RegistryEntry<T> entry) {
    entry.origin = origin_;
    if (entry.name.empty()) throw Error("", "", kind_ + " entry with an empty name");
    if (!entry.factory) throw Error("", "", kind_ + " '" + entry.name + "' has no factory");
    check_param_specs(entry.params, kind_ + " '" + entry.name + "'", entry.origin);
    auto it = entries_.find(entry.name);
    if (it != entries_.end()) {
      if (it->second.factory == entry.factory) return;
      throw Error("", "", kind_ + " '" + entry.name + "' registered twice (by " +
                              it->second.origin + " and by " + entry.origin + ")");
    }
    entries_.emplace(entry.name, std::move(entry));
  }

  bool contains(const std::string& name) const { return entries_.count(name) != 0; }

  /// The entry, or mnav::Error listing the names that exist.
  const RegistryEntry<T>& at(const std::string& name, const std::string& field = "") const {
    auto it = entries_.find(name);
    if (it == entries_.end()) {
      std::string known;
      for (const auto& [n, e] : entries_) known += (known.empty() ? "" : ", ") + n;
      throw Error("", field, "unknown " + kind_ + " '" + name + "' (available: " +
                                 (known.empty() ? "none" : known) + ")");
    }
    return it->second;
  }

  /// Validates `given` against the entry's parameters and builds an instance.
  std::unique_ptr<T> create(const std::string& name,
                            const std::map<std::string, std::string>& given,
                            const std::string& field = "") const {
    const auto& e = at(name, field);
    Params p = Params::resolve(e.params, given, field.empty() ? "params." : field + ".params.");
    return e.factory(p);
  }

  std::vector<const RegistryEntry<T>*> entries() const {
    std::vector<const RegistryEntry<T>*> out;
    for (const auto& [n, e] : entries_) out.push_back(&e);
    return out;
  }
  const std::string& kind() const { return kind_; }

  /// Origin recorded on entries added from now on (set by the plugin loader).
  void set_origin(std::string origin) { origin_ = std::move(origin); }

 private:
  std::string kind_;
  std::map<std::string, RegistryEntry<T>> entries_;
  std::string origin_ = "built-in";
};

/// The three extension points. Pass one of these to register_* functions and
/// to the plugin loader; runners look entries up here.
struct MNAV_CORE_API Registries {
  Registry<Policy> policies{"policy"};
  Registry<MapEncoder> maps{"map encoder"};
  Registry<Sensor> sensors{"sensor"};
};

}  // namespace mnav
