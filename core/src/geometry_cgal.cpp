// Obstacle polygons through CGAL's exact predicates: validation,
// normalisation and triangulation. The only CGAL translation unit of the core.
#include <algorithm>
#include <cmath>
#include <list>
#include <queue>

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>

#include "mnav/core/error.hpp"
#include "mnav/core/geometry.hpp"

namespace mnav {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_2;

Point to_cgal(Vec2 v) { return {v.x, v.y}; }

}  // namespace

Polygon normalize_polygon(const std::vector<Vec2>& in, const std::string& field) {
  for (const Vec2& v : in)
    if (!std::isfinite(v.x) || !std::isfinite(v.y))
      throw Error("", field, "vertex coordinates must be finite numbers");
  std::vector<Vec2> pts = in;
  // A closing vertex equal to the first, and repeated consecutive vertices.
  {
    std::vector<Vec2> out;
    for (const Vec2& v : pts)
      if (out.empty() || !(out.back() == v)) out.push_back(v);
    while (out.size() > 1 && out.front() == out.back()) out.pop_back();
    pts.swap(out);
  }
  // Collinear vertices (exact orientation test) add nothing to the outline.
  bool changed = true;
  while (changed && pts.size() >= 3) {
    changed = false;
    for (std::size_t i = 0; i < pts.size() && pts.size() >= 3; ++i) {
      const Vec2& a = pts[(i + pts.size() - 1) % pts.size()];
      const Vec2& b = pts[i];
      const Vec2& c = pts[(i + 1) % pts.size()];
      if (CGAL::orientation(to_cgal(a), to_cgal(b), to_cgal(c)) == CGAL::COLLINEAR) {
        pts.erase(pts.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
        --i;
      }
    }
  }
  if (pts.size() < 3)
    throw Error("", field, "degenerate polygon: fewer than 3 non-collinear vertices (zero area)");
  CGAL::Polygon_2<K> poly;
  for (const Vec2& v : pts) poly.push_back(to_cgal(v));
  if (!poly.is_simple()) throw Error("", field, "polygon is not simple (its edges intersect)");
  if (poly.orientation() == CGAL::CLOCKWISE) std::reverse(pts.begin(), pts.end());
  return pts;
}

namespace {

struct FaceInfo {
  int nesting = -1;
};
using Vb = CGAL::Triangulation_vertex_base_2<K>;
using Fbi = CGAL::Triangulation_face_base_with_info_2<FaceInfo, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K, Fbi>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;

// Flood fill from the infinite face: crossing a constrained edge increases
// the nesting level; odd levels are inside the polygon.
void mark_domains(Cdt& cdt) {
  std::queue<std::pair<Cdt::Face_handle, int>> todo;
  todo.emplace(cdt.infinite_face(), 0);
  std::list<std::pair<Cdt::Face_handle, int>> border;
  while (!todo.empty()) {
    auto [f0, level] = todo.front();
    todo.pop();
    std::queue<Cdt::Face_handle> q;
    if (f0->info().nesting != -1) continue;
    q.push(f0);
    f0->info().nesting = level;
    while (!q.empty()) {
      Cdt::Face_handle f = q.front();
      q.pop();
      for (int i = 0; i < 3; ++i) {
        Cdt::Face_handle n = f->neighbor(i);
        if (n->info().nesting != -1) continue;
        if (cdt.is_constrained({f, i})) {
          todo.emplace(n, level + 1);
        } else {
          n->info().nesting = level;
          q.push(n);
        }
      }
    }
  }
}

}  // namespace

std::vector<std::array<Vec2, 3>> triangulate_polygon(const Polygon& polygon) {
  Cdt cdt;
  std::vector<Cdt::Vertex_handle> vh;
  vh.reserve(polygon.size());
  for (const Vec2& v : polygon) vh.push_back(cdt.insert(to_cgal(v)));
  for (std::size_t i = 0; i < vh.size(); ++i) cdt.insert_constraint(vh[i], vh[(i + 1) % vh.size()]);
  mark_domains(cdt);
  std::vector<std::array<Vec2, 3>> out;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (f->info().nesting % 2 != 1) continue;
    std::array<Vec2, 3> t;
    for (int i = 0; i < 3; ++i) t[i] = {f->vertex(i)->point().x(), f->vertex(i)->point().y()};
    out.push_back(t);
  }
  return out;
}

}  // namespace mnav
