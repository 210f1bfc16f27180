#include "mnav/core/plugin_loader.hpp"

#include <dlfcn.h>
#include <elf.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "mnav/core/error.hpp"
#include "mnav/core/hash.hpp"
#include "mnav/core/params.hpp"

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
    if (e->factory && e->origin != "built-in" && same_file(e->origin, canon)) return true;
  return false;
}

bool registered_from(const Registries& r, const std::string& canon) {
  return from(r.policies, canon) || from(r.maps, canon) || from(r.sensors, canon);
}

// The dynamic loader maps an ELF file's segments as its program headers
// describe them; a segment that reaches past the end of a truncated file
// is mapped all the same, and the first read of it raises SIGBUS. So the
// headers are checked against the file's size before dlopen. Files that
// are not ELF are left to dlopen, which refuses them with a message.
void check_elf_extent(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "", "cannot read the plugin file");
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  unsigned char ident[EI_NIDENT] = {0};
  if (size < EI_NIDENT || !in.read(reinterpret_cast<char*>(ident), EI_NIDENT)) return;
  if (std::memcmp(ident, ELFMAG, SELFMAG) != 0) return;
  auto bad = [&](const std::string& what) {
    return Error(path, "", "not a loadable plugin: a damaged or truncated ELF file (" + what + ", file of " +
                               std::to_string(size) + " bytes)");
  };
  if (ident[EI_CLASS] != ELFCLASS64 || sizeof(void*) != 8)
    throw Error(path, "", "not a loadable plugin: not a 64-bit ELF file");
  const unsigned char mine = std::endian::native == std::endian::little ? ELFDATA2LSB : ELFDATA2MSB;
  if (ident[EI_DATA] != mine) throw Error(path, "", "not a loadable plugin: an ELF file of the other byte order");
  Elf64_Ehdr eh;
  in.seekg(0);
  if (size < sizeof eh || !in.read(reinterpret_cast<char*>(&eh), sizeof eh)) throw bad("no complete ELF header");
  if (eh.e_phnum == 0) throw bad("no program headers");
  if (eh.e_phentsize != sizeof(Elf64_Phdr)) throw bad("program header size " + std::to_string(eh.e_phentsize));
  const std::uint64_t table = static_cast<std::uint64_t>(eh.e_phnum) * sizeof(Elf64_Phdr);
  if (eh.e_phoff > size || table > size - eh.e_phoff) throw bad("the program headers end past the file");
  in.seekg(static_cast<std::streamoff>(eh.e_phoff));
  for (unsigned k = 0; k < eh.e_phnum; ++k) {
    Elf64_Phdr ph;
    if (!in.read(reinterpret_cast<char*>(&ph), sizeof ph)) throw bad("cannot read program header " + std::to_string(k));
    if (ph.p_filesz == 0) continue;  // nothing of it is read from the file
    if (ph.p_offset > size || ph.p_filesz > size - ph.p_offset)
      throw bad("segment " + std::to_string(k) + " ends at byte " + std::to_string(ph.p_offset + ph.p_filesz));
  }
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

  check_elf_extent(path);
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
  using BuildFn = void (*)(char*, std::size_t);
  auto build = reinterpret_cast<BuildFn>(dlsym(h, "mnav_plugin_build_abi"));
  if (!build) {
    dlclose(h);
    throw Error(path, "", "the plugin does not report its build (no mnav_plugin_build_abi; rebuild it with "
                          "MNAV_PLUGIN from this mnav's <mnav/plugin/plugin.hpp>)");
  }
  char theirs[512] = {0};
  build(theirs, sizeof theirs - 1);
  const std::string mine = plugin_build_abi_string();
  if (mine != theirs) {
    // Name the words that differ.
    auto words = [](const std::string& t) {
      std::map<std::string, std::string> w;
      std::istringstream in(t);
      for (std::string kv; in >> kv;) {
        const auto eq = kv.find('=');
        w[kv.substr(0, eq)] = eq == std::string::npos ? "" : kv.substr(eq + 1);
      }
      return w;
    };
    const auto a = words(mine), b = words(theirs);
    std::string diff;
    auto note = [&](const std::string& key, const std::string& plugin, const std::string& ours) {
      if (!diff.empty()) diff += ", ";
      diff += key;
      diff += ' ';
      diff += plugin;
      diff += " (this mnav: ";
      diff += ours;
      diff += ')';
    };
    for (const auto& [key, ours] : a) {
      const auto it = b.find(key);
      const std::string plugin = it == b.end() ? "missing" : it->second;
      if (plugin != ours) note(key, plugin, ours);
    }
    for (const auto& [key, plugin] : b)
      if (!a.count(key)) note(key, plugin, "none");
    dlclose(h);
    throw Error(path, "", "built with another C++ ABI or compiler: " + diff + " (rebuild the plugin with the compiler "
                          "and standard library of this mnav)");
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

void load_declared_module(const std::string& module, Registries& registries) { load_plugin(module, registries); }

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
    std::vector<std::string> named, files;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.path().extension() == ".so") named.push_back(e.path().string());
    std::sort(named.begin(), named.end());  // the directory's order is the file system's
    for (const auto& f : named) {
      std::error_code fec;  // a dangling link or a loop of links: named, not a filesystem_error
      const bool regular = fs::is_regular_file(f, fec);
      if (fec) throw Error(f, "MNAV_PLUGIN_PATH", "cannot be read: " + fec.message());
      if (regular) files.push_back(f);
    }
    for (const auto& f : files) {
      std::error_code mec;
      if (fs::is_regular_file(manifest_path(f), mec))
        declare_from_manifest(manifest_path(f), registries);
      else
        load_plugin(f, registries);
      done.push_back(f);
    }
  }
  return done;
}

// ---- manifests -----------------------------------------------------------

namespace {

using json = nlohmann::ordered_json;

json param_json(const ParamSpec& p) {
  json j;
  j["name"] = p.name;
  j["type"] = to_string(p.type);
  std::visit([&](const auto& v) { j["default"] = v; }, p.default_value);
  // JSON has no infinity: an open end is null.
  j["min"] = std::isfinite(p.min) ? json(p.min) : json(nullptr);
  j["max"] = std::isfinite(p.max) ? json(p.max) : json(nullptr);
  j["unit"] = p.unit;
  j["description"] = p.description;
  j["choices"] = p.choices;
  return j;
}

template <class T>
void entries_json(const Registry<T>& r, const char* kind, const std::string& canon, json& out) {
  for (const auto* e : r.entries()) {
    if (!e->factory || e->origin == "built-in" || !same_file(e->origin, canon)) continue;
    json j;
    j["kind"] = kind;
    j["name"] = e->name;
    j["description"] = e->description;
    j["params"] = json::array();
    for (const auto& p : e->params) j["params"].push_back(param_json(p));
    out.push_back(std::move(j));
  }
}

// The manifest reader's errors: the manifest file and the field.
struct Reader {
  const std::string& file;
  [[noreturn]] void fail(const std::string& field, const std::string& msg) const { throw Error(file, field, msg); }
  const json& get(const json& j, const char* key, json::value_t type, const std::string& field) const {
    auto it = j.find(key);
    if (it == j.end()) fail(field + key, "missing");
    const bool ok = it->type() == type ||
                    (type == json::value_t::number_float && it->is_number()) ||
                    (type == json::value_t::number_integer && it->is_number_integer());
    if (!ok) fail(field + key, std::string("expected ") + json(type).type_name() + ", got " + it->type_name());
    return *it;
  }
  std::string str(const json& j, const char* key, const std::string& field) const {
    return get(j, key, json::value_t::string, field).get<std::string>();
  }
};

ParamSpec param_from(const Reader& rd, const json& j, const std::string& field) {
  if (!j.is_object()) rd.fail(field.substr(0, field.size() - 1), "expected an object");
  ParamSpec p;
  p.name = rd.str(j, "name", field);
  const std::string type = rd.str(j, "type", field);
  const auto bound = [&](const char* key, double open) {
    auto it = j.find(key);
    if (it == j.end()) rd.fail(field + key, "missing");
    if (it->is_null()) return open;
    if (!it->is_number()) rd.fail(field + key, "expected a number or null");
    return it->get<double>();
  };
  p.min = bound("min", -std::numeric_limits<double>::infinity());
  p.max = bound("max", std::numeric_limits<double>::infinity());
  auto def = j.find("default");
  if (def == j.end()) rd.fail(field + "default", "missing");
  if (type == "bool" && def->is_boolean()) {
    p.type = ParamType::Bool, p.default_value = def->get<bool>();
  } else if (type == "int" && def->is_number_integer()) {
    p.type = ParamType::Int, p.default_value = def->get<std::int64_t>();
  } else if (type == "double" && def->is_number()) {
    p.type = ParamType::Double, p.default_value = def->get<double>();
  } else if (type == "string" && def->is_string()) {
    p.type = ParamType::String, p.default_value = def->get<std::string>();
  } else if (type != "bool" && type != "int" && type != "double" && type != "string") {
    rd.fail(field + "type", "'" + type + "' is not bool, int, double or string");
  } else {
    rd.fail(field + "default", "not a " + type);
  }
  p.unit = rd.str(j, "unit", field);
  p.description = rd.str(j, "description", field);
  const json& ch = rd.get(j, "choices", json::value_t::array, field);
  for (std::size_t k = 0; k < ch.size(); ++k) {
    if (!ch[k].is_string()) rd.fail(field + "choices[" + std::to_string(k) + "]", "expected a string");
    p.choices.push_back(ch[k].get<std::string>());
  }
  return p;
}

}  // namespace

std::string manifest_path(const std::string& module) {
  namespace fs = std::filesystem;
  fs::path p(module);
  return (p.parent_path() / (p.stem().string() + ".manifest.json")).string();
}

namespace {

// The GNU build id of an ELF file (the linker's hash of what it linked,
// which installing leaves alone while it rewrites the RPATH in place), as
// hex; "" when the file has none or is not a 64-bit little-endian ELF.
std::string elf_build_id(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  auto read_at = [&](std::uint64_t off, void* dst, std::size_t n) {
    in.seekg(static_cast<std::streamoff>(off));
    in.read(static_cast<char*>(dst), static_cast<std::streamsize>(n));
    return static_cast<std::size_t>(in.gcount()) == n;
  };
  unsigned char ident[16];
  if (!in || !read_at(0, ident, 16) || std::memcmp(ident, "\x7f" "ELF", 4) != 0 || ident[4] != 2 || ident[5] != 1)
    return "";
  std::uint64_t phoff = 0;
  std::uint16_t phentsize = 0, phnum = 0;
  if (!read_at(32, &phoff, 8) || !read_at(54, &phentsize, 2) || !read_at(56, &phnum, 2) || phentsize < 56)
    return "";
  for (std::uint16_t k = 0; k < phnum; ++k) {
    std::uint32_t type = 0;
    std::uint64_t off = 0, size = 0;
    const std::uint64_t ph = phoff + std::uint64_t{k} * phentsize;
    if (!read_at(ph, &type, 4) || !read_at(ph + 8, &off, 8) || !read_at(ph + 32, &size, 8)) return "";
    if (type != 4 || size > (1u << 16)) continue;  // PT_NOTE, of a sane size
    std::string notes(size, '\0');
    if (!read_at(off, notes.data(), size)) return "";
    // Notes: namesz, descsz, type, the name and the descriptor, each padded to 4 bytes.
    for (std::size_t at = 0; at + 12 <= notes.size();) {
      std::uint32_t namesz, descsz, ntype;
      std::memcpy(&namesz, &notes[at], 4);
      std::memcpy(&descsz, &notes[at + 4], 4);
      std::memcpy(&ntype, &notes[at + 8], 4);
      const std::size_t name_at = at + 12, desc_at = name_at + ((namesz + 3) & ~3u);
      const std::size_t next = desc_at + ((descsz + 3) & ~3u);
      if (next > notes.size()) break;
      if (ntype == 3 && namesz == 4 && std::memcmp(&notes[name_at], "GNU", 4) == 0) {  // NT_GNU_BUILD_ID
        static const char* digits = "0123456789abcdef";
        std::string hex;
        for (std::size_t q = 0; q < descsz; ++q) {
          const auto c = static_cast<unsigned char>(notes[desc_at + q]);
          hex += digits[c >> 4];
          hex += digits[c & 15];
        }
        return hex;
      }
      at = next;
    }
  }
  return "";
}

}  // namespace

std::string module_identity(const std::string& module) {
  const std::string id = elf_build_id(module);
  return id.empty() ? "sha256:" + sha256_file(module) : "build-id:" + id;
}

std::string make_manifest(const std::string& module) {
  namespace fs = std::filesystem;
  Registries reg;
  load_plugin(module, reg);
  std::error_code ec;
  const std::string canon = fs::canonical(module, ec).string();
  json j;
  j["mnav_plugin_manifest"] = 1;
  j["abi"] = kPluginAbiVersion;
  j["module"] = fs::path(module).filename().string();
  // Which build of the module: a manifest written for another one is
  // stale, and the loader then opens the module itself.
  j["module_id"] = module_identity(module);
  j["entries"] = json::array();
  entries_json(reg.policies, "policy", canon, j["entries"]);
  entries_json(reg.maps, "map encoder", canon, j["entries"]);
  entries_json(reg.sensors, "sensor", canon, j["entries"]);
  if (j["entries"].empty()) throw Error(module, "", "the plugin registers nothing: no manifest to write");
  return j.dump(2) + "\n";
}

void declare_from_manifest(const std::string& manifest, Registries& registries) {
  namespace fs = std::filesystem;
  const Reader rd{manifest};
  std::ifstream in(manifest, std::ios::binary);
  if (!in) rd.fail("", "cannot open the plugin manifest");
  std::stringstream buf;
  buf << in.rdbuf();
  json j = json::parse(buf.str(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) rd.fail("", "not valid JSON (a plugin manifest; rebuild the plugin to rewrite it)");
  if (!j.is_object() || !j.contains("mnav_plugin_manifest")) rd.fail("", "not an mnav plugin manifest");
  const auto abi = rd.get(j, "abi", json::value_t::number_integer, "").get<long long>();
  if (abi != static_cast<long long>(kPluginAbiVersion))
    rd.fail("abi", "plugin ABI version " + std::to_string(abi) + ", this mnav needs " +
                       std::to_string(kPluginAbiVersion) + " (rebuild the plugin against this mnav)");
  const std::string name = rd.str(j, "module", "");
  if (name.empty() || name.find('/') != std::string::npos) rd.fail("module", "expected a file name beside the manifest");
  const std::string module = (fs::path(manifest).parent_path() / name).string();
  std::error_code ec;
  if (!fs::is_regular_file(module, ec)) rd.fail("module", "'" + module + "' not found");
  const std::string want = rd.str(j, "module_id", "");
  if (want != module_identity(module)) {
    // The module was rebuilt after the manifest was written: what the
    // manifest declares may be out of date (a new parameter, a renamed
    // entry), so the module itself says what it registers.
    std::fprintf(stderr,
                 "mnav: warning: %s is stale (%s changed since it was written): opening the module "
                 "itself; rewrite the manifest with `mnav plugins --write-manifest %s`\n",
                 manifest.c_str(), module.c_str(), module.c_str());
    load_plugin(module, registries);
    return;
  }
  // Everything is read and checked before anything is declared.
  std::vector<RegistryEntry<Policy>> pol;
  std::vector<RegistryEntry<MapEncoder>> maps;
  std::vector<RegistryEntry<Sensor>> sens;
  const json& es = rd.get(j, "entries", json::value_t::array, "");
  for (std::size_t k = 0; k < es.size(); ++k) {
    const std::string f = "entries[" + std::to_string(k) + "].";
    if (!es[k].is_object()) rd.fail(f.substr(0, f.size() - 1), "expected an object");
    const std::string kind = rd.str(es[k], "kind", f);
    std::vector<ParamSpec> params;
    const json& ps = rd.get(es[k], "params", json::value_t::array, f);
    for (std::size_t q = 0; q < ps.size(); ++q)
      params.push_back(param_from(rd, ps[q], f + "params[" + std::to_string(q) + "]."));
    const std::string ename = rd.str(es[k], "name", f), desc = rd.str(es[k], "description", f);
    if (ename.empty()) rd.fail(f + "name", "empty");
    check_param_specs(params, kind + " '" + ename + "'", manifest);
    if (kind == "policy") {
      pol.push_back({ename, desc, params, nullptr});
    } else if (kind == "map encoder") {
      maps.push_back({ename, desc, params, nullptr});
    } else if (kind == "sensor") {
      sens.push_back({ename, desc, params, nullptr});
    } else {
      rd.fail(f + "kind", "'" + kind + "' is not policy, map encoder or sensor");
    }
  }
  for (auto& e : pol) registries.policies.declare(std::move(e), module);
  for (auto& e : maps) registries.maps.declare(std::move(e), module);
  for (auto& e : sens) registries.sensors.declare(std::move(e), module);
}

std::string builtin_plugin_dir() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("MNAV_BUILTIN_PLUGIN_DIR")) return env;
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&builtin_plugin_dir), &info) && info.dli_fname)
    return (fs::path(info.dli_fname).parent_path() / "mnav" / "plugins").lexically_normal().string();
  return "";
}

std::size_t declare_builtin_plugins(Registries& registries) {
  namespace fs = std::filesystem;
  const std::string dir = builtin_plugin_dir();
  std::error_code ec;
  if (dir.empty() || !fs::is_directory(dir, ec)) return 0;
  std::vector<std::string> manifests;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string f = e.path().filename().string();
    if (e.is_regular_file() && f.size() > 14 && f.compare(f.size() - 14, 14, ".manifest.json") == 0)
      manifests.push_back(e.path().string());
  }
  std::sort(manifests.begin(), manifests.end());
  for (const auto& m : manifests) declare_from_manifest(m, registries);
  return manifests.size();
}

}  // namespace mnav
