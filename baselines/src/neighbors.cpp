#include "neighbors.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mnav::baselines::detail {

namespace {

constexpr std::uint32_t kLeaf = 8;  // points per leaf

// Keeps `out` sorted and at most k long; returns the new query radius^2
// (the k-th distance once full).
void insert_hit(std::vector<Hit>& out, Hit h, std::size_t k, double& range2) {
  auto it = std::upper_bound(out.begin(), out.end(), h);
  if (out.size() < k) {
    out.insert(it, h);
  } else if (it != out.end()) {
    out.insert(it, h);
    out.pop_back();
  }
  if (out.size() == k) range2 = std::min(range2, out.back().first);
}

}  // namespace

void AgentTree::build(std::span<const double> x, std::span<const double> y, std::span<const AgentStatus> status) {
  x_.assign(x.begin(), x.end());
  y_.assign(y.begin(), y.end());
  ids_.clear();
  for (std::uint32_t i = 0; i < x_.size(); ++i)
    if (status.empty() || status[i] != AgentStatus::Removed) ids_.push_back(i);
  const auto n = static_cast<std::uint32_t>(ids_.size());
  nodes_.clear();
  nodes_.reserve(2 * (n / kLeaf + 1));
  if (n > 0) build_node(0, n);
}

std::uint32_t AgentTree::build_node(std::uint32_t begin, std::uint32_t end) {
  const auto me = static_cast<std::uint32_t>(nodes_.size());
  nodes_.push_back({});
  Node nd{};
  nd.x0 = nd.y0 = std::numeric_limits<double>::infinity();
  nd.x1 = nd.y1 = -std::numeric_limits<double>::infinity();
  for (std::uint32_t k = begin; k < end; ++k) {
    const std::uint32_t i = ids_[k];
    nd.x0 = std::min(nd.x0, x_[i]);
    nd.x1 = std::max(nd.x1, x_[i]);
    nd.y0 = std::min(nd.y0, y_[i]);
    nd.y1 = std::max(nd.y1, y_[i]);
  }
  nd.begin = begin;
  nd.end = end;
  nd.left = nd.right = 0;
  if (end - begin > kLeaf) {
    // Median split on the wider side; (coordinate, id) is a total order, so
    // the tree is a function of the positions alone.
    const bool by_x = nd.x1 - nd.x0 >= nd.y1 - nd.y0;
    const std::vector<double>& c = by_x ? x_ : y_;
    const std::uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(ids_.begin() + begin, ids_.begin() + mid, ids_.begin() + end,
                     [&c](std::uint32_t a, std::uint32_t b) { return c[a] < c[b] || (c[a] == c[b] && a < b); });
    nd.left = build_node(begin, mid);
    nd.right = build_node(mid, end);
  }
  nodes_[me] = nd;
  return me;
}

void AgentTree::nearest(Vec2 p, double range2, std::size_t k, std::uint32_t self, std::vector<Hit>& out) const {
  out.clear();
  if (nodes_.empty() || k == 0) return;
  query(0, p, range2, k, self, out);
}

void AgentTree::query(std::uint32_t node, Vec2 p, double& range2, std::size_t k, std::uint32_t self,
                      std::vector<Hit>& out) const {
  const Node& nd = nodes_[node];
  if (nd.left == 0) {
    for (std::uint32_t j = nd.begin; j < nd.end; ++j) {
      const std::uint32_t i = ids_[j];
      if (i == self) continue;
      const double dx = x_[i] - p.x, dy = y_[i] - p.y;
      const double d2 = dx * dx + dy * dy;
      if (d2 < range2) insert_hit(out, {d2, i}, k, range2);
    }
    return;
  }
  auto box_d2 = [&](const Node& b) {
    const double dx = std::max({b.x0 - p.x, 0.0, p.x - b.x1});
    const double dy = std::max({b.y0 - p.y, 0.0, p.y - b.y1});
    return dx * dx + dy * dy;
  };
  const double dl = box_d2(nodes_[nd.left]);
  const double dr = box_d2(nodes_[nd.right]);
  // Nearer child first so that the range shrinks early.
  const std::uint32_t first = dl <= dr ? nd.left : nd.right;
  const std::uint32_t second = dl <= dr ? nd.right : nd.left;
  const double d_first = std::min(dl, dr), d_second = std::max(dl, dr);
  if (d_first < range2) query(first, p, range2, k, self, out);
  if (d_second < range2) query(second, p, range2, k, self, out);
}

void EdgeGrid::build(std::span<const ObstacleVertex> verts, double cell) {
  verts_ = verts;
  start_.clear();
  items_.clear();
  if (verts.empty()) return;
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const auto& v : verts) {
    x0 = std::min(x0, v.point.x);
    y0 = std::min(y0, v.point.y);
    x1 = std::max(x1, v.point.x);
    y1 = std::max(y1, v.point.y);
  }
  // At most 512 cells a side: huge worlds get coarser cells, not huge grids.
  cell_ = std::max({cell, (x1 - x0) / 512.0, (y1 - y0) / 512.0, 1e-3});
  x0_ = x0;
  y0_ = y0;
  nx_ = static_cast<std::int64_t>(std::floor((x1 - x0) / cell_)) + 1;
  ny_ = static_cast<std::int64_t>(std::floor((y1 - y0) / cell_)) + 1;
  auto cells_of = [&](std::uint32_t e, auto&& fn) {
    const Vec2 a = verts[e].point, b = verts[verts[e].next].point;
    const auto cx0 = static_cast<std::int64_t>(std::floor((std::min(a.x, b.x) - x0_) / cell_));
    const auto cx1 = static_cast<std::int64_t>(std::floor((std::max(a.x, b.x) - x0_) / cell_));
    const auto cy0 = static_cast<std::int64_t>(std::floor((std::min(a.y, b.y) - y0_) / cell_));
    const auto cy1 = static_cast<std::int64_t>(std::floor((std::max(a.y, b.y) - y0_) / cell_));
    for (std::int64_t cy = std::max<std::int64_t>(cy0, 0); cy <= std::min(cy1, ny_ - 1); ++cy)
      for (std::int64_t cx = std::max<std::int64_t>(cx0, 0); cx <= std::min(cx1, nx_ - 1); ++cx)
        fn(static_cast<std::size_t>(cy * nx_ + cx));
  };
  // Counting sort into CSR.
  start_.assign(static_cast<std::size_t>(nx_ * ny_) + 1, 0);
  const auto ne = static_cast<std::uint32_t>(verts.size());
  for (std::uint32_t e = 0; e < ne; ++e) cells_of(e, [&](std::size_t c) { ++start_[c + 1]; });
  for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  items_.resize(start_.back());
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::uint32_t e = 0; e < ne; ++e) cells_of(e, [&](std::size_t c) { items_[fill[c]++] = e; });
}

void EdgeGrid::query(Vec2 p, double range2, std::vector<Hit>& scratch, std::vector<std::uint32_t>& out) const {
  out.clear();
  scratch.clear();
  if (verts_.empty()) return;
  const double r = std::sqrt(range2);
  const auto cx0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor((p.x - r - x0_) / cell_)));
  const auto cx1 = std::min<std::int64_t>(nx_ - 1, static_cast<std::int64_t>(std::floor((p.x + r - x0_) / cell_)));
  const auto cy0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor((p.y - r - y0_) / cell_)));
  const auto cy1 = std::min<std::int64_t>(ny_ - 1, static_cast<std::int64_t>(std::floor((p.y + r - y0_) / cell_)));
  for (std::int64_t cy = cy0; cy <= cy1; ++cy) {
    for (std::int64_t cx = cx0; cx <= cx1; ++cx) {
      const auto c = static_cast<std::size_t>(cy * nx_ + cx);
      for (std::uint32_t k = start_[c]; k < start_[c + 1]; ++k) {
        const std::uint32_t e = items_[k];
        const Vec2 a = verts_[e].point, b = verts_[verts_[e].next].point;
        // Only edges that face the agent: p strictly right of a -> b.
        if (cross(b - a, p - a) >= 0.0) continue;
        const double d2 = dist2_point_segment(p, a, b);
        if (d2 < range2) scratch.push_back({d2, e});
      }
    }
  }
  // An edge may sit in several cells.
  std::sort(scratch.begin(), scratch.end());
  scratch.erase(std::unique(scratch.begin(), scratch.end()), scratch.end());
  for (const Hit& h : scratch) out.push_back(h.second);
}

}  // namespace mnav::baselines::detail
