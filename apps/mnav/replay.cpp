// The replay page: the template (replay_template.html, embedded at build
// time) with the run's data as one JSON object, arrays quantised and
// base64-encoded. docs/design.md, "The replay page".
#include "replay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "mnav/core/error.hpp"
#include "replay_template.hpp"

namespace mnav::app {

namespace {

void put_u16(std::string& b, std::uint16_t v) {
  b += static_cast<char>(v & 0xff);
  b += static_cast<char>(v >> 8);
}
void put_u32(std::string& b, std::uint32_t v) {
  for (int s = 0; s < 32; s += 8) b += static_cast<char>((v >> s) & 0xff);
}

std::string base64(const std::string& in) {
  static const char* const kAlpha = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t k = 0;
  for (; k + 2 < in.size(); k += 3) {
    const auto a = static_cast<unsigned char>(in[k]), b = static_cast<unsigned char>(in[k + 1]),
               c = static_cast<unsigned char>(in[k + 2]);
    out += kAlpha[a >> 2];
    out += kAlpha[((a & 3) << 4) | (b >> 4)];
    out += kAlpha[((b & 15) << 2) | (c >> 6)];
    out += kAlpha[c & 63];
  }
  if (k < in.size()) {
    const auto a = static_cast<unsigned char>(in[k]);
    const unsigned b = k + 1 < in.size() ? static_cast<unsigned char>(in[k + 1]) : 0u;
    out += kAlpha[a >> 2];
    out += kAlpha[((a & 3) << 4) | (b >> 4)];
    out += k + 1 < in.size() ? kAlpha[(b & 15) << 2] : '=';
    out += '=';
  }
  return out;
}

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

// A JSON string; '<' is escaped too, so that no text can close the
// <script> element the data sits in.
std::string str(const std::string& s) {
  std::string o = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') o += '\\', o += c;
    else if (u < 0x20 || c == '<' || c == '>' || c == '&') {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", u);
      o += b;
    } else o += c;
  }
  return o + "\"";
}

std::string html_escape(const std::string& s) {
  std::string o;
  for (const char c : s) {
    switch (c) {
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '&': o += "&amp;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::uint8_t status_code(AgentStatus s) {
  switch (s) {
    case AgentStatus::Active: return 0;
    case AgentStatus::Arrived: return 1;
    case AgentStatus::Collided: return 2;
    case AgentStatus::Stuck: return 3;
    default: return 4;  // removed: not drawn
  }
}

std::string metrics_json(const Metrics& m) {
  return "{\"agents\":" + std::to_string(m.agents) + ",\"steps\":" + std::to_string(m.steps) +
         ",\"success_rate\":" + num(m.success_rate) + ",\"collision_rate\":" + num(m.collision_rate) +
         ",\"stuck_rate\":" + num(m.stuck_rate) + ",\"extra_time\":" + num(m.extra_time) +
         ",\"average_speed\":" + num(m.average_speed) + ",\"makespan\":" + num(m.makespan) +
         ",\"sim_time\":" + num(m.sim_time) + "}";
}

std::string fill_template(const std::string& data) {
  const std::string tpl = kReplayTemplate;
  const std::string mark = "@MNAV_REPLAY_DATA@";
  const std::size_t at = tpl.find(mark);
  if (at == std::string::npos) throw Error("", "replay.html", "the page template has no data marker");
  return tpl.substr(0, at) + data + tpl.substr(at + mark.size());
}

}  // namespace

std::string replay_html(const Scene& scene, const Trajectory& tr, const Metrics& metrics, const std::string& scenario,
                        const std::string& policy, std::uint64_t seed, const RecordedObservations* obs) {
  const std::size_t n = tr.agents, S = tr.samples();
  if (S == 0 || n != scene.num_agents()) throw Error("", "replay.html", "the run was not recorded");

  // Bounds of everything drawn: recorded discs, goals, obstacles.
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  auto cover = [&](double x, double y, double r) {
    x0 = std::min(x0, x - r), y0 = std::min(y0, y - r), x1 = std::max(x1, x + r), y1 = std::max(y1, y + r);
  };
  for (std::size_t k = 0; k < S; ++k)
    for (std::size_t i = 0; i < n; ++i)
      if (tr.status[k * n + i] != AgentStatus::Removed) cover(tr.x[k * n + i], tr.y[k * n + i], scene.radius(i));
  for (std::size_t i = 0; i < n; ++i) cover(scene.goal(i).x, scene.goal(i).y, scene.radius(i));
  for (const auto& poly : scene.obstacles())
    for (const Vec2 v : poly) cover(v.x, v.y, 0.0);
  if (!(x0 <= x1)) x0 = y0 = -1.0, x1 = y1 = 1.0;

  // Positions as Int16 steps of `quantum` from the bounds' centre: the
  // largest offset maps to 32000 (a 20 m scene: 0.3 mm).
  const double ox = 0.5 * (x0 + x1), oy = 0.5 * (y0 + y1);
  const double half = std::max({x1 - ox, y1 - oy, 1e-3});
  const double quantum = half / 32000.0;
  std::string pos, theta, status, t;
  pos.reserve(S * n * 4);
  theta.reserve(S * n);
  status.reserve(S * n);
  for (std::size_t k = 0; k < S; ++k) {
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t s = k * n + i;
      auto q16 = [&](double v) {
        return static_cast<std::uint16_t>(static_cast<std::int16_t>(std::clamp(std::lround(v / quantum), -32767L, 32767L)));
      };
      put_u16(pos, q16(tr.x[s] - ox));
      put_u16(pos, q16(tr.y[s] - oy));
      // Heading in 1/256 turns.
      const double turns = static_cast<double>(tr.theta[s]) / (2.0 * 3.14159265358979323846);
      theta += static_cast<char>(static_cast<std::uint8_t>(std::lround(turns * 256.0) & 0xff));
      status += static_cast<char>(status_code(tr.status[s]));
    }
    char b[4];
    const float tf = static_cast<float>(tr.t[k]);
    std::memcpy(b, &tf, 4);
    t.append(b, 4);
  }

  std::string d = "{\"format\":\"mnav-replay-1\",\"name\":" + str(scenario) + ",\"policy\":" + str(policy) +
                  ",\"seed\":" + str(std::to_string(seed)) + ",\"dt\":" + num(scene.config().dt) +
                  ",\"agents\":" + std::to_string(n) + ",\"samples\":" + std::to_string(S) +
                  ",\"bounds\":[" + num(x0) + "," + num(y0) + "," + num(x1) + "," + num(y1) + "],\"origin\":[" +
                  num(ox) + "," + num(oy) + "],\"quantum\":" + num(quantum) + ",\"metrics\":" + metrics_json(metrics);
  d += ",\"radius\":[";
  // (Appending piecewise: GCC 12 warns falsely on "," + std::string.)
  for (std::size_t i = 0; i < n; ++i) {
    if (i) d += ',';
    d += num(scene.radius(i));
  }
  d += "],\"goals\":[";
  for (std::size_t i = 0; i < n; ++i) {
    if (i) d += ',';
    d += num(scene.goal(i).x);
    d += ',';
    d += num(scene.goal(i).y);
  }
  d += "],\"obstacles\":[";
  for (std::size_t o = 0; o < scene.obstacles().size(); ++o) {
    d += o ? ",[" : "[";
    const auto& poly = scene.obstacles()[o];
    for (std::size_t v = 0; v < poly.size(); ++v) {
      if (v) d += ',';
      d += num(poly[v].x);
      d += ',';
      d += num(poly[v].y);
    }
    d += "]";
  }
  d += "],\"t\":\"" + base64(t) + "\",\"pos\":\"" + base64(pos) + "\",\"theta\":\"" + base64(theta) +
       "\",\"status\":\"" + base64(status) + "\",\"observations\":";
  if (!obs) {
    d += "null";
  } else {
    if (obs->laser_start.size() != S * n || obs->map_start.size() != S * n)
      throw Error("", "replay.html", "observations do not match the run");
    auto u32s = [](const std::vector<std::uint32_t>& v) {
      std::string b;
      b.reserve(v.size() * 4);
      for (const std::uint32_t x : v) put_u32(b, x);
      return base64(b);
    };
    const std::string las(obs->laser.begin(), obs->laser.end());
    d += "{\"beams\":" + std::to_string(obs->beams) + ",\"fov\":" + num(obs->fov) + ",\"range\":" + num(obs->range) +
         ",\"laser\":\"" + base64(las) + "\",\"laser_start\":\"" + u32s(obs->laser_start) + "\",\"laser_len\":\"" +
         u32s(obs->laser_len) + "\",\"map\":";
    if (obs->map_cells == 0) {
      d += "null";
    } else {
      // Two bytes per entry while cell_index * 8 + code fits (up to 90 x 90 cells).
      const bool two = std::uint64_t{obs->map_cells} * obs->map_cells * 8 <= 65536;
      std::string ent;
      for (const std::uint32_t e : obs->map) two ? put_u16(ent, static_cast<std::uint16_t>(e)) : put_u32(ent, e);
      d += "{\"cells\":" + std::to_string(obs->map_cells) + ",\"extent\":" + num(obs->map_extent) +
           ",\"frame\":\"" + (obs->map_local ? "local" : "global") + "\",\"entry_bytes\":" + (two ? "2" : "4") +
           ",\"entries\":\"" + base64(ent) + "\",\"start\":\"" + u32s(obs->map_start) + "\",\"len\":\"" +
           u32s(obs->map_len) + "\"}";
    }
    d += "}";
  }
  d += "}";
  return fill_template(d);
}

std::string bench_index_html(const std::vector<BenchRunLink>& runs) {
  auto f = [](double v) {
    if (!std::isfinite(v)) return std::string("-");
    char b[32];
    std::snprintf(b, sizeof b, "%.3f", v);
    return std::string(b);
  };
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>mnav bench</title>\n<style>\n"
      "body { font: 13px sans-serif; margin: 16px; }\ntable { border-collapse: collapse; }\n"
      "td, th { border: 1px solid #ccc; padding: 2px 8px; text-align: right; }\n"
      "td:nth-child(-n+2), th:nth-child(-n+2) { text-align: left; }\n</style>\n</head>\n<body>\n"
      "<h1>mnav bench: " +
      std::to_string(runs.size()) +
      " runs</h1>\n<p>Each run's replay (replay.html) and metrics (metrics.json); summary.csv, episodes.csv and "
      "tables.md beside this page.</p>\n<table>\n<tr><th>policy</th><th>family</th><th>agents</th><th>seed</th>"
      "<th>success</th><th>collision</th><th>stuck</th><th>extra time (s)</th><th>avg speed (m/s)</th>"
      "<th>makespan (s)</th><th>replay</th><th>metrics</th></tr>\n";
  for (const auto& r : runs) {
    const std::string dir = html_escape(r.dir);
    h += "<tr><td>" + html_escape(r.policy) + "</td><td>" + html_escape(r.family) + "</td><td>" +
         std::to_string(r.agents) + "</td><td>" + std::to_string(r.seed) + "</td><td>" + f(r.metrics.success_rate) +
         "</td><td>" + f(r.metrics.collision_rate) + "</td><td>" + f(r.metrics.stuck_rate) + "</td><td>" +
         f(r.metrics.extra_time) + "</td><td>" + f(r.metrics.average_speed) + "</td><td>" + f(r.metrics.makespan) +
         "</td><td><a href=\"" + dir + "/replay.html\">replay</a></td><td><a href=\"" + dir +
         "/metrics.json\">metrics.json</a></td></tr>\n";
  }
  return h + "</table>\n</body>\n</html>\n";
}

}  // namespace mnav::app
