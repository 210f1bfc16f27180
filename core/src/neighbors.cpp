// The agents' k-d tree (neighbors.hpp).
#include "mnav/core/neighbors.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "mnav/core/error.hpp"
#include "mnav/core/parallel.hpp"
#include "mnav/core/scene.hpp"

namespace mnav {

namespace {

constexpr std::uint32_t kLeaf = 16;  // points per leaf
constexpr unsigned kRebuild = 8;     // update() builds afresh every kRebuild-th call

// The nodes of a subtree over `size` points: its shape depends on the count
// alone (a median split, leaves of at most kLeaf points).
std::uint32_t subtree_nodes(std::uint32_t size) {
  return size <= kLeaf ? 1 : 1 + subtree_nodes(size / 2) + subtree_nodes(size - size / 2);
}

// Below this many points the tree is built and refitted on one thread.
constexpr std::size_t kParallelPoints = 1000;

// Versions for NearestCache, unique across every index of the process: a
// cache kept past one index (freed, another built at the same address)
// never takes the new tree for the old one.
std::uint64_t next_version() {
  static std::atomic<std::uint64_t> counter{0};
  return counter.fetch_add(1, std::memory_order_relaxed) + 1;
}

}  // namespace

void NeighborIndex::build(const Scene& scene) { build(scene.px(), scene.py(), scene.status()); }

void NeighborIndex::build(std::span<const double> x, std::span<const double> y, std::span<const AgentStatus> status,
                          ThreadPool* pool) {
  pts_.clear();
  for (std::uint32_t i = 0; i < x.size(); ++i)
    if (status.empty() || status[i] != AgentStatus::Removed) pts_.push_back({x[i], y[i], i});
  const auto n = static_cast<std::uint32_t>(pts_.size());
  input_size_ = x.size();
  age_ = 0;
  version_ = next_version();
  nodes_.assign(n > 0 ? subtree_nodes(n) : 0, Node{});
  leaves_.clear();
  if (n == 0) {
    parent_.clear();
    leaf_of_.clear();
    return;
  }
  if (pool && pool->size() > 1 && n >= kParallelPoints) {
    // The top levels here, then their subtrees on the pool's threads: each
    // node is split as build_node splits it, into the slots it would fill,
    // so the tree is the same as on one thread.
    struct Task {
      std::uint32_t begin, end, slot;
    };
    std::vector<Task> tasks{{0, n, 0}};
    for (std::size_t width = 1; width < pool->size(); width *= 2) {
      std::vector<Task> next;
      for (const Task& t : tasks) {
        if (t.end - t.begin <= kLeaf) {
          next.push_back(t);
          continue;
        }
        split_node(t.begin, t.end, t.slot);
        const Node& nd = nodes_[t.slot];
        const std::uint32_t mid = t.begin + (t.end - t.begin) / 2;
        next.push_back({t.begin, mid, nd.left});
        next.push_back({mid, t.end, nd.right});
      }
      tasks.swap(next);
    }
    pool->parallel_for(tasks.size(), [&](std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k) build_node(tasks[k].begin, tasks[k].end, tasks[k].slot);
    });
  } else {
    build_node(0, n, 0);
  }
  // Each node's parent, and each indexed point's leaf (a leaf is never the
  // root when there is more than one, so 0 means none: a removed point, or
  // a tree of one leaf, where the root's search is the same thing).
  parent_.assign(nodes_.size(), 0);
  leaf_of_.assign(input_size_, 0);
  for (std::uint32_t k = 0; k < nodes_.size(); ++k) {
    const Node& nd = nodes_[k];
    if (nd.left == 0) {
      leaves_.push_back(k);
      for (std::uint32_t j = nd.begin; j < nd.end; ++j) leaf_of_[pts_[j].id] = k;
    } else {
      parent_[nd.left] = parent_[nd.right] = k;
    }
  }
}

void NeighborIndex::update(std::span<const double> x, std::span<const double> y, std::span<const AgentStatus> status,
                           ThreadPool* pool) {
  std::size_t live = 0;
  for (const AgentStatus st : status) live += st != AgentStatus::Removed;
  if (x.size() != input_size_ || live != pts_.size() || ++age_ >= kRebuild || nodes_.empty()) {
    build(x, y, status, pool);
    return;
  }
  version_ = next_version();
  // The leaves: their points' new positions and boxes (each leaf owns its
  // points, so in any order), then the inner nodes bottom-up (children come
  // after their parent, so one backward pass).
  const auto refit_leaves = [&](std::size_t b, std::size_t e) {
    for (std::size_t l = b; l < e; ++l) {
      Node& nd = nodes_[leaves_[l]];
      nd.x0 = nd.y0 = std::numeric_limits<double>::infinity();
      nd.x1 = nd.y1 = -std::numeric_limits<double>::infinity();
      for (std::uint32_t j = nd.begin; j < nd.end; ++j) {
        Point& q = pts_[j];
        q.x = x[q.id];
        q.y = y[q.id];
        nd.x0 = std::min(nd.x0, q.x);
        nd.x1 = std::max(nd.x1, q.x);
        nd.y0 = std::min(nd.y0, q.y);
        nd.y1 = std::max(nd.y1, q.y);
      }
    }
  };
  if (pool && pool->size() > 1 && pts_.size() >= kParallelPoints) pool->parallel_for(leaves_.size(), refit_leaves);
  else refit_leaves(0, leaves_.size());
  for (std::size_t k = nodes_.size(); k-- > 0;) {
    Node& nd = nodes_[k];
    if (nd.left == 0) continue;
    const Node& l = nodes_[nd.left];
    const Node& r = nodes_[nd.right];
    nd.x0 = std::min(l.x0, r.x0);
    nd.x1 = std::max(l.x1, r.x1);
    nd.y0 = std::min(l.y0, r.y0);
    nd.y1 = std::max(l.y1, r.y1);
  }
}

void NeighborIndex::split_node(std::uint32_t begin, std::uint32_t end, std::uint32_t slot) {
  Node nd{};
  nd.x0 = nd.y0 = std::numeric_limits<double>::infinity();
  nd.x1 = nd.y1 = -std::numeric_limits<double>::infinity();
  for (std::uint32_t k = begin; k < end; ++k) {
    nd.x0 = std::min(nd.x0, pts_[k].x);
    nd.x1 = std::max(nd.x1, pts_[k].x);
    nd.y0 = std::min(nd.y0, pts_[k].y);
    nd.y1 = std::max(nd.y1, pts_[k].y);
  }
  nd.begin = begin;
  nd.end = end;
  nd.left = nd.right = 0;
  if (end - begin > kLeaf) {
    // Median split on the wider side; (coordinate, id) is a total order, so
    // the tree is a function of the positions alone.
    const std::uint32_t mid = begin + (end - begin) / 2;
    const auto first = pts_.begin() + begin, nth = pts_.begin() + mid, last = pts_.begin() + end;
    if (nd.x1 - nd.x0 >= nd.y1 - nd.y0)
      std::nth_element(first, nth, last,
                       [](const Point& a, const Point& b) { return a.x < b.x || (a.x == b.x && a.id < b.id); });
    else
      std::nth_element(first, nth, last,
                       [](const Point& a, const Point& b) { return a.y < b.y || (a.y == b.y && a.id < b.id); });
    // Pre-order: the left subtree right after this node, then the right one.
    nd.left = slot + 1;
    nd.right = slot + 1 + subtree_nodes(mid - begin);
  }
  nodes_[slot] = nd;
}

void NeighborIndex::build_node(std::uint32_t begin, std::uint32_t end, std::uint32_t slot) {
  split_node(begin, end, slot);
  const Node nd = nodes_[slot];
  if (nd.left == 0) return;
  const std::uint32_t mid = begin + (end - begin) / 2;
  build_node(begin, mid, nd.left);
  build_node(mid, end, nd.right);
}

void NeighborIndex::nearest(Vec2 p, double range2, std::size_t k, std::uint32_t self, std::vector<Hit>& out) const {
  nearest_impl(p, range2, k, self, out, nullptr);
}

void NeighborIndex::nearest(Vec2 p, double range2, std::size_t k, std::uint32_t self, std::vector<Hit>& out,
                            NearestCache& cache) const {
  nearest_impl(p, range2, k, self, out, &cache);
}

void NeighborIndex::nearest_impl(Vec2 p, double range2, std::size_t k, std::uint32_t self, std::vector<Hit>& out,
                                 NearestCache* cache) const {
  out.clear();
  if (nodes_.empty() || k == 0) return;
  // The k smallest (squared distance, id) below range2, kept sorted in
  // best[0, m). While fewer than k are found the bound is range2 (strict);
  // once k are, it is the k-th hit itself, so a later point at the same
  // distance but a smaller id still gets in and the answer does not depend
  // on the traversal order.
  out.resize(k);
  Hit* best = out.data();
  std::size_t m = 0;
  const Point* pts = pts_.data();
  auto box_d2 = [&](const Node& b) {
    const double dx = p.x < b.x0 ? b.x0 - p.x : (p.x > b.x1 ? p.x - b.x1 : 0.0);
    const double dy = p.y < b.y0 ? b.y0 - p.y : (p.y > b.y1 ? p.y - b.y1 : 0.0);
    return dx * dx + dy * dy;
  };
  // A box can hold a hit when its distance is below the bound (or equals
  // the k-th distance: a smaller id may tie).
  auto open = [&](double d2) { return m == k ? d2 <= best[k - 1].first : d2 < range2; };

  // Depth-first, nearer child first, with an explicit stack of (box
  // distance, node); the tree's depth is log2(n / kLeaf) + 1. (Plain
  // arrays: an array of pairs would be zeroed on every query.)
  double stack_d2[64];
  std::uint32_t stack_node[64];
  std::size_t top = 0;
  auto push = [&](double d2, std::uint32_t node) {
    stack_d2[top] = d2;
    stack_node[top++] = node;
  };
  auto leaf = [&](const Node& nd) {
    // First the leaf's distances and, without branching, which of them
    // pass the bound as it stands; then those few, exactly, in order.
    double cand_d2[kLeaf];
    std::uint32_t cand_id[kLeaf];
    std::uint32_t c = 0;
    const bool full = m == k;
    const double limit = full ? best[k - 1].first : range2;
    for (std::uint32_t j = nd.begin; j < nd.end; ++j) {
      const double dx = pts[j].x - p.x, dy = pts[j].y - p.y;
      const double d2 = dx * dx + dy * dy;
      cand_d2[c] = d2;
      cand_id[c] = pts[j].id;
      c += static_cast<std::uint32_t>(d2 < limit) | static_cast<std::uint32_t>(full & (d2 == limit));
    }
    for (std::uint32_t q = 0; q < c; ++q) {
      const double d2 = cand_d2[q];
      const std::uint32_t id = cand_id[q];
      if (id == self) continue;
      if (m == k) {
        const Hit& last = best[k - 1];
        if (!(d2 < last.first || (d2 == last.first && id < last.second))) continue;
      } else {
        ++m;
      }
      // Insertion into the sorted hits (the k-th, if any, falls off).
      std::size_t at = m - 1;
      while (at > 0 && (d2 < best[at - 1].first || (d2 == best[at - 1].first && id < best[at - 1].second))) {
        best[at] = best[at - 1];
        --at;
      }
      best[at] = {d2, id};
    }
  };
  // Depth-first below `root`, nearer child first.
  auto search = [&](std::uint32_t root, double d_root) {
    push(d_root, root);
    while (top > 0) {
      --top;
      const double d_node = stack_d2[top];
      const std::uint32_t node = stack_node[top];
      if (!open(d_node)) continue;
      const Node& nd = nodes_[node];
      if (nd.left == 0) {
        leaf(nd);
        continue;
      }
      const double dl = box_d2(nodes_[nd.left]);
      const double dr = box_d2(nodes_[nd.right]);
      // The farther child is pushed first, so the nearer one is searched
      // first and the bound shrinks early.
      if (dl <= dr) {
        if (open(dr)) push(dr, nd.right);
        if (open(dl)) push(dl, nd.left);
      } else {
        if (open(dl)) push(dl, nd.left);
        if (open(dr)) push(dr, nd.right);
      }
    }
  };
  if (self < leaf_of_.size() && leaf_of_[self] != 0) {
    // An indexed point is left out (ORCA's agents ask so, at their own
    // position): its leaf first, then, going up, each ancestor's other
    // subtree. Every subtree off that path is the sibling of one node on
    // it, so nothing is missed whatever `p` is; at the point's own position
    // the ancestors hold `p`, and their boxes are not worth testing.
    std::uint32_t node = leaf_of_[self];
    const Node& own = nodes_[node];
    leaf(own);
    // With a cache, and p inside its leaf's box: only the subtrees off the
    // path that come within reach of that box can hold a point nearer than
    // sqrt(range2) <= sqrt(reach2). (Rounding keeps this exact: a point's
    // coordinate differences from p are at least the boxes' gaps, computed
    // the same way, and squaring and adding round monotonically.)
    if (cache && box_d2(own) == 0.0 && range2 <= cache->reach2) {
      if (cache->index != this || cache->version != version_ || cache->leaf != node ||
          cache->near_reach2 != cache->reach2) {
        cache->index = this;
        cache->version = version_;
        cache->leaf = node;
        cache->near_reach2 = cache->reach2;
        cache->near.clear();
        for (std::uint32_t n = node; n != 0;) {
          const std::uint32_t up = parent_[n];
          const Node& u = nodes_[up];
          const std::uint32_t other = u.left == n ? u.right : u.left;
          const Node& b = nodes_[other];
          const double dx = own.x1 < b.x0 ? b.x0 - own.x1 : (b.x1 < own.x0 ? own.x0 - b.x1 : 0.0);
          const double dy = own.y1 < b.y0 ? b.y0 - own.y1 : (b.y1 < own.y0 ? own.y0 - b.y1 : 0.0);
          if (dx * dx + dy * dy < cache->reach2) cache->near.push_back(other);
          n = up;
        }
      }
      for (const std::uint32_t other : cache->near) {
        const double d = box_d2(nodes_[other]);
        if (open(d)) search(other, d);
      }
      out.resize(m);
      return;
    }
    while (node != 0) {
      const std::uint32_t up = parent_[node];
      const Node& u = nodes_[up];
      const std::uint32_t other = u.left == node ? u.right : u.left;
      const double d = box_d2(nodes_[other]);
      if (open(d)) search(other, d);
      node = up;
    }
  } else {
    search(0, 0.0);
  }
  out.resize(m);
}

void NeighborIndex::within(Vec2 p, double radius2, std::uint32_t self, std::vector<Hit>& out) const {
  out.clear();
  if (nodes_.empty() || !(radius2 >= 0.0)) return;
  auto box_d2 = [&](const Node& b) {
    const double dx = p.x < b.x0 ? b.x0 - p.x : (p.x > b.x1 ? p.x - b.x1 : 0.0);
    const double dy = p.y < b.y0 ? b.y0 - p.y : (p.y > b.y1 ? p.y - b.y1 : 0.0);
    return dx * dx + dy * dy;
  };
  std::uint32_t stack[64];
  std::size_t top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& nd = nodes_[stack[--top]];
    if (box_d2(nd) > radius2) continue;
    if (nd.left == 0) {
      for (std::uint32_t j = nd.begin; j < nd.end; ++j) {
        const double dx = pts_[j].x - p.x, dy = pts_[j].y - p.y, d2 = dx * dx + dy * dy;
        if (d2 <= radius2 && pts_[j].id != self) out.emplace_back(d2, pts_[j].id);
      }
      continue;
    }
    stack[top++] = nd.right;
    stack[top++] = nd.left;
  }
  std::sort(out.begin(), out.end());
}

void NeighborIndex::close_pairs(double distance2, std::size_t leaf_begin, std::size_t leaf_end,
                                std::vector<std::pair<std::uint32_t, std::uint32_t>>& out) const {
  if (!(distance2 >= 0.0)) return;
  leaf_end = std::min(leaf_end, leaves_.size());
  const Point* pts = pts_.data();
  auto box_box_d2 = [](const Node& a, const Node& b) {
    const double dx = a.x1 < b.x0 ? b.x0 - a.x1 : (b.x1 < a.x0 ? a.x0 - b.x1 : 0.0);
    const double dy = a.y1 < b.y0 ? b.y0 - a.y1 : (b.y1 < a.y0 ? a.y0 - b.y1 : 0.0);
    return dx * dx + dy * dy;
  };
  auto point_box_d2 = [](const Point& p, const Node& b) {
    const double dx = p.x < b.x0 ? b.x0 - p.x : (p.x > b.x1 ? p.x - b.x1 : 0.0);
    const double dy = p.y < b.y0 ? b.y0 - p.y : (p.y > b.y1 ? p.y - b.y1 : 0.0);
    return dx * dx + dy * dy;
  };
  auto add = [&](std::uint32_t a, std::uint32_t b) { out.emplace_back(std::min(a, b), std::max(a, b)); };
  std::uint32_t stack[64], stack_end[64];
  for (std::size_t li = leaf_begin; li < leaf_end; ++li) {
    const std::uint32_t me = leaves_[li];
    const Node& L = nodes_[me];
    // Pairs inside the leaf.
    for (std::uint32_t a = L.begin; a < L.end; ++a)
      for (std::uint32_t b = a + 1; b < L.end; ++b) {
        const double dx = pts[b].x - pts[a].x, dy = pts[b].y - pts[a].y;
        if (dx * dx + dy * dy <= distance2) add(pts[a].id, pts[b].id);
      }
    // Pairs with the leaves after it in pre-order (a pair of leaves is
    // searched from the first of the two): the nodes near this leaf's box.
    // In pre-order a node's subtree is [node, end), its left child's
    // [node + 1, right), its right child's [right, end); a subtree whose
    // nodes all come up to this leaf holds no later one.
    std::size_t top = 0;
    stack[top] = 0;
    stack_end[top++] = static_cast<std::uint32_t>(nodes_.size());
    while (top > 0) {
      --top;
      const std::uint32_t k = stack[top], end = stack_end[top];
      if (end - 1 <= me) continue;
      const Node& nd = nodes_[k];
      if (box_box_d2(L, nd) > distance2) continue;
      if (nd.left != 0) {
        stack[top] = nd.right;
        stack_end[top++] = end;
        stack[top] = nd.left;
        stack_end[top++] = nd.right;
        continue;
      }
      for (std::uint32_t a = L.begin; a < L.end; ++a) {
        if (point_box_d2(pts[a], nd) > distance2) continue;
        for (std::uint32_t b = nd.begin; b < nd.end; ++b) {
          const double dx = pts[b].x - pts[a].x, dy = pts[b].y - pts[a].y;
          if (dx * dx + dy * dy <= distance2) add(pts[a].id, pts[b].id);
        }
      }
    }
  }
}

namespace {

void check_query_point(Vec2 p, const char* what) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) throw Error("", what, "needs a finite point");
}

std::vector<AgentId> ids_of(const std::vector<NeighborIndex::Hit>& hits) {
  std::vector<AgentId> out;
  out.reserve(hits.size());
  for (const auto& h : hits) out.push_back(h.second);
  return out;
}

}  // namespace

std::vector<AgentId> NeighborIndex::agents_within(Vec2 p, double radius, std::optional<AgentId> exclude) const {
  check_query_point(p, "agents_within");
  if (!(radius >= 0.0)) throw Error("", "agents_within", "needs a finite point and a radius >= 0");
  std::vector<Hit> hits;
  within(p, radius * radius, exclude ? *exclude : kNone, hits);
  return ids_of(hits);
}

std::vector<AgentId> NeighborIndex::nearest_agents(Vec2 p, std::size_t k, std::optional<AgentId> exclude) const {
  check_query_point(p, "nearest_agents");
  std::vector<Hit> hits;
  nearest(p, std::numeric_limits<double>::infinity(), std::min(k, pts_.size()), exclude ? *exclude : kNone, hits);
  return ids_of(hits);
}

const NeighborIndex& SceneNeighbors::get(const Scene& scene, ThreadPool* pool) {
  if (revision_.load(std::memory_order_acquire) == scene.revision()) return index_;
  std::lock_guard<std::mutex> lock(mutex_);
  if (revision_.load(std::memory_order_relaxed) != scene.revision()) {
    index_.update(scene.px(), scene.py(), scene.status(), pool);
    revision_.store(scene.revision(), std::memory_order_release);
  }
  return index_;
}

}  // namespace mnav
