#include "core/self_intersections.h"

#include "core/parallel.h"
#include "triangle_bvh.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace bmd {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P = K::Point_3;

P cgal(const Vec3& v) { return P(v[0], v[1], v[2]); }

// Exact decision for one candidate pair of non-degenerate faces.
bool crosses(const std::array<int, 3>& fi, const std::array<int, 3>& gi, const std::array<P, 3>& f,
             const std::array<P, 3>& g) {
  // Which corners of g are corners of f: shared[k] = index in f or -1.
  int shared[3], n_shared = 0;
  for (int k = 0; k < 3; ++k) {
    shared[k] = -1;
    for (int j = 0; j < 3; ++j)
      if (gi[k] == fi[j]) shared[k] = j;
    n_shared += shared[k] >= 0;
  }
  if (n_shared == 3) return true;  // the same face twice: they cover each other
  if (n_shared == 2) {
    // A shared edge: they overlap only when folded onto each other (coplanar,
    // the opposite corners on the same side of the edge).
    int gk = 0;
    while (shared[gk] >= 0) ++gk;
    int fk = 3 - shared[(gk + 1) % 3] - shared[(gk + 2) % 3];
    const P &a = f[(fk + 1) % 3], &b = f[(fk + 2) % 3];
    if (CGAL::orientation(a, b, f[fk], g[gk]) != CGAL::COPLANAR) return false;
    return CGAL::coplanar_orientation(a, b, f[fk], g[gk]) == CGAL::POSITIVE;
  }
  if (n_shared == 1) {
    // A shared corner v: the intersection, convex and holding v, reaches
    // further only if an edge opposite v in one face meets the other face.
    int gk = 0;
    while (shared[gk] < 0) ++gk;
    const int fk = shared[gk];
    const K::Triangle_3 tf(f[0], f[1], f[2]), tg(g[0], g[1], g[2]);
    const P &f1 = f[(fk + 1) % 3], &f2 = f[(fk + 2) % 3];
    const P &g1 = g[(gk + 1) % 3], &g2 = g[(gk + 2) % 3];
    // Cheap rejection first: both ends strictly on one side of the plane.
    auto o1 = CGAL::orientation(g[0], g[1], g[2], f1), o2 = CGAL::orientation(g[0], g[1], g[2], f2);
    if (!(o1 == o2 && o1 != CGAL::COPLANAR) && CGAL::do_intersect(K::Segment_3(f1, f2), tg)) return true;
    auto o3 = CGAL::orientation(f[0], f[1], f[2], g1), o4 = CGAL::orientation(f[0], f[1], f[2], g2);
    if (!(o3 == o4 && o3 != CGAL::COPLANAR) && CGAL::do_intersect(K::Segment_3(g1, g2), tf)) return true;
    return false;
  }
  auto side = [](const std::array<P, 3>& t, const std::array<P, 3>& u) {
    auto a = CGAL::orientation(t[0], t[1], t[2], u[0]);
    return a != CGAL::COPLANAR && a == CGAL::orientation(t[0], t[1], t[2], u[1]) &&
           a == CGAL::orientation(t[0], t[1], t[2], u[2]);
  };
  if (side(f, g) || side(g, f)) return false;
  return CGAL::do_intersect(K::Triangle_3(f[0], f[1], f[2]), K::Triangle_3(g[0], g[1], g[2]));
}

// Sign of (q - p) x (r - p) . (s - p) in double precision, or 0 when rounding
// could have changed it: the static bound of Shewchuk's orient3d, stage A
// ((7 + 56 eps) eps times the permanent). 0 sends the pair to CGAL.
int fast_orientation(const Vec3& p, const Vec3& q, const Vec3& r, const Vec3& s) {
  const double ux = q[0] - p[0], uy = q[1] - p[1], uz = q[2] - p[2];
  const double vx = r[0] - p[0], vy = r[1] - p[1], vz = r[2] - p[2];
  const double wx = s[0] - p[0], wy = s[1] - p[1], wz = s[2] - p[2];
  const double a = vy * wz, b = vz * wy, c = vz * wx, d = vx * wz, e = vx * wy, f = vy * wx;
  const double det = ux * (a - b) + uy * (c - d) + uz * (e - f);
  const double perm = std::abs(ux) * (std::abs(a) + std::abs(b)) + std::abs(uy) * (std::abs(c) + std::abs(d)) +
                      std::abs(uz) * (std::abs(e) + std::abs(f));
  constexpr double eps = 0x1p-53;
  const double bound = (7.0 + 56.0 * eps) * eps * perm;
  if (det > bound) return 1;
  if (-det > bound) return -1;
  return 0;
}

// A face's plane for fast_orientation(t0, t1, t2, s) with the parts that do
// not depend on s computed once: the same determinant expanded along s - t0
// (the cross product u x v of the edges from t0, and the magnitudes of its
// products for the permanent), so the same static bound holds.
struct Plane {
  Vec3 o;
  double n[3], m[3];
};

Plane plane_of(const Vec3* t) {
  const double ux = t[1][0] - t[0][0], uy = t[1][1] - t[0][1], uz = t[1][2] - t[0][2];
  const double vx = t[2][0] - t[0][0], vy = t[2][1] - t[0][1], vz = t[2][2] - t[0][2];
  const double a = uy * vz, b = uz * vy, c = uz * vx, d = ux * vz, e = ux * vy, f = uy * vx;
  return {t[0], {a - b, c - d, e - f}, {std::abs(a) + std::abs(b), std::abs(c) + std::abs(d), std::abs(e) + std::abs(f)}};
}

int side(const Plane& pl, const Vec3& s) {
  const double wx = s[0] - pl.o[0], wy = s[1] - pl.o[1], wz = s[2] - pl.o[2];
  const double det = wx * pl.n[0] + wy * pl.n[1] + wz * pl.n[2];
  const double perm = std::abs(wx) * pl.m[0] + std::abs(wy) * pl.m[1] + std::abs(wz) * pl.m[2];
  constexpr double eps = 0x1p-53;
  const double bound = (7.0 + 56.0 * eps) * eps * perm;
  if (det > bound) return 1;
  if (-det > bound) return -1;
  return 0;
}

// True when all three corners of u lie certainly strictly on one side of t's plane.
bool apart(const Plane& t, const Vec3* u) {
  const int a = side(t, u[0]);
  return a != 0 && a == side(t, u[1]) && a == side(t, u[2]);
}

// Decides in double precision the pairs that certainly do not cross (nearly
// all candidates: neighbours on a surface); false means "ask CGAL".
bool certainly_apart(const std::array<int, 3>& fi, const std::array<int, 3>& gi, const Vec3* f, const Vec3* g,
                     const Plane& pf, const Plane& pg) {
  int shared_g[3], shared_f[3], n = 0;
  for (int k = 0; k < 3; ++k) shared_f[k] = -1;
  for (int k = 0; k < 3; ++k) {
    shared_g[k] = -1;
    for (int j = 0; j < 3; ++j)
      if (gi[k] == fi[j]) shared_g[k] = j, shared_f[j] = k;
    n += shared_g[k] >= 0;
  }
  if (n == 3) return false;
  if (n == 2) {
    int gk = 0, fk = 0;
    while (shared_g[gk] >= 0) ++gk;
    while (shared_f[fk] >= 0) ++fk;
    return side(pf, g[gk]) != 0;  // not coplanar: no fold
  }
  if (n == 1) {
    int gk = 0, fk = 0;
    while (shared_g[gk] < 0) ++gk;
    while (shared_f[fk] < 0) ++fk;
    const Vec3 &f1 = f[(fk + 1) % 3], &f2 = f[(fk + 2) % 3], &g1 = g[(gk + 1) % 3], &g2 = g[(gk + 2) % 3];
    // Segment (a, b) certainly misses triangle t: both ends on one side of its
    // plane, or it crosses the plane outside t (the three edge orientations
    // seen along the segment disagree).
    auto misses = [](const Vec3* t, const Plane& pt, const Vec3& a, const Vec3& b) {
      const int x = side(pt, a), y = side(pt, b);
      if (x != 0 && x == y) return true;
      if (x == 0 || y == 0) return false;
      const int e0 = fast_orientation(a, b, t[0], t[1]), e1 = fast_orientation(a, b, t[1], t[2]),
                e2 = fast_orientation(a, b, t[2], t[0]);
      return e0 != 0 && e1 != 0 && e2 != 0 && !(e0 == e1 && e1 == e2);
    };
    return misses(g, pg, f1, f2) && misses(f, pf, g1, g2);
  }
  return apart(pf, g) || apart(pg, f);
}

// What the collision callback reads.
struct Faces {
  const std::vector<std::array<int, 3>>* corners;
  const detail::Triangle* tris;
  const Plane* planes;
  const char* degenerate;
};

bool decide(const void* context, int f, int g) {
  const auto& c = *static_cast<const Faces*>(context);
  if (c.degenerate[f] || c.degenerate[g]) return false;
  const auto& fi = (*c.corners)[f];
  const auto& gi = (*c.corners)[g];
  const Vec3* tf = c.tris[f].p;
  const Vec3* tg = c.tris[g].p;
  if (certainly_apart(fi, gi, tf, tg, c.planes[f], c.planes[g])) return false;
  // The ambiguous remainder (a few in a thousand candidates): CGAL decides.
  const std::array<P, 3> pf = {cgal(tf[0]), cgal(tf[1]), cgal(tf[2])};
  const std::array<P, 3> pg = {cgal(tg[0]), cgal(tg[1]), cgal(tg[2])};
  return crosses(fi, gi, pf, pg);
}

}  // namespace

std::size_t count_self_intersections(const Mesh& mesh, std::vector<std::pair<int, int>>* pairs, int threads) {
  threads = detail::resolve_threads(threads);
  if (pairs) pairs->clear();
  if (mesh.n_faces() < 2) return 0;
  const auto corners = detail::face_corners(mesh);
  const std::size_t nf = corners.size();
  const detail::TriangleBvh bvh(detail::face_triangles(mesh, corners), threads);
  const auto& t = bvh.triangles();
  std::vector<Plane> planes(nf);
  std::vector<char> degenerate(nf);
  detail::parallel_chunks(nf, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t f = b; f < e; ++f) {
      planes[f] = plane_of(t[f].p);
      degenerate[f] = CGAL::collinear(cgal(t[f].p[0]), cgal(t[f].p[1]), cgal(t[f].p[2]));
    }
  });
  // Each candidate is decided as Embree finds it; only the crossing pairs
  // are kept (sorted by the BVH), so the count does not depend on the order.
  const Faces faces{&corners, t.data(), planes.data(), degenerate.data()};
  auto found = bvh.overlapping_pairs(threads, decide, &faces);
  const std::size_t count = found.size();
  if (pairs) *pairs = std::move(found);
  return count;
}

std::vector<std::uint8_t> intersecting_face_flags(std::size_t faces, const std::vector<std::pair<int, int>>& pairs) {
  std::vector<std::uint8_t> flags(faces, 0);
  for (auto [f, g] : pairs) {
    if (f >= 0 && static_cast<std::size_t>(f) < faces) flags[f] = 1;
    if (g >= 0 && static_cast<std::size_t>(g) < faces) flags[g] = 1;
  }
  return flags;
}

}  // namespace bmd
