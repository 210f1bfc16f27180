// Test fixture: policies that misbehave at run time. `fault-int` throws an
// int from act(), `fault-newline` a std::runtime_error whose message spans
// lines, `fault-nan` gives agent 0 a NaN command (the others drive on),
// `fault-create` throws from its factory, `fault-reset` from reset(),
// `fault-hang` never returns from act() at step 3, `fault-oom` throws
// std::bad_alloc from act() at step 2.
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <new>
#include <stdexcept>
#include <thread>

#include <mnav/plugin/plugin.hpp>

namespace {

enum class Fault { Int, Newline, NaN, Reset, Hang, Oom };

class Faulty final : public mnav::Policy {
 public:
  explicit Faulty(Fault f) : f_(f) {}
  void reset(const mnav::Scene&, std::span<const mnav::AgentId>, std::uint64_t) override {
    if (f_ == Fault::Reset) throw std::runtime_error("deliberate reset failure");
  }
  void act(const mnav::StepContext& ctx, std::span<const mnav::AgentId> agents,
           std::span<mnav::Action> out) override {
    if (f_ == Fault::Int && ctx.scene.steps() == 3) throw 42;
    if (f_ == Fault::Oom && ctx.scene.steps() == 1) throw std::bad_alloc();
    while (f_ == Fault::Hang && ctx.scene.steps() == 2) std::this_thread::sleep_for(std::chrono::seconds(1));
    if (f_ == Fault::Newline) throw std::runtime_error("first line\nsecond line\u2028third");
    for (std::size_t k = 0; k < agents.size(); ++k)
      out[k] = mnav::Action::unicycle(agents[k] == 0 ? std::numeric_limits<double>::quiet_NaN() : 0.5, 0.0);
  }

 private:
  Fault f_;
};

template <Fault F>
std::unique_ptr<mnav::Policy> make(const mnav::Params&) {
  return std::make_unique<Faulty>(F);
}

void register_faulty(mnav::Registries& r) {
  r.policies.add({"fault-int", "test fixture: act() throws an int", {}, make<Fault::Int>});
  r.policies.add({"fault-newline", "test fixture: act() throws a multi-line message", {}, make<Fault::Newline>});
  r.policies.add({"fault-nan", "test fixture: a NaN command for agent 0", {}, make<Fault::NaN>});
  r.policies.add({"fault-reset", "test fixture: reset() throws", {}, make<Fault::Reset>});
  r.policies.add({"fault-hang", "test fixture: act() never returns at step 3", {}, make<Fault::Hang>});
  r.policies.add({"fault-oom", "test fixture: act() throws std::bad_alloc at step 2", {}, make<Fault::Oom>});
  r.policies.add({"fault-create", "test fixture: its factory throws", {},
                  [](const mnav::Params&) -> std::unique_ptr<mnav::Policy> { throw std::logic_error("no way"); }});
}

}  // namespace

MNAV_PLUGIN(register_faulty)
