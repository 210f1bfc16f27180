// Registries of extension points: policies, map encoders, sensors.
//
// An entry is a name, a description, declared parameters and a factory.
// Built-ins are added by explicit register_* functions (no static
// self-registration, which static archives drop); shared-library plugins add
// theirs through the C entry point in <mnav/plugin/plugin.hpp>.
//
// An entry may also be *declared* by a plugin's manifest (docs/plugins.md,
// "Manifests"): its name, description and parameters, and the module file
// that provides it, but no factory yet. Listing and parameter checks use the
// declaration; the first create() (or load()) opens the module, whose own
// registration replaces the declaration. So `mnav plugins` and a run of
// ORCA never load libtorch, which only the learned policies' module links.
#pragma once

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "mnav/core/error.hpp"
#include "mnav/core/export.hpp"
#include "mnav/core/params.hpp"

namespace mnav {

class Policy;
class Sensor;
class MapEncoder;
struct Registries;

/// Opens a declared entry's module and lets it register into `registries`
/// (plugin_loader.cpp; load_plugin with the module's file).
MNAV_CORE_API void load_declared_module(const std::string& module, Registries& registries);

template <class T>
struct RegistryEntry {
  using Factory = std::unique_ptr<T> (*)(const Params&);
  std::string name;
  std::string description;
  std::vector<ParamSpec> params;
  Factory factory = nullptr;
  /// Set by the registry: "built-in" or the plugin file. A declared entry
  /// (no factory yet) has the module file that will provide it.
  std::string origin = "built-in";
};

/// Name -> entry. Registering the same name twice is allowed only with the
/// same factory (idempotent re-registration); otherwise it is an error naming
/// both origins.
template <class T>
class Registry {
 public:
  explicit Registry(std::string kind)
      : kind_(std::move(kind)), load_mutex_(std::make_shared<std::recursive_mutex>()) {}

  void add(RegistryEntry<T> entry) {
    std::lock_guard<std::recursive_mutex> lk(*load_mutex_);
    entry.origin = origin_;
    if (entry.name.empty()) throw Error("", "", kind_ + " entry with an empty name");
    if (!entry.factory) throw Error("", "", kind_ + " '" + entry.name + "' has no factory");
    check_param_specs(entry.params, kind_ + " '" + entry.name + "'", entry.origin);
    auto it = entries_.find(entry.name);
    if (it != entries_.end()) {
      if (it->second.factory == entry.factory) return;
      // The module a declaration named, registering it for real.
      if (!it->second.factory && it->second.origin == entry.origin) {
        it->second = std::move(entry);
        return;
      }
      throw Error("", "", kind_ + " '" + entry.name + "' registered twice (by " +
                              it->second.origin + " and by " + entry.origin + ")");
    }
    entries_.emplace(entry.name, std::move(entry));
  }

  /// A manifest's entry: no factory yet; `module` is the file that
  /// provides it (its origin). An entry of that name already there (loaded
  /// or declared) wins.
  void declare(RegistryEntry<T> entry, const std::string& module) {
    std::lock_guard<std::recursive_mutex> lk(*load_mutex_);
    if (entry.name.empty()) throw Error(module, "", kind_ + " entry with an empty name");
    if (module.empty()) throw Error("", "", kind_ + " '" + entry.name + "' declared without a module");
    entry.factory = nullptr;
    entry.origin = module;
    check_param_specs(entry.params, kind_ + " '" + entry.name + "'", module);
    entries_.emplace(entry.name, std::move(entry));
  }

  bool contains(const std::string& name) const {
    std::lock_guard<std::recursive_mutex> lk(*load_mutex_);
    return entries_.count(name) != 0;
  }

  /// The entry, or mnav::Error listing the names that exist.
  const RegistryEntry<T>& at(const std::string& name, const std::string& field = "") const {
    std::lock_guard<std::recursive_mutex> lk(*load_mutex_);
    auto it = entries_.find(name);
    if (it == entries_.end()) {
      std::string known;
      for (const auto& [n, e] : entries_) known += (known.empty() ? "" : ", ") + n;
      throw Error("", field, "unknown " + kind_ + " '" + name + "' (available: " +
                                 (known.empty() ? "none" : known) + ")");
    }
    return it->second;
  }

  /// Validates `given` against the entry's parameters and builds an instance
  /// (a declared entry's module is loaded first; see load()). The factory
  /// runs outside the registries' lock and gets them in
  /// Params::registries().
  std::unique_ptr<T> create(const std::string& name,
                            const std::map<std::string, std::string>& given,
                            const std::string& field = "") const {
    const std::string prefix = field.empty() ? "params." : field + ".params.";
    typename RegistryEntry<T>::Factory factory = nullptr;
    std::vector<ParamSpec> specs;
    {
      std::lock_guard<std::recursive_mutex> lk(*load_mutex_);
      // Checked against the declaration first: a bad value opens no module.
      if (!at(name, field).factory) Params::resolve(at(name, field).params, given, prefix);
      const auto& e = load(name, field);
      factory = e.factory;
      specs = e.params;
    }
    Params p = Params::resolve(specs, given, prefix);
    p.set_registries(owner_);
    return factory(p);
  }

  /// The entry with its factory: a declared one's module is opened now
  /// (mnav::Error naming the module when it cannot be, or registers no
  /// such entry). Lookups, additions, loads and create() are serialised by
  /// one lock shared by the three registries, so a first use may come from
  /// any thread (a learned policy's reset() builds its laser and map
  /// encoder by name). A reference from at() or entries() to an entry that
  /// is only declared changes when its module is loaded: the runners load a
  /// policy's module on their main thread before any episode.
  const RegistryEntry<T>& load(const std::string& name, const std::string& field = "") const {
    const auto& e = at(name, field);
    std::lock_guard<std::recursive_mutex> lk(*load_mutex_);
    if (e.factory) return e;
    const std::string module = e.origin;
    if (!owner_) throw Error(module, "", kind_ + " '" + name + "' is declared but these registries cannot load modules");
    load_declared_module(module, *owner_);
    const auto& now = at(name, field);
    if (!now.factory)
      throw Error(module, "", "its manifest declares " + kind_ + " '" + name +
                                  "' but the module does not register it (stale manifest? rebuild the plugin)");
    return now;
  }

  std::vector<const RegistryEntry<T>*> entries() const {
    std::lock_guard<std::recursive_mutex> lk(*load_mutex_);
    std::vector<const RegistryEntry<T>*> out;
    for (const auto& [n, e] : entries_) out.push_back(&e);
    return out;
  }
  const std::string& kind() const { return kind_; }

  /// Origin recorded on entries added from now on (set by the plugin loader).
  void set_origin(std::string origin) { origin_ = std::move(origin); }

 private:
  friend struct Registries;
  std::string kind_;
  std::map<std::string, RegistryEntry<T>> entries_;
  std::string origin_ = "built-in";
  Registries* owner_ = nullptr;  ///< where a declared entry's module registers
  std::shared_ptr<std::recursive_mutex> load_mutex_;
};

/// The three extension points. Pass one of these to register_* functions and
/// to the plugin loader; runners look entries up here.
///
/// Not copyable: each registry knows its Registries, where the modules of
/// declared entries register.
struct MNAV_CORE_API Registries {
  Registry<Policy> policies{"policy"};
  Registry<MapEncoder> maps{"map encoder"};
  Registry<Sensor> sensors{"sensor"};

  Registries() {
    auto m = std::make_shared<std::recursive_mutex>();  // one lock: a module may register all three kinds
    policies.owner_ = maps.owner_ = sensors.owner_ = this;
    policies.load_mutex_ = maps.load_mutex_ = sensors.load_mutex_ = m;
  }
  Registries(const Registries&) = delete;
  Registries& operator=(const Registries&) = delete;
};

}  // namespace mnav
