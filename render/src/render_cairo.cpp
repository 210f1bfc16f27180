// Trajectory pictures in the paper's style, drawn with cairo.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <span>
#include <string>

#include <cairo.h>
#include <cairo-svg.h>

#include "mnav/core/error.hpp"
#include "mnav/core/io.hpp"
#include "mnav/render/render.hpp"

namespace mnav {


namespace {

// Yellow (t = 0) to red (t = 1).
void time_colour(cairo_t* cr, double u, double alpha) {
  u = std::clamp(u, 0.0, 1.0);
  cairo_set_source_rgba(cr, 0.95, 0.85 * (1.0 - u) + 0.05, 0.05, alpha);
}

}  // namespace

namespace {

// Encodes and frees the surface; the PNG's bytes.
std::string png_bytes(cairo_surface_t* surf, const std::string& what) {
  std::string out;
  const cairo_status_t st = cairo_surface_write_to_png_stream(
      surf,
      [](void* closure, const unsigned char* data, unsigned int length) {
        static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
        return CAIRO_STATUS_SUCCESS;
      },
      &out);
  cairo_surface_destroy(surf);
  if (st != CAIRO_STATUS_SUCCESS) throw Error(what, "", std::string("cannot encode PNG: ") + cairo_status_to_string(st));
  return out;
}

}  // namespace

void write_curve_png(const std::string& path, const std::string& title, const std::string& xlabel,
                     const std::vector<CurveSeries>& series) {
  write_file_atomic(path, curve_png(title, xlabel, series));
}

std::string curve_png(const std::string& title, const std::string& xlabel, const std::vector<CurveSeries>& series) {
  const int W = 900, H = 500, L = 70, R = 20, T = 40, B = 50;
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& s : series)
    for (std::size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
      if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) continue;
      x0 = std::min(x0, s.x[k]); x1 = std::max(x1, s.x[k]);
      y0 = std::min(y0, s.y[k]); y1 = std::max(y1, s.y[k]);
    }
  if (!(x1 >= x0)) { x0 = 0; x1 = 1; y0 = 0; y1 = 1; }
  if (x1 == x0) x1 = x0 + 1;
  if (y1 == y0) { y0 -= 1; y1 += 1; }
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad; y1 += pad;
  auto X = [&](double x) { return L + (x - x0) / (x1 - x0) * (W - L - R); };
  auto Y = [&](double y) { return H - B - (y - y0) / (y1 - y0) * (H - T - B); };
  cairo_surface_t* surf = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, W, H);
  cairo_t* cr = cairo_create(surf);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 12);
  // Axes with five ticks each.
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_move_to(cr, L, T);
  cairo_line_to(cr, L, H - B);
  cairo_line_to(cr, W - R, H - B);
  cairo_stroke(cr);
  char buf[64];
  for (int k = 0; k <= 4; ++k) {
    const double yv = y0 + (y1 - y0) * k / 4, xv = x0 + (x1 - x0) * k / 4;
    std::snprintf(buf, sizeof buf, "%.3g", yv);
    cairo_move_to(cr, 5, Y(yv) + 4);
    cairo_show_text(cr, buf);
    std::snprintf(buf, sizeof buf, "%.4g", xv);
    cairo_move_to(cr, X(xv) - 10, H - B + 18);
    cairo_show_text(cr, buf);
  }
  cairo_move_to(cr, W / 2.0 - 30, H - 12);
  cairo_show_text(cr, xlabel.c_str());
  cairo_set_font_size(cr, 16);
  cairo_move_to(cr, L, 25);
  cairo_show_text(cr, title.c_str());
  const double colours[][3] = {{0.85, 0.1, 0.1}, {0.1, 0.35, 0.85}, {0.1, 0.6, 0.2},
                               {0.6, 0.3, 0.7}, {0.95, 0.55, 0.0}, {0.0, 0.0, 0.0}};
  cairo_set_font_size(cr, 12);
  for (std::size_t s = 0; s < series.size(); ++s) {
    const auto* c = colours[s % 6];
    cairo_set_source_rgb(cr, c[0], c[1], c[2]);
    cairo_set_line_width(cr, 1.8);
    bool pen = false;
    for (std::size_t k = 0; k < series[s].x.size() && k < series[s].y.size(); ++k) {
      const double x = series[s].x[k], y = series[s].y[k];
      if (!std::isfinite(x) || !std::isfinite(y)) { pen = false; continue; }
      if (pen) cairo_line_to(cr, X(x), Y(y)); else cairo_move_to(cr, X(x), Y(y));
      pen = true;
    }
    cairo_stroke(cr);
    cairo_move_to(cr, W - R - 200, T + 16 + 16 * static_cast<double>(s));
    cairo_show_text(cr, series[s].name.c_str());
  }
  cairo_destroy(cr);
  return png_bytes(surf, "curve plot");
}

void write_trajectory_png(const std::string& path, const Scene& scene, const Trajectory& tr,
                          const std::string& title) {
  write_file_atomic(path, trajectory_png(scene, tr, title));
}

namespace {

constexpr int kTrajSize = 1000, kTrajTop = 40;

// The trajectory figure on `cr`, size x (size + top) units.
void draw_trajectories(cairo_t* cr, const Scene& scene, const Trajectory& tr, const std::string& title) {
  const std::size_t n = tr.agents, ns = tr.samples();
  // World bounds: every sample, goal and obstacle vertex, plus a margin.
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  auto grow = [&](double x, double y) {
    x0 = std::min(x0, x); x1 = std::max(x1, x);
    y0 = std::min(y0, y); y1 = std::max(y1, y);
  };
  for (std::size_t j = 0; j < tr.x.size(); ++j) grow(tr.x[j], tr.y[j]);
  for (AgentId i = 0; i < scene.num_agents(); ++i) grow(scene.goal(i).x, scene.goal(i).y);
  for (const auto& o : scene.obstacles())
    for (const auto& v : o) grow(v.x, v.y);
  if (!(x1 >= x0)) { x0 = y0 = -1; x1 = y1 = 1; }
  const double span = std::max({x1 - x0, y1 - y0, 1.0}) * 1.06;
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
  const int size = kTrajSize, top = kTrajTop;
  const double scale = size / span;
  auto X = [&](double x) { return (x - cx) * scale + size / 2.0; };
  auto Y = [&](double y) { return top + size / 2.0 - (y - cy) * scale; };

  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);

  cairo_set_source_rgb(cr, 0.20, 0.40, 0.85);  // obstacles: blue
  for (const auto& o : scene.obstacles()) {
    cairo_move_to(cr, X(o[0].x), Y(o[0].y));
    for (std::size_t k = 1; k < o.size(); ++k) cairo_line_to(cr, X(o[k].x), Y(o[k].y));
    cairo_close_path(cr);
    cairo_fill(cr);
  }

  const double t_end = ns ? std::max(tr.t.back(), 1e-9) : 1.0;
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  // Over kMaxTrajectorySegments segments, every `every`-th sample is drawn
  // (and the last): a segment is one path in the SVG, about 50 bytes.
  const std::size_t segments = ns > 1 ? n * (ns - 1) : 0;
  const std::size_t every = std::max<std::size_t>(1, (segments + kMaxTrajectorySegments - 1) / kMaxTrajectorySegments);
  for (std::size_t i = 0; i < n; ++i) {
    const double lw = std::max(1.0, 0.35 * scene.radius(static_cast<AgentId>(i)) * scale);
    cairo_set_line_width(cr, lw);
    for (std::size_t k = every; k < ns + every - 1; k += every) {
      const std::size_t kk = std::min(k, ns - 1);
      const std::size_t a = (k - every) * n + i, b = kk * n + i;
      if (tr.x[a] == tr.x[b] && tr.y[a] == tr.y[b]) continue;
      time_colour(cr, tr.t[kk] / t_end, 0.35 + 0.65 * tr.t[kk] / t_end);
      cairo_move_to(cr, X(tr.x[a]), Y(tr.y[a]));
      cairo_line_to(cr, X(tr.x[b]), Y(tr.y[b]));
      cairo_stroke(cr);
    }
  }
  for (std::size_t i = 0; i < n && ns; ++i) {
    const double rpx = std::max(2.0, scene.radius(static_cast<AgentId>(i)) * scale);
    const std::size_t first = i, last = (ns - 1) * n + i;
    cairo_set_source_rgb(cr, 1.0, 0.85, 0.0);  // start: yellow
    cairo_arc(cr, X(tr.x[first]), Y(tr.y[first]), rpx, 0, 2 * M_PI);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0.85, 0.05, 0.05);  // end: red
    cairo_arc(cr, X(tr.x[last]), Y(tr.y[last]), rpx, 0, 2 * M_PI);
    cairo_fill(cr);
    if (tr.status[last] == AgentStatus::Collided || tr.status[last] == AgentStatus::Stuck) {
      // Failures ringed in black (collided) or grey (stuck).
      const bool hit = tr.status[last] == AgentStatus::Collided;
      cairo_set_source_rgb(cr, hit ? 0 : 0.5, hit ? 0 : 0.5, hit ? 0 : 0.5);
      cairo_set_line_width(cr, 1.5);
      cairo_arc(cr, X(tr.x[last]), Y(tr.y[last]), rpx + 2.0, 0, 2 * M_PI);
      cairo_stroke(cr);
    }
  }

  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 18);
  cairo_move_to(cr, 10, 26);
  cairo_show_text(cr, title.c_str());
}

}  // namespace

std::string trajectory_png(const Scene& scene, const Trajectory& tr, const std::string& title) {
  cairo_surface_t* surf = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, kTrajSize, kTrajSize + kTrajTop);
  cairo_t* cr = cairo_create(surf);
  draw_trajectories(cr, scene, tr, title);
  cairo_destroy(cr);
  return png_bytes(surf, "trajectory plot");
}

namespace {

// Cairo names an SVG's groups after its process-wide surface counter
// ("surface33"): how many surfaces the process made before. The same plot
// must be the same bytes in any process (a second run, another MPI rank), so
// the ids are renumbered in order of first appearance.
std::string renumber_surface_ids(const std::string& svg) {
  static const std::string kWord = "surface";
  std::map<std::string, std::string> ids;
  std::string out;
  out.reserve(svg.size());
  std::size_t at = 0;
  for (std::size_t k; (k = svg.find(kWord, at)) != std::string::npos;) {
    std::size_t e = k + kWord.size();
    while (e < svg.size() && svg[e] >= '0' && svg[e] <= '9') ++e;
    out.append(svg, at, k + kWord.size() - at);
    if (e > k + kWord.size()) {
      const std::string num = svg.substr(k + kWord.size(), e - k - kWord.size());
      auto it = ids.emplace(num, std::to_string(ids.size() + 1)).first;
      out += it->second;
    }
    at = e;
  }
  out.append(svg, at, std::string::npos);
  return out;
}

}  // namespace

std::string trajectory_svg(const Scene& scene, const Trajectory& tr, const std::string& title) {
  std::string out;
  cairo_surface_t* surf = cairo_svg_surface_create_for_stream(
      [](void* closure, const unsigned char* data, unsigned int length) {
        static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
        return CAIRO_STATUS_SUCCESS;
      },
      &out, kTrajSize, kTrajSize + kTrajTop);
  cairo_t* cr = cairo_create(surf);
  draw_trajectories(cr, scene, tr, title);
  cairo_destroy(cr);
  cairo_surface_finish(surf);  // writes the document
  const cairo_status_t st = cairo_surface_status(surf);
  cairo_surface_destroy(surf);
  if (st != CAIRO_STATUS_SUCCESS) throw Error("trajectory plot", "", std::string("cannot write SVG: ") + cairo_status_to_string(st));
  return renumber_surface_ids(out);
}

namespace {

// One frame: agent i at (x[i], y[i]) heading theta[i] with status st[i];
// `clock` (s) written in the corner when >= 0. The view fits every present
// agent's whole path (`fit_x`, `fit_y`: every sample), goal and obstacle.
std::vector<std::uint8_t> draw_frame(const Scene& scene, std::span<const float> x, std::span<const float> y,
                                     std::span<const float> theta, std::span<const AgentStatus> st,
                                     std::span<const float> fit_x, std::span<const float> fit_y, double clock,
                                     int width, int height) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw Error("", "render", "frame size " + std::to_string(width) + " x " + std::to_string(height) +
                                  " outside 16..8192 pixels per side");
  const std::size_t n = scene.num_agents();
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  auto grow = [&](double px, double py, double r) {
    x0 = std::min(x0, px - r); x1 = std::max(x1, px + r);
    y0 = std::min(y0, py - r); y1 = std::max(y1, py + r);
  };
  for (std::size_t k = 0; k < fit_x.size(); ++k) {
    const AgentId i = static_cast<AgentId>(k % n);
    if (scene.present(i)) grow(fit_x[k], fit_y[k], scene.radius(i));
  }
  for (AgentId i = 0; i < n; ++i)
    if (scene.present(i)) grow(scene.goal(i).x, scene.goal(i).y, scene.radius(i));
  for (const auto& o : scene.obstacles())
    for (const auto& v : o) grow(v.x, v.y, 0.0);
  if (!(x1 >= x0)) { x0 = y0 = -1; x1 = y1 = 1; }
  const double margin = 0.04 * std::max({x1 - x0, y1 - y0, 1.0});
  x0 -= margin; x1 += margin; y0 -= margin; y1 += margin;
  const double scale = std::min(width / (x1 - x0), height / (y1 - y0));
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
  auto X = [&](double v) { return (v - cx) * scale + width / 2.0; };
  auto Y = [&](double v) { return height / 2.0 - (v - cy) * scale; };

  cairo_surface_t* surf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  cairo_t* cr = cairo_create(surf);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_source_rgb(cr, 0.20, 0.40, 0.85);  // obstacles: blue, as in the trajectory plots
  for (const auto& o : scene.obstacles()) {
    cairo_move_to(cr, X(o[0].x), Y(o[0].y));
    for (std::size_t k = 1; k < o.size(); ++k) cairo_line_to(cr, X(o[k].x), Y(o[k].y));
    cairo_close_path(cr);
    cairo_fill(cr);
  }
  cairo_set_line_width(cr, 1.0);
  for (AgentId i = 0; i < n; ++i) {  // goals: grey crosses
    if (!scene.present(i)) continue;
    const double gx = X(scene.goal(i).x), gy = Y(scene.goal(i).y);
    const double r = std::max(2.0, 0.6 * scene.radius(i) * scale);
    cairo_set_source_rgb(cr, 0.55, 0.55, 0.55);
    cairo_move_to(cr, gx - r, gy - r); cairo_line_to(cr, gx + r, gy + r);
    cairo_move_to(cr, gx - r, gy + r); cairo_line_to(cr, gx + r, gy - r);
    cairo_stroke(cr);
  }
  for (AgentId i = 0; i < n; ++i) {  // robots: discs by status, heading in black
    if (st[i] == AgentStatus::Removed) continue;
    switch (st[i]) {
      case AgentStatus::Active: cairo_set_source_rgb(cr, 0.95, 0.55, 0.05); break;
      case AgentStatus::Arrived: cairo_set_source_rgb(cr, 0.15, 0.65, 0.25); break;
      case AgentStatus::Collided: cairo_set_source_rgb(cr, 0.85, 0.05, 0.05); break;
      default: cairo_set_source_rgb(cr, 0.5, 0.5, 0.5); break;
    }
    const double px = X(x[i]), py = Y(y[i]);
    const double r = std::max(1.5, scene.radius(i) * scale);
    cairo_arc(cr, px, py, r, 0, 2 * M_PI);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, px, py);
    cairo_line_to(cr, px + r * std::cos(theta[i]), py - r * std::sin(theta[i]));
    cairo_stroke(cr);
  }
  if (clock >= 0.0) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "t = %.1f s", clock);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, std::max(10.0, height / 30.0));
    cairo_move_to(cr, 8, 8 + std::max(10.0, height / 30.0));
    cairo_show_text(cr, buf);
  }
  cairo_destroy(cr);
  cairo_surface_flush(surf);
  const unsigned char* data = cairo_image_surface_get_data(surf);
  const int stride = cairo_image_surface_get_stride(surf);
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(width) * height * 3);
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c) {
      // RGB24: one native-endian 32-bit word per pixel, 0x00RRGGBB.
      std::uint32_t px;
      std::memcpy(&px, data + static_cast<std::size_t>(r) * stride + 4 * static_cast<std::size_t>(c), 4);
      std::uint8_t* out = &rgb[(static_cast<std::size_t>(r) * width + c) * 3];
      out[0] = static_cast<std::uint8_t>(px >> 16);
      out[1] = static_cast<std::uint8_t>(px >> 8);
      out[2] = static_cast<std::uint8_t>(px);
    }
  cairo_surface_destroy(surf);
  return rgb;
}

}  // namespace

std::vector<std::uint8_t> render_frame(const Scene& scene, int width, int height) {
  const std::size_t n = scene.num_agents();
  std::vector<float> x(n), y(n), th(n);
  for (AgentId i = 0; i < n; ++i) {
    x[i] = static_cast<float>(scene.px()[i]);
    y[i] = static_cast<float>(scene.py()[i]);
    th[i] = static_cast<float>(scene.theta()[i]);
  }
  return draw_frame(scene, x, y, th, scene.status(), x, y, -1.0, width, height);
}

std::vector<std::uint8_t> render_frame(const Scene& scene, const Trajectory& tr, std::size_t sample, int width,
                                       int height) {
  const std::size_t n = tr.agents;
  if (n != scene.num_agents()) throw Error("", "render", "the trajectory is not this scene's");
  if (sample >= tr.samples())
    throw Error("", "render", "sample " + std::to_string(sample) + " of " + std::to_string(tr.samples()));
  const std::size_t o = sample * n;
  auto part = [&](const auto& v) { return std::span(v.data() + o, n); };
  return draw_frame(scene, part(tr.x), part(tr.y), part(tr.theta), part(tr.status), tr.x, tr.y, tr.t[sample],
                    width, height);
}

}  // namespace mnav
