// Collision detection through FCL: agents are spheres of their radius at
// z = 0 in a dynamic AABB tree; each obstacle is one BVH of the triangles
// that cover its polygon exactly, lying in the plane z = 0. A sphere meets a
// coplanar triangle exactly where the disc meets it, so FCL's sphere-sphere
// and sphere-triangle narrowphase decide 2-D disc/polygon overlap.
#include <algorithm>
#include <cstdint>
#include <limits>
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

// User data tags: agents and obstacles share the callback.
constexpr std::uintptr_t kObstacleBit = std::uintptr_t{1} << (sizeof(std::uintptr_t) * 8 - 1);

void* tag(std::uintptr_t index, bool obstacle) {
  return reinterpret_cast<void*>(index | (obstacle ? kObstacleBit : 0));
}
std::uintptr_t untag(void* p) { return reinterpret_cast<std::uintptr_t>(p) & ~kObstacleBit; }
bool is_obstacle(void* p) { return (reinterpret_cast<std::uintptr_t>(p) & kObstacleBit) != 0; }

struct CallbackData {
  Scene::Contacts* out;
  const Scene* scene;
  double depth_tolerance;
  fcl::CollisionRequestd request{1, false};
};

bool on_pair(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata) {
  auto* data = static_cast<CallbackData*>(cdata);
  void* u1 = o1->getUserData();
  void* u2 = o2->getUserData();
  const bool ob1 = is_obstacle(u1), ob2 = is_obstacle(u2);
  if (ob1 && ob2) return false;
  if (!ob1 && !ob2) {
    auto a = static_cast<AgentId>(untag(u1)), b = static_cast<AgentId>(untag(u2));
    if (a > b) std::swap(a, b);
    if (data->depth_tolerance > 0.0) {
      // Deeper than the tolerance: the very test Scene::filter_by_depth
      // applies afterwards. It implies FCL's (centre distance <= sum of the
      // radii), so skipping the narrowphase changes no result.
      const Scene& s = *data->scene;
      const double r = s.radius(a) + s.radius(b) - data->depth_tolerance;
      const double dx = s.px()[a] - s.px()[b], dy = s.py()[a] - s.py()[b];
      if (r > 0.0 && dx * dx + dy * dy < r * r) data->out->agent_agent.emplace_back(a, b);
      return false;
    }
    fcl::CollisionResultd result;
    if (fcl::collide(o1, o2, data->request, result) == 0) return false;
    data->out->agent_agent.emplace_back(a, b);
  } else {
    fcl::CollisionResultd result;
    if (fcl::collide(o1, o2, data->request, result) == 0) return false;
    const auto agent = static_cast<AgentId>(untag(ob1 ? u2 : u1));
    const auto obst = static_cast<std::uint32_t>(untag(ob1 ? u1 : u2));
    data->out->agent_obstacle.emplace_back(agent, obst);
  }
  return false;  // keep going: we want every pair
}

}  // namespace

struct Scene::CollisionWorld::Impl {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> agents;     // (nagent)
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacles;  // (nobstacle)
  fcl::DynamicAABBTreeCollisionManagerd agent_tree;
  fcl::DynamicAABBTreeCollisionManagerd obstacle_tree;
  unsigned updates = 0;
};

namespace {

// FCL rebalances its tree at every update(): an incremental pass of ten
// reinsertions, or a top-down rebuild once the tree has grown too deep.
// Discs move little per step, so the tree is only refitted, and rebuilt
// top-down every kRebuild-th update (RVO2's circle: the check's share of
// the run 67 -> 56 ms). Which pairs the traversal meets does not depend on
// the tree's shape (a parent's box holds its children's), so no result
// changes.
constexpr unsigned kRebuild = 16;

}  // namespace

Scene::CollisionWorld::CollisionWorld(const Scene& scene) : impl(std::make_unique<Impl>()) {
  const std::size_t n = scene.num_agents();
  impl->agents.reserve(n);
  std::vector<fcl::CollisionObjectd*> objs;
  objs.reserve(n);
  // One sphere per distinct radius, shared by its agents' objects (a
  // geometry is immutable once built; the object carries the pose): at
  // 100 000 agents a sphere each was about 0.1 KB per agent.
  std::map<double, std::shared_ptr<fcl::Sphered>> spheres;
  for (std::size_t i = 0; i < n; ++i) {
    auto& sphere = spheres[scene.radius(static_cast<AgentId>(i))];
    if (!sphere) sphere = std::make_shared<fcl::Sphered>(scene.radius(static_cast<AgentId>(i)));
    auto obj = std::make_unique<fcl::CollisionObjectd>(sphere);
    obj->setTranslation(fcl::Vector3d(scene.px()[i], scene.py()[i], 0.0));
    obj->computeAABB();
    obj->setUserData(tag(i, false));
    objs.push_back(obj.get());
    impl->agents.push_back(std::move(obj));
  }
  impl->agent_tree.registerObjects(objs);
  impl->agent_tree.setup();
  impl->agent_tree.tree_incremental_balance_pass = 0;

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
    obj->setUserData(tag(k, true));
    obs.push_back(obj.get());
    impl->obstacles.push_back(std::move(obj));
  }
  impl->obstacle_tree.registerObjects(obs);
  impl->obstacle_tree.setup();
}

Scene::CollisionWorld::~CollisionWorld() = default;

void Scene::CollisionWorld::update(const Scene& scene) {
  const std::size_t n = scene.num_agents();
  for (std::size_t i = 0; i < n; ++i) {
    auto& obj = *impl->agents[i];
    const auto& t = obj.getTranslation();
    if (t.x() == scene.px()[i] && t.y() == scene.py()[i]) continue;
    obj.setTranslation(fcl::Vector3d(scene.px()[i], scene.py()[i], 0.0));
    obj.computeAABB();
  }
  // Refit the tree to the moved boxes (linear in the number of agents);
  // every kRebuild-th time rebuild it (a level of 0 makes FCL's setup()
  // take its top-down branch, a huge one its incremental one, which does
  // nothing with no passes).
  impl->agent_tree.max_tree_nonbalanced_level =
      ++impl->updates % kRebuild == 0 ? 0 : std::numeric_limits<int>::max();
  impl->agent_tree.update();
}

void Scene::CollisionWorld::find(Scene::Contacts& out, const Scene& scene, double depth_tolerance) const {
  CallbackData data{&out, &scene, depth_tolerance};
  impl->agent_tree.collide(&data, on_pair);
  if (!impl->obstacles.empty())
    impl->agent_tree.collide(&impl->obstacle_tree, &data, on_pair);
  std::sort(out.agent_agent.begin(), out.agent_agent.end());
  out.agent_agent.erase(std::unique(out.agent_agent.begin(), out.agent_agent.end()),
                        out.agent_agent.end());
  std::sort(out.agent_obstacle.begin(), out.agent_obstacle.end());
  out.agent_obstacle.erase(std::unique(out.agent_obstacle.begin(), out.agent_obstacle.end()),
                           out.agent_obstacle.end());
}

}  // namespace mnav
