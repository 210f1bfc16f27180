// The renderer, opened on demand: libmnav_render (and with it cairo, its
// X11 and font libraries: most of what the dynamic loader would do at
// start-up) is dlopen-ed by the first command that draws, through the one C
// name of mnav/render/table.hpp. docs/design.md, "Outputs".
#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>

#include "cli.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/plugin_loader.hpp"

namespace mnav::app {

namespace {

// Beside libmnav_core: where the library whose symbol this is was loaded
// from (the build tree's lib/, an install's <libdir>), the file named by
// the renderer's SONAME (MNAV_RENDER_SONAME, from CMake).
std::string renderer_path() {
  if (const char* env = std::getenv("MNAV_RENDER_LIBRARY"); env && *env) return env;
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&builtin_plugin_dir), &info) && info.dli_fname)
    return (std::filesystem::path(info.dli_fname).parent_path() / MNAV_RENDER_SONAME).lexically_normal().string();
  return MNAV_RENDER_SONAME;  // the dynamic loader's search path
}

const RenderTable* open_renderer() {
  const std::string path = renderer_path();
  const std::string what = "the renderer (libmnav_render, needed to draw pictures)";
  // RTLD_LOCAL: nothing else binds to its symbols. Never closed.
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* err = ::dlerror();  // once: a second call returns null
    std::string e = err ? err : "unknown error";
    if (e.rfind(path + ": ", 0) == 0) e.erase(0, path.size() + 2);  // dlerror names the file too
    throw Error(path, "", "cannot open " + what + ": " + one_line(e));
  }
  using Entry = const RenderTable* (*)();
  auto entry = reinterpret_cast<Entry>(::dlsym(handle, MNAV_RENDER_TABLE_SYMBOL));
  if (!entry) throw Error(path, "", "not " + what + ": no symbol " MNAV_RENDER_TABLE_SYMBOL);
  const RenderTable* t = entry();
  if (!t || t->version != kRenderTableVersion || t->size != sizeof(RenderTable))
    throw Error(path, "",
                what + " of another mnav: table version " + (t ? std::to_string(t->version) : "none") +
                    " (this mnav: " + std::to_string(kRenderTableVersion) + ")");
  return t;
}

}  // namespace

const RenderTable& renderer() {
  // Opened once; a failure is re-reported by every call (and is fatal to
  // the command anyway).
  static std::mutex mu;
  static const RenderTable* table = nullptr;
  std::lock_guard<std::mutex> lock(mu);
  if (!table) table = open_renderer();
  return *table;
}

}  // namespace mnav::app
