// mnav observe: what one agent sees (laser scan and motion-information map).
#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "cli.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/io.hpp"
#include "mnav/core/policy.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/maps/motion_map.hpp"
#include "mnav/core/registry.hpp"
#include "mnav/sensors/laser2d.hpp"

namespace mnav::app {

namespace {

double parse_extent(const std::string& text) {
  double v = 0;
  if (!parse_number(text, v)) throw Error("", "--extent", "expected a number of metres, got '" + text + "'");
  if (!(v > 0.0)) throw Error("", "--extent", "must be a finite number > 0, got '" + text + "'");
  return v;
}

}  // namespace

int cmd_observe(const std::vector<std::string>& argv) {
  Args a(argv, {}, {"--agent", "--map", "--cells", "--extent", "--extra", "--steps", "--policy", "--out"}, {});
  if (a.positional().size() != 1) throw Error("", "SCENARIO", "mnav observe needs exactly one scenario file");
  if (!a.has("--agent")) throw Error("", "--agent", "required (index of the observing agent)");
  if (!a.has("--out")) throw Error("", "--out", "required (output directory)");
  // --map NAME or NAME:K=V[:K=V...]: any registered map encoder (a
  // plugin's too); --cells, --extent and --extra are the built-ins' own.
  std::vector<std::string> items;
  {
    const std::string m = a.get("--map").value_or("global-map");
    std::size_t from = 0;
    for (std::size_t k = 0; k <= m.size(); ++k)
      if (k == m.size() || m[k] == ',') items.push_back(m.substr(from, k - from)), from = k + 1;
  }
  const auto variants = policy_variants(items, "--map");
  if (variants.size() != 1) throw Error("", "--map", "one map encoder, NAME or NAME:K=V[:K=V...]");
  const std::string map_name = variants[0].name;
  const bool builtin = map_name == "global-map" || map_name == "local-map";
  registries().maps.at(map_name, "--map");
  if (builtin && !variants[0].params.empty())
    throw Error("", "--map", map_name + " takes --cells, --extent and --extra, not NAME:K=V parameters");
  for (const char* f : {"--cells", "--extent", "--extra"})
    if (!builtin && a.has(f))
      throw Error("", f, std::string("is for global-map and local-map; give '") + map_name + "' its parameters as --map " +
                             map_name + ":K=V");
  const long long cells_opt = a.get_int("--cells", 0, 1, 4096);
  const double extent_opt = a.has("--extent") ? parse_extent(*a.get("--extent")) : 0.0;  // > 0 when given
  const long long steps = a.get_int("--steps", 0, 0, 100000000);
  const std::string extra = a.get("--extra").value_or("none");
  if (extra != "none" && extra != "motion")
    throw Error("", "--extra", "unknown extra channels '" + extra + "' (available: none, motion)");

  Scenario sc = load_scenario(a.positional()[0]);
  // The scenario's own range, not the integer type's.
  const long long agent = a.get_int("--agent", 0, LLONG_MIN, LLONG_MAX);
  if (agent < 0 || agent >= static_cast<long long>(sc.agents.size()))
    throw Error(sc.source, "--agent",
                "no agent " + std::to_string(agent) + " (the scenario's agents are 0 to " +
                    std::to_string(sc.agents.size() - 1) + ")");

  RunOptions opt;
  opt.policy = a.get("--policy");
  if (opt.policy) registries().policies.at(*opt.policy, "--policy");
  Simulation sim(sc, registries(), opt);
  for (long long k = 0; k < steps && !sim.scene().done(); ++k) sim.step();
  const Scene& scene = sim.scene();
  const auto id = static_cast<AgentId>(agent);

  // The paper preset's cells; --cells / --extent override them. The default
  // extent covers the scene: the global map (centred on the origin) every
  // obstacle, start and goal; the local map (centred on the agent) all of
  // them from where the agent is, plus a 1 m margin.
  const maps::MapFrame frame = map_name == "local-map" ? maps::MapFrame::Local : maps::MapFrame::Global;
  maps::MapConfig mc = maps::map_preset(frame, "paper");
  std::map<std::string, std::string> map_params = variants[0].params;
  if (builtin) {
    if (cells_opt != 0) mc.cells = static_cast<std::uint32_t>(cells_opt);
    if (extent_opt > 0.0) {
      mc.extent = extent_opt;
    } else {
      const Vec2 c = frame == maps::MapFrame::Local ? scene.position(id) : Vec2{0.0, 0.0};
      double reach = 0.0;
      auto cover = [&](Vec2 p) { reach = std::max({reach, std::abs(p.x - c.x), std::abs(p.y - c.y)}); };
      for (const auto& poly : sc.obstacles)
        for (const Vec2 v : poly) cover(v);
      for (const auto& ag : sc.agents) cover(ag.start), cover(ag.goal);
      for (AgentId j = 0; j < scene.num_agents(); ++j) cover(scene.position(j));
      mc.extent = 2.0 * (reach + 1.0);
    }
    // The shortest text that reads back as the same double.
    map_params = {{"cells", std::to_string(mc.cells)}, {"extent", to_string(ParamValue{mc.extent})}, {"extra", extra}};
  }
  // Through the registry: a plugin's encoder is opened here.
  std::unique_ptr<MapEncoder> encoder = registries().maps.create(map_name, map_params, "--map");
  encoder->reset(scene);
  const std::uint32_t cells = encoder->cells(), channels = encoder->channels();
  if (cells < 1 || cells > 4096 || channels < 1 || channels > 64)
    throw Error("", "--map", "map encoder '" + map_name + "' reports " + std::to_string(channels) + " x " +
                                 std::to_string(cells) + " cells (observe draws 1..64 channels of 1..4096 cells)");
  sensors::Laser2D laser;

  std::vector<double> ranges(laser.config().beams);
  laser.scan(scene, id, ranges);
  SparseMap sm;
  const AgentId ids[] = {id};
  encoder->encode(scene, ids, std::span<SparseMap>(&sm, 1));
  // Channel 0 as values (the built-ins' codes 0..4); extra channels as floats.
  const std::size_t plane = std::size_t{cells} * cells;
  std::vector<float> values(plane, 0.0f);
  std::vector<float> extra_dense(plane * (channels - 1), 0.0f);
  for (const auto& [idx, v] : sm.entries) {
    if (idx >= plane * channels)
      throw Error("", "--map", "map encoder '" + map_name + "' wrote entry " + std::to_string(idx) +
                                   " past its " + std::to_string(plane * channels) + " cells");
    if (idx < plane) values[idx] = v;
    else extra_dense[idx - plane] = v;
  }
  std::vector<int> dense(plane, 0);  // the picture colours codes 1..4
  for (std::size_t k = 0; k < plane; ++k) dense[k] = static_cast<int>(std::lround(values[k]));

  renderer();  // observe.png's library, before the work
  const std::string dir = *a.get("--out");
  OutputFiles files;  // every file, or none
  files.make_dir(dir, "--out");
  std::string scan = "beam,angle,range\n";
  char buf[96];
  for (std::uint32_t k = 0; k < ranges.size(); ++k) {
    std::snprintf(buf, sizeof buf, "%u,%.17g,%.17g\n", k, laser.beam_angle(k), ranges[k]);
    scan += buf;
  }
  std::string map;
  map.reserve(plane * 2);
  for (std::uint32_t r = 0; r < cells; ++r) {
    for (std::uint32_t c = 0; c < cells; ++c) {
      if (c) map += ',';
      const float v = values[std::size_t{r} * cells + c];
      if (v >= 0.0f && v <= 9.0f && v == std::floor(v)) {
        map += static_cast<char>('0' + static_cast<int>(v));  // a code (the built-ins' only kind)
      } else {
        std::snprintf(buf, sizeof buf, "%.6g", static_cast<double>(v));
        map += buf;
      }
    }
    map += '\n';
  }
  char title[256];
  if (builtin)
    std::snprintf(title, sizeof title, "%s | agent %lld | t = %.1f s | %s %u x %u cells over %g m | laser %u beams",
                  sc.name.c_str(), agent, scene.time(), map_name.c_str(), cells, cells, mc.extent,
                  laser.config().beams);
  else
    std::snprintf(title, sizeof title, "%s | agent %lld | t = %.1f s | %s %u x %u cells | laser %u beams",
                  sc.name.c_str(), agent, scene.time(), map_name.c_str(), cells, cells, laser.config().beams);
  files.add(dir + "/scan.csv", scan);
  files.add(dir + "/map.csv", map);
  // Extra channels: same layout as map.csv, 6 significant digits.
  // A plugin encoder's channels 1.. are map_channel1.csv, ...
  static const char* const kExtraFiles[] = {"map_heading_cos.csv", "map_heading_sin.csv", "map_speed.csv"};
  for (std::uint32_t ch = 1; ch < channels; ++ch) {
    const float* src = extra_dense.data() + (ch - 1) * plane;
    std::string csv;
    csv.reserve(plane * 2);
    for (std::uint32_t r = 0; r < cells; ++r) {
      for (std::uint32_t c = 0; c < cells; ++c) {
        if (c) csv += ',';
        std::snprintf(buf, sizeof buf, "%.6g", static_cast<double>(src[std::size_t{r} * cells + c]));
        csv += buf;
      }
      csv += '\n';
    }
    files.add(dir + "/" + (builtin && ch <= 3 ? std::string(kExtraFiles[ch - 1])
                                               : "map_channel" + std::to_string(ch) + ".csv"),
              csv);
  }
  ObserveFigure fig{title, cells, std::move(dense), {}, std::move(ranges), laser.config().range};
  for (std::uint32_t k = 0; k < fig.beam_range.size(); ++k) fig.beam_angle.push_back(laser.beam_angle(k));
  files.add(dir + "/observe.png", renderer().observe_png(fig));
  files.commit();
  std::printf("agent %lld at t = %.2f s: %zu non-zero map cells, %s/scan.csv, map.csv, %sobserve.png\n", agent,
              scene.time(), static_cast<std::size_t>(std::count_if(sm.entries.begin(), sm.entries.end(),
                                                                  [&](const auto& e) { return e.first < plane; })),
              dir.c_str(),
              channels == 1 ? ""
              : builtin     ? "map_heading_cos.csv, map_heading_sin.csv, map_speed.csv, "
                            : "map_channel1.csv.., ");
  return 0;
}

}  // namespace mnav::app
