// Private: the FCL side of Scene. Only collision_fcl.cpp includes FCL.
#pragma once

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "mnav/core/scene.hpp"

namespace mnav {

struct Scene::CollisionWorld {
  explicit CollisionWorld(const Scene& scene);
  ~CollisionWorld();
  /// Appends the pairs (i, k), sorted, of agent i in [begin, end) (present
  /// ones) touching obstacle k at the scene's current state. Calls on
  /// disjoint ranges may run at the same time.
  void obstacle_contacts(const Scene& scene, std::size_t begin, std::size_t end,
                         std::vector<std::pair<AgentId, std::uint32_t>>& out);

  struct Impl;
  std::unique_ptr<Impl> impl;
};

}  // namespace mnav
