// Collision detection against the obstacles through FCL: each obstacle is
// one BVH of the triangles that cover its polygon exactly, lying in the
// plane z = 0, in a dynamic AABB tree; an agent is a sphere of its radius at
// z = 0. A sphere meets a coplanar triangle exactly where the disc meets it,
// so FCL's sphere-triangle narrowphase decides 2-D disc/polygon overlap.
// Agent pairs are found in scene.cpp, through the neighbour index.
#include <algorithm>
#include <cstdint>
#include <map>
#include <vector>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include "collision_world.hpp"
#include "mnav/core/geometry.hpp"

namespace mnav {

namespace {

struct CallbackData {
  fcl::CollisionObjectd* agent;
  std::vector<std::uint32_t>* hit;  // obstacle indices
  fcl::CollisionRequestd request{1, false};
};

// The tree calls back with (its obstacle, the query's agent).
bool on_obstacle(fcl::CollisionObjectd* obstacle, fcl::CollisionObjectd* agent, void* cdata) {
  auto* data = static_cast<CallbackData*>(cdata);
  fcl::CollisionResultd result;
  if (fcl::collide(agent, obstacle, data->request, result) != 0)
    data->hit->push_back(static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(obstacle->getUserData())));
  return false;  // keep going: we want every pair
}

}  // namespace

struct Scene::CollisionWorld::Impl {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> agents;     // (nagent), only with obstacles
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacles;  // (nobstacle)
  fcl::DynamicAABBTreeCollisionManagerd obstacle_tree;
};

Scene::CollisionWorld::CollisionWorld(const Scene& scene) : impl(std::make_unique<Impl>()) {
  if (scene.obstacles().empty()) return;
  std::vector<fcl::CollisionObjectd*> obs;
  for (std::size_t k = 0; k < scene.obstacles().size(); ++k) {
    auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
    const auto tris = triangulate_polygon(scene.obstacles()[k]);
    model->beginModel(static_cast<int>(tris.size()), static_cast<int>(3 * tris.size()));
    for (const auto& t : tris)
      model->addTriangle(fcl::Vector3d(t[0].x, t[0].y, 0.0), fcl::Vector3d(t[1].x, t[1].y, 0.0),
                         fcl::Vector3d(t[2].x, t[2].y, 0.0));
    model->endModel();
    auto obj = std::make_unique<fcl::CollisionObjectd>(model);
    obj->computeAABB();
    obj->setUserData(reinterpret_cast<void*>(static_cast<std::uintptr_t>(k)));
    obs.push_back(obj.get());
    impl->obstacles.push_back(std::move(obj));
  }
  impl->obstacle_tree.registerObjects(obs);
  impl->obstacle_tree.setup();

  // One sphere per distinct radius, shared by its agents' objects (a
  // geometry is immutable once built; the object carries the pose).
  const std::size_t n = scene.num_agents();
  impl->agents.reserve(n);
  std::map<double, std::shared_ptr<fcl::Sphered>> spheres;
  for (std::size_t i = 0; i < n; ++i) {
    auto& sphere = spheres[scene.radius(static_cast<AgentId>(i))];
    if (!sphere) sphere = std::make_shared<fcl::Sphered>(scene.radius(static_cast<AgentId>(i)));
    auto obj = std::make_unique<fcl::CollisionObjectd>(sphere);
    obj->setTranslation(fcl::Vector3d(scene.px()[i], scene.py()[i], 0.0));
    obj->computeAABB();
    impl->agents.push_back(std::move(obj));
  }
}

Scene::CollisionWorld::~CollisionWorld() = default;

void Scene::CollisionWorld::obstacle_contacts(const Scene& scene, std::size_t begin, std::size_t end,
                                              std::vector<std::pair<AgentId, std::uint32_t>>& out) {
  if (impl->obstacles.empty()) return;
  std::vector<std::uint32_t> hit;
  for (std::size_t i = begin; i < end; ++i) {
    if (!scene.present(static_cast<AgentId>(i))) continue;
    auto& obj = *impl->agents[i];
    const auto& t = obj.getTranslation();
    if (t.x() != scene.px()[i] || t.y() != scene.py()[i]) {
      obj.setTranslation(fcl::Vector3d(scene.px()[i], scene.py()[i], 0.0));
      obj.computeAABB();
    }
    hit.clear();
    CallbackData data{&obj, &hit};
    impl->obstacle_tree.collide(&obj, &data, on_obstacle);
    std::sort(hit.begin(), hit.end());
    hit.erase(std::unique(hit.begin(), hit.end()), hit.end());
    for (const std::uint32_t k : hit) out.emplace_back(static_cast<AgentId>(i), k);
  }
}

}  // namespace mnav
