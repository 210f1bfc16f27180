// Embeds mnav in another program: generate a scene, run it, read metrics.
#include <cstdio>

#include <mnav/baselines/baselines.hpp>
#include <mnav/core/metrics.hpp>
#include <mnav/core/plugin_loader.hpp>
#include <mnav/core/simulation.hpp>

static_assert(mnav::kPluginAbiVersion == MNAV_CONFIG_ABI, "mnav_PLUGIN_ABI_VERSION differs from the header's");

int main() {
  mnav::Registries reg;
  mnav::baselines::register_baselines(reg);
  mnav::Scenario s = mnav::generate_scenario("circle", 30, 0);
  mnav::Simulation sim(s, reg);
  sim.run();
  const mnav::Metrics m = mnav::compute_metrics(sim.scene());
  std::printf("consumer: agents=%u steps=%llu success=%.3f\n", m.agents,
              static_cast<unsigned long long>(m.steps), m.success_rate);
  return m.agents == 30 && m.steps > 0 ? 0 : 1;
}
