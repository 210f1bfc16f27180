// Out-of-line anchors for the extension-point interfaces (their vtables and
// type information live in the core library, which plugins link).
#include "mnav/core/policy.hpp"

namespace mnav {

Policy::~Policy() = default;
void Policy::reset(const Scene&, std::span<const AgentId>, std::uint64_t) {}
void Policy::on_change(const Scene&, std::span<const AgentId>, const SceneChange&) {}

Sensor::~Sensor() = default;
void Sensor::reset(const Scene&, std::span<const AgentId>) {}
void Sensor::forget(AgentId) {}

MapEncoder::~MapEncoder() = default;
void MapEncoder::reset(const Scene&) {}

}  // namespace mnav
