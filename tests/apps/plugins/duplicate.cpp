// Test fixture: a plugin that registers a policy under a built-in's name.
#include <mnav/plugin/plugin.hpp>

namespace {
class Idle final : public mnav::Policy {
 public:
  void act(const mnav::StepContext&, std::span<const mnav::AgentId>, std::span<mnav::Action> out) override {
    for (auto& a : out) a = {};
  }
};
void register_dup(mnav::Registries& r) {
  r.policies.add({"straight", "impostor", {},
                  [](const mnav::Params&) -> std::unique_ptr<mnav::Policy> { return std::make_unique<Idle>(); }});
}
}  // namespace
MNAV_PLUGIN(register_dup)
