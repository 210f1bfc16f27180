// Private: the FCL side of Scene. Only collision_fcl.cpp includes FCL.
#pragma once

#include <memory>

#include "mnav/core/scene.hpp"

namespace mnav {

struct Scene::CollisionWorld {
  explicit CollisionWorld(const Scene& scene);
  ~CollisionWorld();
  /// Moves the agent spheres to the scene's current positions.
  void update(const Scene& scene);
  /// Fills sorted agent-agent and agent-obstacle contacts.
  void find(Scene::Contacts& out) const;

  struct Impl;
  std::unique_ptr<Impl> impl;
};

}  // namespace mnav
