#include "mnav/baselines/baselines.hpp"
#include "mnav/baselines/orca.hpp"
#include "mnav/baselines/straight.hpp"

namespace mnav::baselines {

void register_baselines(Registries& r) {
  r.policies.add({"straight", "turn toward the goal and drive; no avoidance", StraightPolicy::params(),
                  [](const Params& p) -> std::unique_ptr<Policy> { return std::make_unique<StraightPolicy>(p); }});
  r.policies.add({"orca",
                  "ORCA (van den Berg et al. 2011): reciprocal velocity obstacles, 2-D/3-D linear program; "
                  "differential agents track the velocity with a heading controller",
                  OrcaPolicy::params(),
                  [](const Params& p) -> std::unique_ptr<Policy> { return std::make_unique<OrcaPolicy>(p); }});
  r.policies.add({"nh-orca",
                  "NH-ORCA (Alonso-Mora et al. 2013): ORCA over holonomic velocities trackable by a "
                  "differential robot with error <= tracking_error",
                  NhOrcaPolicy::params(),
                  [](const Params& p) -> std::unique_ptr<Policy> { return std::make_unique<NhOrcaPolicy>(p); }});
}

}  // namespace mnav::baselines
