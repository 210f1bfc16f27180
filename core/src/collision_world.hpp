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
  /// Fills sorted agent-agent and agent-obstacle contacts. With
  /// depth_tolerance > 0, an agent pair counts only when the discs overlap
  /// by more than it (Scene::filter_by_depth's test, on `scene`'s state),
  /// decided in the plane without FCL's narrowphase.
  void find(Scene::Contacts& out, const Scene& scene, double depth_tolerance) const;

  struct Impl;
  std::unique_ptr<Impl> impl;
};

}  // namespace mnav
