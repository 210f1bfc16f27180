#include "weights.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <type_traits>
#include <sstream>
#include <tuple>

#include "mnav/core/error.hpp"
#include "mnav/core/hash.hpp"
#include "mnav/core/io.hpp"

namespace mnav::policies {

using nlohmann::json;

std::string sidecar_path(const std::string& pt) {
  std::filesystem::path p(pt);
  p.replace_extension(".json");
  return p.string();
}

std::uint64_t fnv1a_file(const std::string& path, std::uint64_t* size) {
  std::ifstream in(path, std::ios::binary);
  std::uint64_t h = 1469598103934665603ull, n = 0;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    const auto got = in.gcount();
    for (std::streamsize k = 0; k < got; ++k) {
      h ^= static_cast<unsigned char>(buf[k]);
      h *= 1099511628211ull;
    }
    n += static_cast<std::uint64_t>(got);
  }
  if (size) *size = n;
  return h;
}

json to_json(const ObsSpec& s) {
  json j;
  j["laser"] = {{"beams", s.laser.beams}, {"fov", s.laser.fov}, {"range", s.laser.range},
                {"frames", s.laser.frames}};
  // Written only for another sensor than laser2d, so sidecars stay as they were.
  if (s.laser_sensor != "laser2d") j["laser"]["sensor"] = s.laser_sensor;
  if (!s.laser_params.empty()) j["laser"]["params"] = s.laser_params;
  if (!s.use_map) {
    j["map"] = nullptr;
  } else if (s.builtin_map()) {
    j["map"] = {{"encoder", s.map_encoder},
                {"cells", s.map.cells},
                {"extent", s.map.extent},
                {"extra", s.map.extra == maps::MapExtra::Motion ? "motion" : "none"}};
  } else {
    // A plugin's encoder: its parameters as given, and the shape it reported.
    j["map"] = {{"encoder", s.map_encoder}, {"cells", s.map.cells}, {"channels", s.plugin_channels},
                {"params", s.map_params}};
  }
  // Written only when on, so sidecars without a guide stay as they were.
  if (s.guide) j["guide"] = {{"kind", "roadmap"}, {"clearance", s.guide_clearance}, {"lane", s.guide_lane}};
  return j;
}

namespace {

[[noreturn]] void bad(const std::string& file, const std::string& field, const std::string& msg) {
  throw Error(file, field, msg);
}

template <class T>
T get(const json& j, const char* key, const std::string& file, const std::string& field) {
  if (!j.is_object() || !j.contains(key)) bad(file, field + key, "missing");
  const json& v = j.at(key);
  if constexpr (std::is_integral_v<T>) {
    // An integer field holds an integer that fits: not 512.7, not -1 for an
    // unsigned field, not 2^40 for a 32-bit one (nlohmann would convert).
    if (!v.is_number_integer()) bad(file, field + key, "expected an integer, got " + v.dump());
    const bool fits = v.is_number_unsigned()
                          ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())
                          : v.get<std::int64_t>() >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
                                v.get<std::int64_t>() <= static_cast<std::int64_t>(std::numeric_limits<T>::max());
    if (!fits) bad(file, field + key, "integer out of range: " + v.dump());
    return static_cast<T>(v.is_number_unsigned() ? static_cast<T>(v.get<std::uint64_t>())
                                                 : static_cast<T>(v.get<std::int64_t>()));
  } else {
    try {
      return v.get<T>();
    } catch (const json::exception&) {
      bad(file, field + key, "wrong type");
    }
  }
}

// JSON with every object's keys distinct (nlohmann keeps the last of a
// repeated key silently).
json parse_strict(std::istream& in, const std::string& file) {
  std::vector<std::set<std::string>> keys;
  const json::parser_callback_t cb = [&](int, json::parse_event_t ev, json& parsed) {
    if (ev == json::parse_event_t::object_start) keys.emplace_back();
    else if (ev == json::parse_event_t::object_end && !keys.empty()) keys.pop_back();
    else if (ev == json::parse_event_t::key && !keys.empty() && !keys.back().insert(parsed.get<std::string>()).second)
      bad(file, parsed.get<std::string>(), "given twice");
    return true;
  };
  return json::parse(in, cb);
}

}  // namespace

// An optional object of strings (a plugin entry's parameters), at most 64.
std::map<std::string, std::string> string_map(const json& j, const char* key, const std::string& file,
                                              const std::string& field) {
  std::map<std::string, std::string> out;
  if (!j.is_object() || !j.contains(key) || j[key].is_null()) return out;
  const json& o = j[key];
  if (!o.is_object()) bad(file, field, "must be an object of strings");
  if (o.size() > 64) bad(file, field, "has more than 64 entries");
  for (const auto& [k, v] : o.items()) {
    if (!v.is_string()) bad(file, field + "." + k, "must be a string");
    out[k] = v.get<std::string>();
  }
  return out;
}

ObsSpec obs_from_json(const json& j, const std::string& file) {
  ObsSpec s;
  const json& l = j.contains("laser") ? j["laser"] : json();
  s.laser.beams = get<std::uint32_t>(l, "beams", file, "obs.laser.");
  s.laser.fov = get<double>(l, "fov", file, "obs.laser.");
  s.laser.range = get<double>(l, "range", file, "obs.laser.");
  s.laser.frames = get<std::uint32_t>(l, "frames", file, "obs.laser.");
  if (s.laser.beams < 11 || s.laser.beams > 8192) bad(file, "obs.laser.beams", "must be in [11, 8192]");
  if (s.laser.frames < 1 || s.laser.frames > 16) bad(file, "obs.laser.frames", "must be in [1, 16]");
  if (!(s.laser.range > 0) || !std::isfinite(s.laser.range)) bad(file, "obs.laser.range", "must be > 0");
  if (!(s.laser.fov > 0) || s.laser.fov > 6.2832) bad(file, "obs.laser.fov", "must be in (0, 2 pi]");
  if (l.contains("sensor")) {
    s.laser_sensor = get<std::string>(l, "sensor", file, "obs.laser.");
    if (s.laser_sensor.empty()) bad(file, "obs.laser.sensor", "must name a sensor");
  }
  s.laser_params = string_map(l, "params", file, "obs.laser.params");
  if (j.contains("map") && !j["map"].is_null()) {
    const json& m = j["map"];
    s.use_map = true;
    s.map_encoder = get<std::string>(m, "encoder", file, "obs.map.");
    if (s.map_encoder.empty()) bad(file, "obs.map.encoder", "must name a map encoder");
    s.map.cells = get<std::uint32_t>(m, "cells", file, "obs.map.");
    if (s.map.cells < 8 || s.map.cells > 1024) bad(file, "obs.map.cells", "must be in [8, 1024]");
    if (s.builtin_map()) {
      s.map.extent = get<double>(m, "extent", file, "obs.map.");
      if (!(s.map.extent > 0) || !std::isfinite(s.map.extent)) bad(file, "obs.map.extent", "must be > 0");
      const std::string extra = m.contains("extra") ? get<std::string>(m, "extra", file, "obs.map.") : "none";
      if (extra != "none" && extra != "motion") bad(file, "obs.map.extra", "must be none or motion");
      s.map.extra = extra == "motion" ? maps::MapExtra::Motion : maps::MapExtra::None;
    } else {
      // Another encoder (a plugin's): resolved through the registry when a
      // policy is built (make_map_encoder checks it gives this shape).
      s.map.extent = 0.0;
      s.plugin_channels = get<std::uint32_t>(m, "channels", file, "obs.map.");
      if (s.plugin_channels < 1 || s.plugin_channels > 16) bad(file, "obs.map.channels", "must be in [1, 16]");
      s.map_params = string_map(m, "params", file, "obs.map.params");
    }
  }
  if (j.contains("guide") && !j["guide"].is_null()) {
    const json& g = j["guide"];
    if (get<std::string>(g, "kind", file, "obs.guide.") != "roadmap") bad(file, "obs.guide.kind", "must be roadmap");
    s.guide = true;
    s.guide_clearance = get<double>(g, "clearance", file, "obs.guide.");
    if (!(s.guide_clearance >= 0) || !(s.guide_clearance <= 10)) bad(file, "obs.guide.clearance", "must be in [0, 10]");
    s.guide_lane = g.contains("lane") ? get<double>(g, "lane", file, "obs.guide.") : 0.0;
    if (!(s.guide_lane >= 0) || !(s.guide_lane <= 10)) bad(file, "obs.guide.lane", "must be in [0, 10]");
  }
  return s;
}

void save_weights(const std::string& pt, ActorCritic& net, const WeightsMeta& meta) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::path(pt).has_parent_path()) fs::create_directories(fs::path(pt).parent_path(), ec);
  // Serialised in memory, then written with the sidecar all or nothing: a
  // full disk is one error here, never libtorch's archive writer failing
  // in a destructor (SIGABRT).
  std::ostringstream archive(std::ios::binary);
  try {
    torch::save(net, archive);
  } catch (const c10::Error& e) {
    bad(pt, "", std::string("cannot serialise weights: ") + e.what_without_backtrace());
  }
  const std::string bytes = archive.str();
  std::uint64_t hash = 1469598103934665603ull;
  for (const char c : bytes) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ull;
  }
  json j;
  j["format"] = "mnav-weights";
  j["version"] = 1;
  j["network"] = meta.net.network;
  j["model_file"] = fs::path(pt).filename().string();
  j["model_bytes"] = static_cast<std::uint64_t>(bytes.size());
  char hex[32];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  j["model_fnv1a64"] = hex;
  j["net"] = {{"frames", meta.net.frames}, {"beams", meta.net.beams}, {"map_cells", meta.net.map_cells},
              {"map_channels", meta.net.map_channels}};
  j["obs"] = to_json(meta.obs);
  j["obs_norm"] = {{"count", meta.norm.count}, {"mean", meta.norm.mean}, {"var", meta.norm.var}};
  j["provenance"] = meta.provenance;
  OutputFiles files;
  files.add(pt, bytes);
  files.add(sidecar_path(pt), j.dump(1) + "\n");
  files.commit();
}

LoadedWeights load_weights(const std::string& pt, const std::string& expect) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(pt, ec)) bad(pt, "", "weights file not found");
  const std::string sc = sidecar_path(pt);
  if (!fs::is_regular_file(sc, ec)) bad(sc, "", "weights sidecar not found (expected beside " + pt + ")");
  json j;
  {
    std::ifstream in(sc);
    try {
      j = parse_strict(in, sc);
    } catch (const json::exception& e) {
      bad(sc, "", std::string("not valid JSON: ") + e.what());
    }
  }
  if (get<std::string>(j, "format", sc, "") != "mnav-weights") bad(sc, "format", "not an mnav weights sidecar");
  if (get<int>(j, "version", sc, "") != 1) bad(sc, "version", "unsupported version");
  LoadedWeights w;
  w.meta.net.network = get<std::string>(j, "network", sc, "");
  if (w.meta.net.network != "local-drl" && w.meta.net.network != "deepmnavigate")
    bad(sc, "network", "unknown network '" + w.meta.net.network + "'");
  if (!expect.empty() && expect != w.meta.net.network)
    bad(sc, "network", "these are " + w.meta.net.network + " weights, not " + expect);
  std::uint64_t size = 0;
  const std::uint64_t hash = fnv1a_file(pt, &size);
  if (size != get<std::uint64_t>(j, "model_bytes", sc, ""))
    bad(pt, "", "truncated or wrong weights file (" + std::to_string(size) + " bytes, the sidecar says " +
                    std::to_string(j["model_bytes"].get<std::uint64_t>()) + ")");
  char hex[32];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  if (hex != get<std::string>(j, "model_fnv1a64", sc, "")) bad(pt, "", "corrupt weights file (hash mismatch)");
  const json& n = j.contains("net") ? j["net"] : json();
  w.meta.net.frames = get<int>(n, "frames", sc, "net.");
  w.meta.net.beams = get<int>(n, "beams", sc, "net.");
  w.meta.net.map_cells = get<int>(n, "map_cells", sc, "net.");
  w.meta.net.map_channels = get<int>(n, "map_channels", sc, "net.");
  // Shape bounds before anything is allocated from them (a huge
  // map_cells in a local-drl sidecar overflowed the map branch's size).
  if ((w.meta.net.network == "local-drl") != (w.meta.net.map_cells == 0))
    bad(sc, "net.map_cells", w.meta.net.network == "local-drl" ? "must be 0 for local-drl (it has no map)"
                                                                : "must be > 0 for deepmnavigate");
  if (w.meta.net.map_cells < 0 || w.meta.net.map_cells > 1024) bad(sc, "net.map_cells", "must be in [0, 1024]");
  if (w.meta.net.map_channels < 1 || w.meta.net.map_channels > 16) bad(sc, "net.map_channels", "must be in [1, 16]");
  w.meta.obs = obs_from_json(j.contains("obs") ? j["obs"] : json(), sc);
  if (w.meta.net.frames != static_cast<int>(w.meta.obs.laser.frames) ||
      w.meta.net.beams != static_cast<int>(w.meta.obs.laser.beams))
    bad(sc, "net", "network shape does not match the laser configuration");
  if ((w.meta.net.network == "deepmnavigate") != w.meta.obs.use_map ||
      (w.meta.obs.use_map && (w.meta.net.map_cells != static_cast<int>(w.meta.obs.map.cells) ||
                              w.meta.net.map_channels != w.meta.obs.map_channels())))
    bad(sc, "obs.map", "map configuration does not match the network");
  const json& on = j.contains("obs_norm") ? j["obs_norm"] : json();
  w.meta.norm.count = get<double>(on, "count", sc, "obs_norm.");
  if (!(w.meta.norm.count >= 0) || !std::isfinite(w.meta.norm.count)) bad(sc, "obs_norm.count", "must be finite and >= 0");
  w.meta.norm.mean = get<std::vector<double>>(on, "mean", sc, "obs_norm.");
  w.meta.norm.var = get<std::vector<double>>(on, "var", sc, "obs_norm.");
  if (w.meta.norm.mean.size() != w.meta.obs.vec_size() || w.meta.norm.var.size() != w.meta.obs.vec_size())
    bad(sc, "obs_norm", "statistics have the wrong length");
  for (double v : w.meta.norm.var)
    if (!(v >= 0) || !std::isfinite(v)) bad(sc, "obs_norm.var", "must be finite and >= 0");
  for (double v : w.meta.norm.mean)
    if (!std::isfinite(v)) bad(sc, "obs_norm.mean", "must be finite");
  if (j.contains("provenance")) w.meta.provenance = j["provenance"];
  w.net = ActorCritic(w.meta.net);
  // libtorch's load replaces tensors whatever their shape: record the shapes
  // the sidecar's configuration implies and compare after loading.
  std::map<std::string, std::vector<int64_t>> expected;
  for (const auto& p : w.net->named_parameters()) expected[p.key()] = p.value().sizes().vec();
  try {
    torch::load(w.net, pt);
  } catch (const c10::Error& e) {
    std::string msg = e.what_without_backtrace();
    if (auto nl = msg.find('\n'); nl != std::string::npos) msg.resize(nl);
    bad(pt, "", "cannot load weights (corrupt, or another network shape): " + msg);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    // The archive reader's own checks stop at libtorch's errors; a damaged
    // pickle can also fail in the standard library (an index out of range).
    bad(pt, "", std::string("cannot load weights (corrupt archive): ") + e.what());
  }
  for (const auto& p : w.net->named_parameters()) {
    const auto got = p.value().sizes().vec();
    if (got != expected[p.key()])
      bad(pt, "", "cannot load weights: '" + p.key() + "' has shape " + c10::str(p.value().sizes()) +
                      " in the archive, the sidecar's configuration needs " + c10::str(c10::IntArrayRef(expected[p.key()])));
    if (!torch::isfinite(p.value()).all().item<bool>()) bad(pt, "", "weights contain NaN or infinity");
  }
  w.net->eval();
  return w;
}

std::string weights_sha256(const std::string& file) {
  namespace fs = std::filesystem;
  static std::mutex m;
  static std::map<std::string, std::tuple<std::uintmax_t, fs::file_time_type, std::string>> cache;
  std::error_code ec;
  const auto size = fs::file_size(file, ec);
  const auto time = fs::last_write_time(file, ec);
  std::lock_guard<std::mutex> lock(m);
  if (auto it = cache.find(file);
      !ec && it != cache.end() && std::get<0>(it->second) == size && std::get<1>(it->second) == time)
    return std::get<2>(it->second);
  std::string h = sha256_file(file);
  if (!ec) cache[file] = {size, time, h};
  return h;
}

}  // namespace mnav::policies
