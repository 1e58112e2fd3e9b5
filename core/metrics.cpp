#include "metrics.h"

#include "errors.h"
#include "volume.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace bmd {
namespace {

// Closest point on triangle (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  Vec3 ab = b - a, ac = c - a, ap = p - a;
  double d1 = OpenMesh::dot(ab, ap), d2 = OpenMesh::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  Vec3 bp = p - b;
  double d3 = OpenMesh::dot(ab, bp), d4 = OpenMesh::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  Vec3 cp = p - c;
  double d5 = OpenMesh::dot(ab, cp), d6 = OpenMesh::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) {  // degenerate triangle: nearest of its edges
    auto seg = [&](const Vec3& s, const Vec3& e) {
      Vec3 d = e - s;
      double l2 = d.sqrnorm();
      double t = l2 > 0 ? std::clamp(OpenMesh::dot(p - s, d) / l2, 0.0, 1.0) : 0.0;
      return s + d * t;
    };
    Vec3 q[3] = {seg(a, b), seg(b, c), seg(c, a)};
    return *std::min_element(q, q + 3, [&](const Vec3& x, const Vec3& y) { return (x - p).sqrnorm() < (y - p).sqrnorm(); });
  }
  double v = vb / denom, w = vc / denom;
  return a + ab * v + ac * w;
}

struct Tri {
  Vec3 a, b, c;
};

// Bounding-volume hierarchy over the clean triangles for exact nearest-surface queries.
class AabbTree {
 public:
  explicit AabbTree(std::vector<Tri> tris) : tris_(std::move(tris)) {
    idx_.resize(tris_.size());
    for (std::size_t i = 0; i < idx_.size(); ++i) idx_[i] = static_cast<int>(i);
    if (!tris_.empty()) build(0, static_cast<int>(idx_.size()));
  }

  double nearest(const Vec3& p) const {
    double best = std::numeric_limits<double>::infinity();
    if (nodes_.empty()) return best;
    query(0, p, best);
    return std::sqrt(best);
  }

 private:
  struct Node {
    Vec3 lo, hi;
    int left = -1, right = -1, begin = 0, end = 0;
  };
  std::vector<Tri> tris_;
  std::vector<int> idx_;
  std::vector<Node> nodes_;

  int build(int begin, int end) {
    Node node;
    double inf = std::numeric_limits<double>::infinity();
    node.lo = Vec3(inf, inf, inf);
    node.hi = -node.lo;
    for (int i = begin; i < end; ++i) {
      const Tri& t = tris_[idx_[i]];
      for (const Vec3* q : {&t.a, &t.b, &t.c}) node.lo.minimize(*q), node.hi.maximize(*q);
    }
    node.begin = begin;
    node.end = end;
    int id = static_cast<int>(nodes_.size());
    nodes_.push_back(node);
    if (end - begin > 8) {
      Vec3 ext = node.hi - node.lo;
      int axis = ext[0] > ext[1] ? (ext[0] > ext[2] ? 0 : 2) : (ext[1] > ext[2] ? 1 : 2);
      int mid = (begin + end) / 2;
      auto centroid = [&](int i) { const Tri& t = tris_[i]; return t.a[axis] + t.b[axis] + t.c[axis]; };
      std::nth_element(idx_.begin() + begin, idx_.begin() + mid, idx_.begin() + end,
                       [&](int x, int y) { return centroid(x) < centroid(y); });
      int l = build(begin, mid);
      int r = build(mid, end);
      nodes_[id].left = l;
      nodes_[id].right = r;
    }
    return id;
  }

  static double box_dist2(const Node& n, const Vec3& p) {
    double d = 0;
    for (int k = 0; k < 3; ++k) {
      double e = std::max({n.lo[k] - p[k], 0.0, p[k] - n.hi[k]});
      d += e * e;
    }
    return d;
  }

  void query(int id, const Vec3& p, double& best) const {
    const Node& n = nodes_[id];
    if (box_dist2(n, p) >= best) return;
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i) {
        const Tri& t = tris_[idx_[i]];
        best = std::min(best, (closest_on_triangle(p, t.a, t.b, t.c) - p).sqrnorm());
      }
      return;
    }
    // Nearer child first so the far one is usually pruned.
    double dl = box_dist2(nodes_[n.left], p), dr = box_dist2(nodes_[n.right], p);
    if (dl < dr) {
      query(n.left, p, best);
      query(n.right, p, best);
    } else {
      query(n.right, p, best);
      query(n.left, p, best);
    }
  }
};

std::array<int, 3> face_ids(const Mesh& m, Mesh::FaceHandle f) {
  std::array<int, 3> id{};
  int k = 0;
  for (auto v : m.fv_range(f)) id[k++] = v.idx();
  return id;
}

}  // namespace

double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  return (closest_on_triangle(p, a, b, c) - p).norm();
}

ErrorMetrics compare_meshes(const Mesh& result, const Mesh& clean) {
  if (result.n_vertices() != clean.n_vertices() || result.n_faces() != clean.n_faces())
    throw InvalidMesh("meshes differ in size: result has " + std::to_string(result.n_vertices()) + " vertices / " +
                      std::to_string(result.n_faces()) + " faces, reference has " +
                      std::to_string(clean.n_vertices()) + " / " + std::to_string(clean.n_faces()));
  for (auto f : result.faces()) {
    if (face_ids(result, f) != face_ids(clean, clean.face_handle(f.idx())))
      throw InvalidMesh("meshes differ in connectivity: face " + std::to_string(f.idx()) +
                        " has other vertices in the reference");
  }
  ErrorMetrics m;
  // theta: mean angle between corresponding face normals.
  double angle_sum = 0;
  std::size_t angle_n = 0;
  for (auto f : result.faces()) {
    Vec3 a = result.calc_face_normal(f), b = clean.calc_face_normal(clean.face_handle(f.idx()));
    if (a.sqrnorm() == 0 || b.sqrnorm() == 0) continue;
    double c = std::clamp(OpenMesh::dot(a, b) / (a.norm() * b.norm()), -1.0, 1.0);
    angle_sum += std::acos(c);
    ++angle_n;
  }
  m.theta_deg = angle_n ? angle_sum / angle_n * 180.0 / M_PI : 0;

  std::vector<Tri> tris;
  tris.reserve(clean.n_faces());
  for (auto f : clean.faces()) {
    auto id = face_ids(clean, f);
    tris.push_back({clean.point(clean.vertex_handle(id[0])), clean.point(clean.vertex_handle(id[1])),
                    clean.point(clean.vertex_handle(id[2]))});
  }
  AabbTree tree(std::move(tris));
  std::vector<double> d2(result.n_vertices(), 0);
  for (auto v : result.vertices()) {
    if (result.is_isolated(v)) continue;
    double d = tree.nearest(result.point(v));
    d2[v.idx()] = d * d;
  }
  double num = 0, area_sum = 0;
  for (auto f : result.faces()) {
    double a = result.calc_face_area(f);
    area_sum += a;
    for (auto v : result.fv_range(f)) num += a * d2[v.idx()];
  }
  m.ev = area_sum > 0 ? std::sqrt(num / (3 * area_sum)) : 0;

  double dist = 0;
  std::size_t cnt = 0;
  for (auto v : result.vertices()) {
    if (result.is_isolated(v)) continue;
    dist += (result.point(v) - clean.point(clean.vertex_handle(v.idx()))).norm();
    ++cnt;
  }
  m.mean_vertex_distance = cnt ? dist / cnt : 0;
  double vc = signed_volume(clean).volume;
  m.volume_ratio = vc != 0 ? signed_volume(result).volume / vc : 0;
  return m;
}

}  // namespace bmd
