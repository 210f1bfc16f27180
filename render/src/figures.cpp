// The figures of `mnav observe` (observe.png) and `mnav saliency`
// (saliency.png), drawn with cairo.
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "mnav/core/error.hpp"
#include "mnav/render/render.hpp"

namespace mnav {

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
std::string observe_figure_png(const ObserveFigure& f) {
  const std::vector<int>& map = f.codes;
  const std::uint32_t n = f.cells;
  const std::vector<double>& ranges = f.beam_range;
  const int panel = 512, margin = 24, top = 40;
  const int width = 2 * panel + 3 * margin, height = panel + top + margin;
  Figure fig(width, height, margin, f.title);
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
  const double scale = (panel / 2.0 - 8) / f.range;
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_rectangle(cr, 2 * margin + panel, top, panel, panel);
  cairo_fill(cr);
  cairo_set_line_width(cr, 0.5);
  for (std::uint32_t k = 0; k < ranges.size(); ++k) {
    const double a = f.beam_angle[k], r = ranges[k];
    const bool hit = r < f.range;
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

// A saliency panel's black border and its caption below it.
void panel_frame(cairo_t* cr, double x, double y, double size, const char* caption) {
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, x + 0.5, y + 0.5, size - 1, size - 1);
  cairo_stroke(cr);
  cairo_set_font_size(cr, 12);
  cairo_move_to(cr, x, y + size + 16);
  cairo_show_text(cr, caption);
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
  char text[160];
  std::snprintf(text, sizeof text, "%s (max %.3g)%s", label, top, f.local ? ", heading to the right" : ", north up");
  panel_frame(cr, x0, y0, size, text);
}

}  // namespace

std::string observe_png(const ObserveFigure& fig) {
  if (fig.codes.size() != std::size_t{fig.cells} * fig.cells || fig.beam_angle.size() != fig.beam_range.size())
    throw Error("", "observe.png", "the map or the scan has the wrong size");
  return observe_figure_png(fig);
}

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
  char text[160];
  std::snprintf(text, sizeof text, "laser (newest frame): action saliency, all frames (max %.3g)", best);
  panel_frame(cr, x, top, panel, text);

  return fig.png("saliency.png");
}

}  // namespace mnav
