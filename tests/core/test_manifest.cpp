// Plugin manifests and declared entries: a manifest declares a
// module's entries without opening it; the first use opens it and its own
// registration replaces the declarations. The oracle for every manifest is
// the module's (or the library's) own registration, in process.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "mnav/baselines/baselines.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/plugin_loader.hpp"
#include "mnav/core/policy.hpp"
#include "mnav/core/registry.hpp"
#include "mnav/maps/maps.hpp"
#include "mnav/sensors/sensors.hpp"

namespace fs = std::filesystem;
using mnav::ParamSpec;
using mnav::Registries;

namespace {

const std::string kBaselines = std::string(MNAV_BINARY_DIR) + "/lib/mnav/plugins/baselines.so";
const std::string kMaps = std::string(MNAV_BINARY_DIR) + "/lib/mnav/plugins/maps.so";
const std::string kSensors = std::string(MNAV_BINARY_DIR) + "/lib/mnav/plugins/sensors.so";
const std::string kTemplate = std::string(MNAV_BINARY_DIR) + "/tests/apps/good/mnav_template_seek.so";

// A fresh directory with a copy of `module` and a manifest of given text.
struct Dir {
  fs::path dir;
  explicit Dir(const std::string& tag) {
    dir = fs::temp_directory_path() / ("mnav-manifest-" + tag + "-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Dir() { fs::remove_all(dir); }
  std::string module(const std::string& from) const {
    const fs::path to = dir / fs::path(from).filename();
    fs::copy_file(from, to, fs::copy_options::overwrite_existing);
    return to.string();
  }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir / name, std::ios::binary) << text;
    return (dir / name).string();
  }
};

void expect_same_params(const std::vector<ParamSpec>& a, const std::vector<ParamSpec>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t k = 0; k < a.size(); ++k) {
    SCOPED_TRACE(what + " param " + a[k].name);
    EXPECT_EQ(a[k].name, b[k].name);
    EXPECT_EQ(a[k].type, b[k].type);
    EXPECT_EQ(a[k].default_value, b[k].default_value);  // exact, doubles included
    // Open ends stay infinite (null in JSON), closed ones exact.
    EXPECT_TRUE(a[k].min == b[k].min) << a[k].min << " " << b[k].min;
    EXPECT_TRUE(a[k].max == b[k].max) << a[k].max << " " << b[k].max;
    EXPECT_EQ(a[k].unit, b[k].unit);
    EXPECT_EQ(a[k].description, b[k].description);
    EXPECT_EQ(a[k].choices, b[k].choices);
  }
}

// The message of the mnav::Error that f throws ("" when none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const mnav::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// The built-in baselines module's manifest (written at build time) declares
// exactly what register_baselines registers in process.
// Each built-in module's manifest declares what its library registers
// in process: entry by entry, every field, exact doubles.
template <class T>
void expect_declares(const mnav::Registry<T>& got_r, const mnav::Registry<T>& want_r, const std::string& module) {
  const auto want = want_r.entries();
  const auto got = got_r.entries();
  ASSERT_EQ(got.size(), want.size()) << module;
  ASSERT_FALSE(got.empty()) << module;
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k]->name, want[k]->name);
    EXPECT_EQ(got[k]->description, want[k]->description);
    EXPECT_EQ(got[k]->factory, nullptr);  // declared, not loaded
    EXPECT_EQ(got[k]->origin, module);
    expect_same_params(got[k]->params, want[k]->params, got[k]->name);
  }
}

TEST(Manifest, BuiltinModulesDeclareWhatTheLibrariesRegister) {
  for (const std::string& m : {kBaselines, kMaps, kSensors}) {
    ASSERT_TRUE(fs::exists(mnav::manifest_path(m))) << mnav::manifest_path(m);
    Registries declared;
    mnav::declare_from_manifest(mnav::manifest_path(m), declared);
    Registries oracle;
    if (m == kBaselines) {
      mnav::baselines::register_baselines(oracle);
      expect_declares(declared.policies, oracle.policies, m);
    } else if (m == kMaps) {
      mnav::maps::register_maps(oracle);
      expect_declares(declared.maps, oracle.maps, m);
    } else {
      mnav::sensors::register_sensors(oracle);
      expect_declares(declared.sensors, oracle.sensors, m);
    }
  }
}

// create() hands the factory the registries it was called on (what a
// learned policy builds its laser and map encoder from); parameters
// resolved outside a registry have none.
const Registries* g_seen = nullptr;
class Still final : public mnav::Policy {
 public:
  void act(const mnav::StepContext&, std::span<const mnav::AgentId>, std::span<mnav::Action> a) override {
    for (auto& x : a) x = {};
  }
};

TEST(Registry, CreateHandsTheFactoryItsRegistries) {
  Registries a, b;
  for (Registries* r : {&a, &b})
    r->policies.add({"still", "test", {}, [](const mnav::Params& p) -> std::unique_ptr<mnav::Policy> {
                       g_seen = p.registries();
                       return std::make_unique<Still>();
                     }});
  a.policies.create("still", {});
  EXPECT_EQ(g_seen, &a);
  b.policies.create("still", {});
  EXPECT_EQ(g_seen, &b);
  EXPECT_EQ(mnav::Params::resolve({}, {}).registries(), nullptr);
}

// Declared entries check parameters without the module; the first create()
// opens it, and then every entry of the module has its factory.
TEST(Manifest, FirstCreateOpensTheModule) {
  Dir d("open");
  const std::string mod = d.module(kTemplate);
  d.write("mnav_template_seek.manifest.json", mnav::make_manifest(mod));
  Registries r;
  mnav::declare_from_manifest(mnav::manifest_path(mod), r);
  ASSERT_TRUE(r.policies.contains("template-seek"));
  EXPECT_EQ(r.policies.at("template-seek").factory, nullptr);
  // A bad value is refused from the declaration alone.
  EXPECT_THROW(r.policies.create("template-seek", {{"clearance", "-1"}}), mnav::Error);
  EXPECT_EQ(r.policies.at("template-seek").factory, nullptr);
  auto p = r.policies.create("template-seek", {{"clearance", "0.2"}});
  ASSERT_NE(p, nullptr);
  EXPECT_NE(r.policies.at("template-seek").factory, nullptr);
  EXPECT_EQ(r.policies.at("template-seek").origin, mod);
  // The loaded entry is the module's own: the manifest's copy equals it.
  Registries oracle;
  mnav::load_plugin(mod, oracle);
  expect_same_params(r.policies.at("template-seek").params, oracle.policies.at("template-seek").params, "template");
}

// Two threads making the first use at once: one opens the module, both get
// an instance (the load is serialised).
TEST(Manifest, ConcurrentFirstUse) {
  Dir d("threads");
  const std::string mod = d.module(kTemplate);
  d.write("mnav_template_seek.manifest.json", mnav::make_manifest(mod));
  Registries r;
  mnav::declare_from_manifest(mnav::manifest_path(mod), r);
  std::atomic<int> made{0};
  std::thread a([&] { made += r.policies.create("template-seek", {}) != nullptr; });
  std::thread b([&] { made += r.policies.create("template-seek", {}) != nullptr; });
  a.join();
  b.join();
  EXPECT_EQ(made.load(), 2);
}

// A manifest declaring an entry its module does not register: the first use
// names the module and says why.
TEST(Manifest, StaleManifestNamesTheModule) {
  Dir d("stale");
  const std::string mod = d.module(kTemplate);
  std::string text = mnav::make_manifest(mod);
  const auto at = text.find("\"template-seek\"");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 15, "\"ghost-seek\"");
  d.write("mnav_template_seek.manifest.json", text);
  Registries r;
  mnav::declare_from_manifest(mnav::manifest_path(mod), r);
  const std::string e = error_of([&] { r.policies.create("ghost-seek", {}); });
  EXPECT_NE(e.find(mod), std::string::npos) << e;
  EXPECT_NE(e.find("does not register"), std::string::npos) << e;
}

// A manifest written for another build of its module (the plugin rebuilt
// with a new parameter, the manifest not rewritten) is noticed: one warning
// line naming both files, and the module itself registers, so the new
// parameter is there.
TEST(Manifest, ManifestOfAnotherBuildOpensTheModule) {
  Dir d("rebuilt");
  const std::string mod = d.module(kTemplate);
  std::string text = mnav::make_manifest(mod);
  const std::string id = mnav::module_identity(mod);
  ASSERT_EQ(id.rfind("build-id:", 0), 0u) << id;  // the linker writes one
  const auto at = text.find(id);
  ASSERT_NE(at, std::string::npos);
  // What the manifest of an older build said: another id, and no 'caution'.
  std::string old = text;
  old.replace(at, id.size(), "build-id:0123456789abcdef");
  const auto c = old.find("\"caution\"");
  ASSERT_NE(c, std::string::npos);
  old.replace(c, 9, "\"cautio0\"");
  d.write("mnav_template_seek.manifest.json", old);
  Registries r;
  testing::internal::CaptureStderr();
  mnav::declare_from_manifest(mnav::manifest_path(mod), r);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find(mnav::manifest_path(mod)), std::string::npos) << err;
  EXPECT_NE(err.find("is stale"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  ASSERT_TRUE(r.policies.contains("template-seek"));
  EXPECT_NE(r.policies.at("template-seek").factory, nullptr);  // opened, not declared
  EXPECT_NO_THROW(r.policies.create("template-seek", {{"caution", "0.5"}}));
  // The current manifest is trusted as it is: nothing opened, no warning.
  d.write("mnav_template_seek.manifest.json", text);
  Registries r2;
  testing::internal::CaptureStderr();
  mnav::declare_from_manifest(mnav::manifest_path(mod), r2);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  ASSERT_TRUE(r2.policies.contains("template-seek"));
  EXPECT_EQ(r2.policies.at("template-seek").factory, nullptr);
}

// A file without a build id is known by its SHA-256, as sha256sum gives it.
TEST(Manifest, ModuleIdentityWithoutBuildIdIsTheFileHash) {
  Dir d("noid");
  const std::string f = d.write("plain.so", "abc");
  EXPECT_EQ(mnav::module_identity(f), "sha256:ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

// Broken manifests: one error naming the manifest file and the field, and
// nothing declared.
TEST(Manifest, BrokenManifestsNameFileAndField) {
  Dir d("broken");
  const std::string mod = d.module(kTemplate);
  const std::string good = mnav::make_manifest(mod);
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) t.replace(at, from.size(), to);
    return t;
  };
  const struct {
    std::string text, field, words;
  } cases[] = {
      {"{\"mnav_plugin_manifest\": 1, \"abi\": ", "", "not valid JSON"},
      {"[1, 2]", "", "not an mnav plugin manifest"},
      {with("\"abi\": " + std::to_string(mnav::kPluginAbiVersion), "\"abi\": 2"), "abi", "ABI version 2"},
      {with("\"module\": \"mnav_template_seek.so\"", "\"module\": \"missing.so\""), "module", "not found"},
      {with("\"module\": \"mnav_template_seek.so\"", "\"module\": \"../x.so\""), "module", "file name"},
      {with("\"kind\": \"policy\"", "\"kind\": \"planner\""), "entries[0].kind", "not policy"},
      {with("\"type\": \"double\"", "\"type\": \"float\""), "entries[0].params[0].type", "not bool"},
      {with("\"default\": 0.5", "\"default\": \"half\""), "entries[0].params[0].default", "not a double"},
      {with("\"default\": 0.5", "\"default\": 500.0"), "params.clearance", "range"},
      {with("\"unit\": \"m\"", "\"unit\": 3"), "entries[0].params[0].unit", "expected string"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.field + ": " + c.words);
    const std::string path = d.write("mnav_template_seek.manifest.json", c.text);
    Registries r;
    const std::string e = error_of([&] { mnav::declare_from_manifest(path, r); });
    EXPECT_EQ(e.rfind(path, 0), 0u) << e;  // starts with the file
    EXPECT_NE(e.find(c.field), std::string::npos) << e;
    EXPECT_NE(e.find(c.words), std::string::npos) << e;
    EXPECT_TRUE(r.policies.entries().empty());
  }
}

// MNAV_PLUGIN_PATH: a module with a manifest beside it is declared, one
// without is loaded at once.
TEST(Manifest, PluginPathDeclaresWhereAManifestIsBeside) {
  Dir d("path");
  const std::string mod = d.module(kTemplate);
  Registries eager;
  mnav::load_plugin_path(d.dir.string(), eager);
  EXPECT_NE(eager.policies.at("template-seek").factory, nullptr);
  d.write("mnav_template_seek.manifest.json", mnav::make_manifest(mod));
  Registries lazy;
  mnav::load_plugin_path(d.dir.string(), lazy);
  EXPECT_EQ(lazy.policies.at("template-seek").factory, nullptr);
  EXPECT_NE(lazy.policies.create("template-seek", {}), nullptr);
}
