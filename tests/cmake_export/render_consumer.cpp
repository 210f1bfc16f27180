// Uses the render component: a run's trajectory figure as PNG and SVG, and
// one video frame, from a program linking mnav::render.
#include <cstdio>

#include <mnav/baselines/baselines.hpp>
#include <mnav/core/simulation.hpp>
#include <mnav/render/render.hpp>
#include <mnav/render/table.hpp>

int main() {
  mnav::Registries reg;
  mnav::baselines::register_baselines(reg);
  mnav::RunOptions opt;
  opt.record = true;
  mnav::Simulation sim(mnav::generate_scenario("circle", 8, 0), reg, opt);
  sim.run();
  const std::string png = mnav::trajectory_png(sim.scene(), sim.trajectory(), "consumer");
  const std::string svg = mnav::trajectory_svg(sim.scene(), sim.trajectory(), "consumer");
  const auto frame = mnav::render_frame(sim.scene(), 64, 48);
  // The table a program that opens the library on demand would get.
  const mnav::RenderTable* t = mnav_render_table();
  const bool ok = png.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0 && svg.find("<svg") != std::string::npos &&
                  frame.size() == 64u * 48u * 3u && t->version == mnav::kRenderTableVersion &&
                  t->trajectory_png(sim.scene(), sim.trajectory(), "consumer") == png;
  std::printf("render consumer: png %zu bytes, svg %zu bytes, frame %zu bytes: %s\n", png.size(), svg.size(),
              frame.size(), ok ? "OK" : "FAILED");
  return ok ? 0 : 1;
}
