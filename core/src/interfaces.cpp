// Out-of-line anchors for the extension-point interfaces (their vtables and
// type information live in the core library, which plugins link).
#include "mnav/core/policy.hpp"

#include "mnav/core/scene.hpp"
#include "mnav/core/neighbors.hpp"

namespace mnav {

const NeighborIndex& StepContext::neighbors() const {
  return (neighbor_cache ? *neighbor_cache : scene.neighbor_cache()).get(scene);
}

Policy::~Policy() = default;
void Policy::reset(const Scene&, std::span<const AgentId>, std::uint64_t) {}
void Policy::on_change(const Scene&, std::span<const AgentId>, const SceneChange&) {}
std::vector<std::pair<std::string, std::string>> Policy::provenance() const { return {}; }

Sensor::~Sensor() = default;
ConcurrentSensor::~ConcurrentSensor() = default;
void Sensor::reset(const Scene&, std::span<const AgentId>) {}
void Sensor::forget(AgentId) {}

MapEncoder::~MapEncoder() = default;
ConcurrentMapEncoder::~ConcurrentMapEncoder() = default;
void MapEncoder::reset(const Scene&) {}

}  // namespace mnav
