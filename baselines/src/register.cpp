#include "mnav/baselines/baselines.hpp"
#include "mnav/baselines/straight.hpp"

namespace mnav::baselines {

void register_baselines(Registries& r) {
  r.policies.add({"straight", "turn toward the goal and drive; no avoidance", StraightPolicy::params(),
                  [](const Params& p) -> std::unique_ptr<Policy> { return std::make_unique<StraightPolicy>(p); }});
}

}  // namespace mnav::baselines
