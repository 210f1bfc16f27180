#include "mnav/core/plugin_loader.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <filesystem>
#include <mutex>

#include "mnav/core/error.hpp"

namespace mnav {

namespace {

using AbiFn = unsigned (*)();
using RegisterFn = int (*)(void*, char*, std::size_t);

struct Origin {
  Registries& r;
  explicit Origin(Registries& reg, const std::string& o) : r(reg) {
    r.policies.set_origin(o);
    r.maps.set_origin(o);
    r.sensors.set_origin(o);
  }
  ~Origin() {
    r.policies.set_origin("built-in");
    r.maps.set_origin("built-in");
    r.sensors.set_origin("built-in");
  }
};

bool same_file(const std::string& origin, const std::string& canon) {
  std::error_code ec;
  return origin == canon || std::filesystem::canonical(origin, ec).string() == canon;
}

template <class T>
bool from(const Registry<T>& r, const std::string& canon) {
  for (const auto* e : r.entries())
    if (e->origin != "built-in" && same_file(e->origin, canon)) return true;
  return false;
}

bool registered_from(const Registries& r, const std::string& canon) {
  return from(r.policies, canon) || from(r.maps, canon) || from(r.sensors, canon);
}

}  // namespace

void load_plugin(const std::string& path, Registries& registries) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(path, "", "plugin file not found");
  const std::string canon = fs::canonical(path, ec).string();
  // A file named twice (on the path and by --plugin) registers once: these
  // registries already hold entries whose origin is this file. (Asked of the
  // registries themselves, so a new Registries at a reused address starts
  // empty; re-registering would be harmless anyway, as the same factories
  // may register twice.)
  static std::mutex m;
  std::lock_guard<std::mutex> lk(m);
  if (registered_from(registries, canon)) return;

  dlerror();
  void* h = nullptr;
  // glibc declares dlopen nothrow, but it runs the plugin's static
  // initialisers, which may throw: call it through a pointer the compiler
  // cannot see through, so that the handler below is kept.
  using OpenFn = void* (*)(const char*, int);
  static OpenFn volatile open_fn = &dlopen;
  try {
    h = open_fn(path.find('/') == std::string::npos ? ("./" + path).c_str() : path.c_str(), RTLD_NOW | RTLD_LOCAL);
  } catch (const std::exception& e) {
    throw Error(path, "", std::string("plugin's static initialisation threw: ") + e.what());
  } catch (...) {
    throw Error(path, "", "plugin's static initialisation threw an exception of a non-standard type");
  }
  if (!h) {
    const char* e = dlerror();
    throw Error(path, "", std::string("not a loadable plugin: ") + (e ? e : "dlopen failed"));
  }
  auto abi = reinterpret_cast<AbiFn>(dlsym(h, "mnav_plugin_abi_version"));
  auto reg = reinterpret_cast<RegisterFn>(dlsym(h, "mnav_plugin_register"));
  if (!abi || !reg) {
    dlclose(h);
    throw Error(path, "", "not an mnav plugin (no mnav_plugin_abi_version / mnav_plugin_register; "
                          "build it with MNAV_PLUGIN from <mnav/plugin/plugin.hpp>)");
  }
  const unsigned v = abi();
  if (v != kPluginAbiVersion) {
    dlclose(h);
    throw Error(path, "", "plugin ABI version " + std::to_string(v) + ", this mnav needs " +
                              std::to_string(kPluginAbiVersion) + " (rebuild the plugin against this mnav)");
  }
  char err[1024] = {0};
  int rc;
  {
    Origin o(registries, path);
    rc = reg(&registries, err, sizeof err);
  }
  if (rc != 0) {
    // Entries it already added point into the library: keep it loaded.
    throw Error(path, "", std::string("plugin registration failed: ") + (err[0] ? err : "no reason given"));
  }
  // The library stays loaded for the life of the process: entries point into it.
}

std::vector<std::string> load_plugin_path(const std::string& list, Registries& registries) {
  namespace fs = std::filesystem;
  std::vector<std::string> done;
  std::size_t pos = 0;
  while (pos <= list.size()) {
    const std::size_t end = std::min(list.find(':', pos), list.size());
    const std::string dir = list.substr(pos, end - pos);
    pos = end + 1;
    std::error_code ec;
    if (dir.empty()) continue;
    if (!fs::is_directory(dir, ec))
      throw Error("", "MNAV_PLUGIN_PATH", "'" + dir + "' is not a directory");
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.is_regular_file() && e.path().extension() == ".so") files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      load_plugin(f, registries);
      done.push_back(f);
    }
  }
  return done;
}

}  // namespace mnav
