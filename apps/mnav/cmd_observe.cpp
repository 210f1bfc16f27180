// mnav observe: what one agent sees (laser scan and motion-information map).
#include <cairo.h>

#include <algorithm>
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

// Map codes 0..4: free, own disc, other agents, own goal, obstacles.
constexpr double kColours[5][3] = {
    {1.00, 1.00, 1.00}, {0.85, 0.10, 0.10}, {0.95, 0.60, 0.05}, {0.10, 0.65, 0.20}, {0.20, 0.35, 0.80}};

cairo_status_t append_png(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

// A figure of the observe/saliency kind: light grey, its title at the top
// left; png() encodes it. The surface lives as long as the Figure.
struct Figure {
  cairo_surface_t* surf;
  cairo_t* cr;
  Figure(int width, int height, int margin, const std::string& title)
      : surf(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height)), cr(cairo_create(surf)) {
    cairo_set_source_rgb(cr, 0.93, 0.93, 0.93);
    cairo_paint(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 14);
    cairo_move_to(cr, margin, 26);
    cairo_show_text(cr, title.c_str());
  }
  Figure(const Figure&) = delete;
  Figure& operator=(const Figure&) = delete;
  ~Figure() {
    cairo_destroy(cr);
    cairo_surface_destroy(surf);
  }
  std::string png(const char* name) {
    cairo_surface_flush(surf);
    std::string out;
    if (cairo_surface_write_to_png_stream(surf, append_png, &out) != CAIRO_STATUS_SUCCESS)
      throw Error("", name, "cannot encode PNG");
    return out;
  }
};

// Left: the map (cells coloured by code, north up / heading right). Right:
// the scan in the agent frame (heading right), hits red, max range grey.
std::string observe_png(const std::vector<int>& map, std::uint32_t n, const sensors::Laser2D& laser,
                        const std::vector<double>& ranges, const std::string& title) {
  const int panel = 512, margin = 24, top = 40;
  const int width = 2 * panel + 3 * margin, height = panel + top + margin;
  Figure fig(width, height, margin, title);
  cairo_t* cr = fig.cr;

  // Map panel.
  const double cs = static_cast<double>(panel) / n;
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_rectangle(cr, margin, top, panel, panel);
  cairo_fill(cr);
  for (std::uint32_t r = 0; r < n; ++r)
    for (std::uint32_t c = 0; c < n; ++c) {
      const int v = map[std::size_t{r} * n + c];
      if (v <= 0 || v > 4) continue;
      cairo_set_source_rgb(cr, kColours[v][0], kColours[v][1], kColours[v][2]);
      cairo_rectangle(cr, margin + c * cs, top + r * cs, std::max(cs, 1.0), std::max(cs, 1.0));
      cairo_fill(cr);
    }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, margin + 0.5, top + 0.5, panel - 1, panel - 1);
  cairo_stroke(cr);

  // Scan panel: agent at the centre, heading to the right.
  const double ox = 2 * margin + panel + panel / 2.0, oy = top + panel / 2.0;
  const double scale = (panel / 2.0 - 8) / laser.config().range;
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_rectangle(cr, 2 * margin + panel, top, panel, panel);
  cairo_fill(cr);
  cairo_set_line_width(cr, 0.5);
  for (std::uint32_t k = 0; k < ranges.size(); ++k) {
    const double a = laser.beam_angle(k), r = ranges[k];
    const bool hit = r < laser.config().range;
    cairo_set_source_rgba(cr, hit ? 0.9 : 0.6, hit ? 0.2 : 0.6, hit ? 0.2 : 0.6, 0.6);
    cairo_move_to(cr, ox, oy);
    cairo_line_to(cr, ox + scale * r * std::cos(a), oy - scale * r * std::sin(a));
    cairo_stroke(cr);
  }
  cairo_set_source_rgb(cr, kColours[1][0], kColours[1][1], kColours[1][2]);
  cairo_arc(cr, ox, oy, 4, 0, 2 * 3.14159265358979323846);
  cairo_fill(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, 2 * margin + panel + 0.5, top + 0.5, panel - 1, panel - 1);
  cairo_stroke(cr);

  return fig.png("observe.png");
}

// Saliency over a map panel: translucent yellow, opacity in proportion to
// the value over the panel's largest (the paper's "yellow area").
void draw_saliency_map(cairo_t* cr, const SaliencyFigure& f, const std::vector<double>& s, double x0, double y0,
                       double size, const char* label) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_rectangle(cr, x0, y0, size, size);
  cairo_fill(cr);
  const double cs = size / f.cells;
  // The map's codes in quiet colours under the overlay: own disc red, other
  // robots blue, own goal green, obstacles grey.
  static constexpr double kCode[5][3] = {
      {1.0, 1.0, 1.0}, {0.85, 0.10, 0.10}, {0.15, 0.30, 0.85}, {0.10, 0.65, 0.20}, {0.55, 0.55, 0.55}};
  for (std::uint32_t r = 0; r < f.cells; ++r)
    for (std::uint32_t c = 0; c < f.cells; ++c) {
      const int v = f.codes[std::size_t{r} * f.cells + c];
      if (v <= 0 || v > 4) continue;
      cairo_set_source_rgb(cr, kCode[v][0], kCode[v][1], kCode[v][2]);
      cairo_rectangle(cr, x0 + c * cs, y0 + r * cs, cs, cs);
      cairo_fill(cr);
    }
  double top = 0.0;
  for (const double v : s) top = std::max(top, v);
  if (top > 0.0)
    for (std::size_t a = 0; a < f.rows.size(); ++a)
      for (std::size_t b = 0; b < f.cols.size(); ++b) {
        const double u = s[a * f.cols.size() + b] / top;
        if (u <= 0.0) continue;
        const double w = std::min<double>(f.stride, f.cells - f.cols[b]) * cs;
        const double h = std::min<double>(f.stride, f.cells - f.rows[a]) * cs;
        cairo_set_source_rgba(cr, 1.0, 0.85, 0.0, 0.85 * u);
        cairo_rectangle(cr, x0 + f.cols[b] * cs, y0 + f.rows[a] * cs, w, h);
        cairo_fill(cr);
      }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, x0 + 0.5, y0 + 0.5, size - 1, size - 1);
  cairo_stroke(cr);
  char text[160];
  std::snprintf(text, sizeof text, "%s (max %.3g)%s", label, top, f.local ? ", heading to the right" : ", north up");
  cairo_set_font_size(cr, 12);
  cairo_move_to(cr, x0, y0 + size + 16);
  cairo_show_text(cr, text);
}

}  // namespace

std::string saliency_png(const SaliencyFigure& f) {
  const int panel = 400, margin = 24, top = 40, foot = 28;
  const int panels = f.cells > 0 ? 3 : 1;
  const int width = panels * panel + (panels + 1) * margin, height = panel + top + foot + margin;
  Figure fig(width, height, margin, f.title);
  cairo_t* cr = fig.cr;
  double x = margin;
  if (f.cells > 0) {
    draw_saliency_map(cr, f, f.action, x, top, panel, "map: action saliency");
    x += panel + margin;
    draw_saliency_map(cr, f, f.value, x, top, panel, "map: value saliency");
    x += panel + margin;
  }
  // The newest scan, agent at the centre, heading to the right: every ray
  // grey, overlaid in yellow-to-red by the action's saliency of its beam
  // (all frames perturbed together).
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_rectangle(cr, x, top, panel, panel);
  cairo_fill(cr);
  const double ox = x + panel / 2.0, oy = top + panel / 2.0, scale = (panel / 2.0 - 8) / f.range;
  double best = 0.0;
  for (const double v : f.beam_action) best = std::max(best, v);
  cairo_set_line_width(cr, 0.6);
  for (std::size_t k = 0; k < f.beam_angle.size(); ++k) {
    const double a = f.beam_angle[k], r = f.beam_range[k], u = best > 0.0 ? f.beam_action[k] / best : 0.0;
    cairo_set_source_rgba(cr, 0.6, 0.6, 0.6, 0.5);
    cairo_move_to(cr, ox, oy);
    cairo_line_to(cr, ox + scale * r * std::cos(a), oy - scale * r * std::sin(a));
    cairo_stroke(cr);
    if (u <= 0.0) continue;
    cairo_set_source_rgba(cr, 1.0, 0.85 * (1.0 - u), 0.0, 0.2 + 0.8 * u);
    cairo_move_to(cr, ox, oy);
    cairo_line_to(cr, ox + scale * r * std::cos(a), oy - scale * r * std::sin(a));
    cairo_stroke(cr);
  }
  cairo_set_source_rgb(cr, 0.85, 0.10, 0.10);
  cairo_arc(cr, ox, oy, 4, 0, 2 * 3.14159265358979323846);
  cairo_fill(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, x + 0.5, top + 0.5, panel - 1, panel - 1);
  cairo_stroke(cr);
  char text[160];
  std::snprintf(text, sizeof text, "laser (newest frame): action saliency, all frames (max %.3g)", best);
  cairo_set_font_size(cr, 12);
  cairo_move_to(cr, x, top + panel + 16);
  cairo_show_text(cr, text);

  return fig.png("saliency.png");
}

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
  const long long agent = a.get_int("--agent", 0, 0, (1LL << 31));
  if (agent >= static_cast<long long>(sc.agents.size()))
    throw Error(sc.source, "--agent",
                "index " + std::to_string(agent) + " out of range (the scenario has " +
                    std::to_string(sc.agents.size()) + " agents)");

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
    char ext[40];
    std::snprintf(ext, sizeof ext, "%.17g", mc.extent);
    map_params = {{"cells", std::to_string(mc.cells)}, {"extent", ext}, {"extra", extra}};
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
  files.add(dir + "/observe.png", observe_png(dense, cells, laser, ranges, title));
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
