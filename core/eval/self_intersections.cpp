#include "core/eval/self_intersections.h"

#include "core/parallel.h"
#include "box_pairs.h"
#include "face_pairs.h"
#include "triangles.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <array>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <bit>
#include <span>
#include <limits>
#include <cmath>
#include <memory>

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

// True when p, q, r are certainly not collinear: one of the three coordinate
// projections has an orientation beyond the static error bound of Shewchuk's
// orient2d ((3 + 16 eps) eps times the permanent). False sends the face to
// CGAL, which decides exactly (nearly never: only for slivers).
bool certainly_not_collinear(const Vec3& p, const Vec3& q, const Vec3& r) {
  constexpr double eps = 0x1p-53;
  constexpr double bound = (3.0 + 16.0 * eps) * eps;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const double a = (q[i] - p[i]) * (r[j] - p[j]), b = (q[j] - p[j]) * (r[i] - p[i]);
    if (std::abs(a - b) > bound * (std::abs(a) + std::abs(b))) return true;
  }
  return false;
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
    // Either face lying strictly on one side of the other's plane, but for the
    // shared corner, settles it alone (the usual case on a surface; checking
    // both segments would double the work).
    const int s1 = side(pg, f1);
    if (s1 != 0 && s1 == side(pg, f2)) return true;
    const int s2 = side(pf, g1);
    if (s2 != 0 && s2 == side(pf, g2)) return true;
    return misses(g, pg, f1, f2) && misses(f, pf, g1, g2);
  }
  return apart(pf, g) || apart(pg, f);
}

// The first test of every candidate pair, made without either face's
// geometry but f's plane and without branches but one: g's corners against
// f's plane, the count of zeros against the count of shared corners. A
// shared corner lies on the plane, so its side is always 0 (the filter never
// certifies a sign that is exactly zero); when those are the only zeros and
// the other corners agree, g touches f's plane only in what they share:
// apart for a shared vertex, not folded for a shared edge, wholly on one side
// for no shared corner. With the test the other way round it settles 93 % of
// the 109M candidates at 8.9M vertices (neighbours on a surface) without the
// case-by-case branches of certainly_apart, which were a third of the narrow
// phase. Anything else (a zero of an unshared corner: coplanar, a fold, a
// crossing, a corner too close to call) goes on to decide as before.
bool beside_plane(const Plane& pf, const std::array<int, 3>& fi, const std::array<int, 3>& gi, const Vec3* g) {
  int shared = 0, zeros = 0, pos = 0, neg = 0;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j) shared += gi[k] == fi[j];
  for (int k = 0; k < 3; ++k) {
    const Vec3& s = g[k];
    const double wx = s[0] - pf.o[0], wy = s[1] - pf.o[1], wz = s[2] - pf.o[2];
    const double det = wx * pf.n[0] + wy * pf.n[1] + wz * pf.n[2];
    const double perm = std::abs(wx) * pf.m[0] + std::abs(wy) * pf.m[1] + std::abs(wz) * pf.m[2];
    constexpr double eps = 0x1p-53;
    const double bound = (7.0 + 56.0 * eps) * eps * perm;  // as side(): the same filter, without its branches
    const int up = det > bound, down = -det > bound;
    pos += up, neg += down, zeros += 1 - up - down;
  }
  return shared < 3 && zeros == shared && (pos == 0 || neg == 0);
}

// One face as the exact tests read it: its corners' positions and its plane.
// Made by a work item when it first needs the face, not stored for the whole
// mesh: at 8.9M vertices the stored triangles and planes were 2.6 GB of
// fresh pages, which cost more than making them again (README, Speed).
struct FaceGeom {
  Vec3 p[3];
  Plane plane;
};

void make_geom(const Vec3* pts, const std::array<int, 3>& c, FaceGeom& g) {
  for (int k = 0; k < 3; ++k) g.p[k] = pts[c[k]];
  g.plane = plane_of(g.p);
}

// Exact decision for a candidate pair of non-degenerate faces.
bool decide(const std::array<int, 3>& fi, const std::array<int, 3>& gi, const FaceGeom& f, const FaceGeom& g) {
  if (certainly_apart(fi, gi, f.p, g.p, f.plane, g.plane)) return false;
  // The ambiguous remainder (a few in a thousand candidates): CGAL decides.
  const std::array<P, 3> pf = {cgal(f.p[0]), cgal(f.p[1]), cgal(f.p[2])};
  const std::array<P, 3> pg = {cgal(g.p[0]), cgal(g.p[1]), cgal(g.p[2])};
  return crosses(fi, gi, pf, pg);
}

// The whole decision for a candidate pair: each face's corners against the
// other's plane first (beside_plane), the rest as decide.
bool crossing(const std::array<int, 3>& fi, const std::array<int, 3>& gi, const FaceGeom& f, const FaceGeom& g) {
  return !beside_plane(f.plane, fi, gi, g.p) && !beside_plane(g.plane, gi, fi, f.p) && decide(fi, gi, f, g);
}

// Faces per cluster: the broad phase sees clusters, so Embree reports a few
// pairs per cluster instead of a dozen per face (every face's neighbours
// overlap it), and the narrow phase runs over faces that sit together in
// memory. 16 was the fastest of 8, 16 and 32 on the bench's 1.1M faces.
constexpr int kCluster = 16;
static_assert(kCluster % 4 == 0 && kCluster < 32, "SSE groups of four; a face's bits fit an unsigned");

// The faces of one cluster a work item has made, by slot.
struct ClusterGeom {
  FaceGeom face[kCluster];
  unsigned made = 0;  // bit j: face[j] is made
  int cluster = -1;   // whose faces these are
};

// Clusters a thread keeps made, by cluster index modulo this: the broad
// phase reports pairs in the order it walks its tree, so a cluster comes
// back within a few work items, and each of them made its faces again (the
// gathers of their corners from memory). At 8.9M vertices a face is now
// made 2.4 times per count.
constexpr int kCachedClusters = 64;

// A cluster's face boxes as columns, so that one face is tested against the
// whole other cluster in a loop the compiler vectorises. Slots past the last
// face hold empty boxes (lo > hi), which overlap nothing.
struct ClusterBoxes {
  float lo[3][kCluster], hi[3][kCluster];
};

// Bit j set when face box (lo, hi) overlaps or touches slot j of c: the
// inner loop of the narrow phase, four slots per SSE instruction where the
// target has SSE2 (every x86-64), one at a time elsewhere.
unsigned overlap_mask(const float* lo, const float* hi, const ClusterBoxes& c) {
  unsigned m = 0;
#if defined(__SSE2__)
  const __m128 l0 = _mm_set1_ps(lo[0]), l1 = _mm_set1_ps(lo[1]), l2 = _mm_set1_ps(lo[2]);
  const __m128 h0 = _mm_set1_ps(hi[0]), h1 = _mm_set1_ps(hi[1]), h2 = _mm_set1_ps(hi[2]);
  for (int j = 0; j < kCluster; j += 4) {
    __m128 o = _mm_and_ps(_mm_cmple_ps(l0, _mm_loadu_ps(c.hi[0] + j)), _mm_cmple_ps(_mm_loadu_ps(c.lo[0] + j), h0));
    o = _mm_and_ps(o, _mm_and_ps(_mm_cmple_ps(l1, _mm_loadu_ps(c.hi[1] + j)), _mm_cmple_ps(_mm_loadu_ps(c.lo[1] + j), h1)));
    o = _mm_and_ps(o, _mm_and_ps(_mm_cmple_ps(l2, _mm_loadu_ps(c.hi[2] + j)), _mm_cmple_ps(_mm_loadu_ps(c.lo[2] + j), h2)));
    m |= static_cast<unsigned>(_mm_movemask_ps(o)) << j;
  }
#else
  for (int j = 0; j < kCluster; ++j) {
    const bool o = lo[0] <= c.hi[0][j] && c.lo[0][j] <= hi[0] && lo[1] <= c.hi[1][j] && c.lo[1][j] <= hi[1] &&
                   lo[2] <= c.hi[2][j] && c.lo[2][j] <= hi[2];
    m |= static_cast<unsigned>(o) << j;
  }
#endif
  return m;
}

}  // namespace

struct SelfIntersectionFinder::Layout {
  std::vector<int> face_of;                      // finder face k is mesh face face_of[k]
  std::vector<int> slot;                         // mesh vertex v is finder vertex slot[v] (Morton order)
  std::vector<std::array<int, 3>> corners;       // in finder order, as finder vertices
  // Per finder vertex, per face in finder order and per cluster, kept
  // between counts so that a step does not pay for fresh pages (they were a
  // third of the time). The positions are the mesh's in Morton order, so
  // that a cluster's corners sit together in memory (gathered from the
  // mesh's order they were a fifth of the narrow phase in cache misses).
  std::vector<Vec3> points;
  std::vector<char> degenerate;
  // Each face's geometry, made once per count, when the mesh has at most
  // stored_geometry_faces_ faces: a face is in a dozen work items (the
  // header says what either way costs).
  std::vector<FaceGeom> geometry;
  std::vector<ClusterBoxes> face_boxes;  // per cluster
  std::vector<detail::FloatBox> cluster_boxes;
};

SelfIntersectionFinder::SelfIntersectionFinder(std::size_t stored_geometry_faces)
    : stored_geometry_faces_(stored_geometry_faces) {}
SelfIntersectionFinder::~SelfIntersectionFinder() = default;
SelfIntersectionFinder::SelfIntersectionFinder(SelfIntersectionFinder&&) noexcept = default;

void SelfIntersectionFinder::release_scratch() {
  if (!layout_) return;
  Layout& l = *layout_;
  std::vector<Vec3>().swap(l.points);
  std::vector<char>().swap(l.degenerate);
  std::vector<FaceGeom>().swap(l.geometry);
  std::vector<ClusterBoxes>().swap(l.face_boxes);
  std::vector<detail::FloatBox>().swap(l.cluster_boxes);
}

std::size_t SelfIntersectionFinder::bytes() const {
  if (!layout_) return 0;
  const Layout& l = *layout_;
  auto vec = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return vec(l.face_of) + vec(l.slot) + vec(l.corners) + vec(l.points) + vec(l.degenerate) + vec(l.geometry) +
         vec(l.face_boxes) + vec(l.cluster_boxes);
}
SelfIntersectionFinder& SelfIntersectionFinder::operator=(SelfIntersectionFinder&&) noexcept = default;

std::size_t SelfIntersectionFinder::count(const Mesh& mesh, std::vector<std::pair<int, int>>* pairs, int threads,
                                          SelfIntersectionCount* detail_out) {
  threads = detail::resolve_threads(threads);
  if (pairs) pairs->clear();
  SelfIntersectionCount result;
  if (detail_out) *detail_out = result;
  if (mesh.n_faces() < 2) return 0;
  auto mesh_corners = detail::face_corners(mesh, threads);
  // The layout holds while every finder face still has its mesh face's
  // corners (the corners in finder order are all the state there is).
  const auto in_slots = [](const std::vector<int>& slot, const std::array<int, 3>& c) {
    return std::array<int, 3>{slot[c[0]], slot[c[1]], slot[c[2]]};
  };
  const auto same_faces = [&](const Layout& l) {
    if (l.corners.size() != mesh_corners.size() || l.slot.size() != mesh.n_vertices()) return false;
    for (std::size_t k = 0; k < l.corners.size(); ++k)
      if (l.corners[k] != in_slots(l.slot, mesh_corners[l.face_of[k]])) return false;
    return true;
  };
  if (!layout_ || !same_faces(*layout_)) {
    // Faces along the vertices' Morton curve (by their first corner on it),
    // so that consecutive faces make compact clusters.
    auto l = std::make_unique<Layout>();
    l->face_of = detail::faces_along_curve(mesh, mesh_corners, &l->slot);
    l->corners.resize(l->face_of.size());
    detail::parallel_chunks(l->face_of.size(), threads, {}, [&](std::size_t b, std::size_t e, int) {
      for (std::size_t k = b; k < e; ++k) l->corners[k] = in_slots(l->slot, mesh_corners[l->face_of[k]]);
    });
    layout_ = std::move(l);
  }
  std::vector<std::array<int, 3>>().swap(mesh_corners);  // the layout has them
  Layout& l = *layout_;
  const std::size_t nf = l.corners.size(), nc = (nf + kCluster - 1) / kCluster;

  l.points.resize(mesh.n_vertices());
  detail::parallel_chunks(l.points.size(), threads, {}, [&](std::size_t b, std::size_t e, int) {
    const Vec3* p = mesh.points();
    for (std::size_t v = b; v < e; ++v) l.points[l.slot[v]] = p[v];
  });
  const Vec3* pts = l.points.data();
  l.degenerate.resize(nf), l.face_boxes.resize(nc), l.cluster_boxes.resize(nc);
  const bool stored = nf <= stored_geometry_faces_;
  l.geometry.resize(stored ? nf : 0);
  auto& degenerate = l.degenerate;
  auto& face_boxes = l.face_boxes;
  auto& cluster_boxes = l.cluster_boxes;
  detail::parallel_chunks(nc, threads, {}, [&](std::size_t b, std::size_t e, int) {
    constexpr float inf = std::numeric_limits<float>::infinity();
    for (std::size_t c = b; c < e; ++c) {
      ClusterBoxes& fb = face_boxes[c];
      detail::FloatBox& cb = cluster_boxes[c];
      for (int k = 0; k < 3; ++k) cb.lo[k] = inf, cb.hi[k] = -inf;
      for (int j = 0; j < kCluster; ++j) {
        const std::size_t f = c * kCluster + j;
        if (f >= nf) {
          for (int k = 0; k < 3; ++k) fb.lo[k][j] = inf, fb.hi[k][j] = -inf;
          continue;
        }
        detail::Triangle tri;
        for (int k = 0; k < 3; ++k) tri.p[k] = pts[l.corners[f][k]];
        const auto& t = tri.p;
        degenerate[f] = !certainly_not_collinear(t[0], t[1], t[2]) && CGAL::collinear(cgal(t[0]), cgal(t[1]), cgal(t[2]));
        if (stored) make_geom(pts, l.corners[f], l.geometry[f]);
        const detail::FloatBox box = detail::float_box(tri);
        for (int k = 0; k < 3; ++k) {
          fb.lo[k][j] = box.lo[k], fb.hi[k][j] = box.hi[k];
          cb.lo[k] = std::min(cb.lo[k], box.lo[k]), cb.hi[k] = std::max(cb.hi[k], box.hi[k]);
        }
      }
    }
  });
  const auto cluster_pairs = detail::overlapping_box_pairs(cluster_boxes, threads);

  // The narrow phase: every face pair within a cluster and between two
  // overlapping clusters whose boxes overlap, decided exactly. Work item w <
  // nc is cluster w with itself, then the cluster pairs (in the broad
  // phase's order, which varies: the crossings are sorted at the end).
  const std::size_t all_items = nc + cluster_pairs.size();
  // Faces over the same three points (duplicates, whatever their vertex
  // indices) in sets, from the current positions: a set of m makes
  // m (m - 1) / 2 crossing pairs among itself, counted without testing them;
  // each is tested against the other faces as usual. Looked for only when
  // the tests would exceed the budget, which piles of duplicates do.
  std::vector<int> group;                        // per finder face: its set, -1 for none
  std::vector<std::vector<int>> duplicate_sets;  // finder faces of each set of 2 or more
  std::size_t duplicate_faces = 0;
  const auto same_set = [&](int f, int g) {
    return !group.empty() && group[std::size_t(f)] >= 0 && group[std::size_t(f)] == group[std::size_t(g)];
  };
  // The budget, decided before the tests in work-item order (so the same
  // items are tested for any thread count): each item's tests are the face
  // pairs whose boxes overlap, counted from the boxes alone.
  std::vector<std::size_t> tests(all_items, 0);
  const auto count_tests = [&] {
    detail::parallel_chunks(all_items, threads, {}, [&](std::size_t b, std::size_t e, int) {
      for (std::size_t w = b; w < e; ++w) {
        const bool self = w < nc;
        const int ca = self ? static_cast<int>(w) : cluster_pairs[w - nc].first;
        const int cb = self ? ca : cluster_pairs[w - nc].second;
        const ClusterBoxes& A = face_boxes[ca];
        const unsigned reach = overlap_mask(cluster_boxes[cb].lo, cluster_boxes[cb].hi, A);
        std::size_t t = 0;
        for (int i = 0; i < kCluster; ++i) {
          if (!(reach >> i & 1)) continue;
          const float lo[3] = {A.lo[0][i], A.lo[1][i], A.lo[2][i]}, hi[3] = {A.hi[0][i], A.hi[1][i], A.hi[2][i]};
          unsigned m = overlap_mask(lo, hi, face_boxes[cb]);
          if (self) m &= ~((2u << i) - 1);
          const int f = ca * kCluster + i;
          if (!group.empty() && group[std::size_t(f)] >= 0)
            for (unsigned r = m; r; r &= r - 1)
              if (same_set(f, cb * kCluster + std::countr_zero(r))) m &= ~(1u << std::countr_zero(r));
          t += std::size_t(std::popcount(m));
        }
        tests[w] = t;
      }
    });
  };
  const std::size_t budget = SelfIntersectionCount::kTestsPerFace * nf + (std::size_t{1} << 22);
  const auto within_budget = [&](std::size_t& items) {
    std::size_t spent = 0;
    items = 0;
    while (items < all_items && spent + tests[items] <= budget) spent += tests[items++];
    return items == all_items;
  };
  count_tests();
  std::size_t items = 0;
  if (!within_budget(items)) {
    // Sorted on the sorted corner positions, in finder order among equals.
    using Key = std::array<Vec3, 3>;
    const auto less = [](const Vec3& a, const Vec3& b) {
      return a[0] != b[0] ? a[0] < b[0] : a[1] != b[1] ? a[1] < b[1] : a[2] < b[2];
    };
    std::vector<Key> key(nf);
    for (std::size_t k = 0; k < nf; ++k) {
      key[k] = {pts[l.corners[k][0]], pts[l.corners[k][1]], pts[l.corners[k][2]]};
      std::sort(key[k].begin(), key[k].end(), less);
    }
    const auto key_less = [&](const Key& a, const Key& b) {
      return std::lexicographical_compare(a.begin(), a.end(), b.begin(), b.end(), less);
    };
    std::vector<int> by_key(nf);
    for (std::size_t k = 0; k < nf; ++k) by_key[k] = int(k);
    std::sort(by_key.begin(), by_key.end(), [&](int a, int b) {
      const Key &ka = key[std::size_t(a)], &kb = key[std::size_t(b)];
      return key_less(ka, kb) || (!key_less(kb, ka) && a < b);
    });
    group.assign(nf, -1);
    for (std::size_t i = 0; i < nf;) {
      std::size_t j = i + 1;
      while (j < nf && key[std::size_t(by_key[j])] == key[std::size_t(by_key[i])]) ++j;
      if (j - i > 1) {
        for (std::size_t t = i; t < j; ++t) group[std::size_t(by_key[t])] = int(duplicate_sets.size());
        duplicate_sets.emplace_back(by_key.begin() + std::ptrdiff_t(i), by_key.begin() + std::ptrdiff_t(j));
        duplicate_faces += j - i - 1;
      }
      i = j;
    }
    if (!duplicate_sets.empty()) count_tests();
    within_budget(items);
  }
  result.complete = items == all_items;
  result.complete = items == all_items;
  std::vector<std::size_t>().swap(tests);
  std::vector<std::vector<std::pair<int, int>>> found((items + detail::kParallelChunk - 1) / detail::kParallelChunk);
  // Per thread: the cached clusters, and one more for a pair whose two
  // clusters fall on the same entry.
  std::vector<std::unique_ptr<ClusterGeom[]>> caches(static_cast<std::size_t>(threads));
  detail::parallel_chunks(items, threads, {}, [&](std::size_t b, std::size_t e, int worker) {
    auto& out = found[b / detail::kParallelChunk];
    auto& cache = caches[static_cast<std::size_t>(worker)];
    if (!cache && !stored) cache = std::make_unique<ClusterGeom[]>(kCachedClusters + 1);
    const auto cached = [&](int cluster, ClusterGeom* other) -> ClusterGeom& {
      ClusterGeom* cg = &cache[static_cast<std::size_t>(cluster % kCachedClusters)];
      if (cg == other) cg = &cache[kCachedClusters];
      if (cg->cluster != cluster) cg->cluster = cluster, cg->made = 0;
      return *cg;
    };
    for (std::size_t w = b; w < e; ++w) {
      const bool self = w < nc;
      const int ca = self ? static_cast<int>(w) : cluster_pairs[w - nc].first;
      const int cb = self ? ca : cluster_pairs[w - nc].second;
      const ClusterBoxes& A = face_boxes[ca];
      const ClusterBoxes& B = face_boxes[cb];
      ClusterGeom* ga = stored ? nullptr : &cached(ca, nullptr);
      ClusterGeom* gb = stored || self ? ga : &cached(cb, ga);
      const auto geom = [&](ClusterGeom* cg, int cluster, int j) -> const FaceGeom& {
        if (stored) return l.geometry[static_cast<std::size_t>(cluster) * kCluster + j];
        if (!(cg->made >> j & 1)) make_geom(pts, l.corners[cluster * kCluster + j], cg->face[j]), cg->made |= 1u << j;
        return cg->face[j];
      };
      // Faces of A that reach into B's box, each against all of B at once.
      const unsigned reach = overlap_mask(cluster_boxes[cb].lo, cluster_boxes[cb].hi, A);
      for (int i = 0; i < kCluster; ++i) {
        if (!(reach >> i & 1)) continue;
        const float lo[3] = {A.lo[0][i], A.lo[1][i], A.lo[2][i]}, hi[3] = {A.hi[0][i], A.hi[1][i], A.hi[2][i]};
        unsigned m = overlap_mask(lo, hi, B);
        if (self) m &= ~((2u << i) - 1);  // pairs i < j only
        const int f = ca * kCluster + i;
        if (!m || degenerate[f]) continue;
        const FaceGeom& fg = geom(ga, ca, i);
        for (; m; m &= m - 1) {
          const int j = std::countr_zero(m), g = cb * kCluster + j;
          if (degenerate[g] || same_set(f, g)) continue;
          const FaceGeom& gg = geom(gb, cb, j);
          const auto &fc = l.corners[f], &gc = l.corners[g];
          if (!crossing(fc, gc, fg, gg)) continue;
          const int mf = l.face_of[f], mg = l.face_of[g];
          out.emplace_back(std::min(mf, mg), std::max(mf, mg));
        }
      }
    }
  });
  std::vector<std::pair<int, int>> all;
  for (auto& f : found) all.insert(all.end(), f.begin(), f.end());
  std::vector<std::vector<std::pair<int, int>>>().swap(found);
  std::size_t count = all.size();
  for (const auto& set : duplicate_sets)
    if (!degenerate[std::size_t(set.front())]) count += set.size() * (set.size() - 1) / 2;
  result.pairs = count;
  result.duplicate_faces = duplicate_faces;
  if (pairs) {
    // Every pair up to 2^24; beyond, each duplicate beside the first of its set.
    constexpr std::size_t kMaxListed = std::size_t{1} << 24;
    result.listed_all = count <= kMaxListed;
    const auto add = [&](int x, int y) {  // finder faces
      const int a = l.face_of[std::size_t(x)], b = l.face_of[std::size_t(y)];
      all.emplace_back(std::min(a, b), std::max(a, b));
    };
    for (const auto& set : duplicate_sets) {
      if (degenerate[std::size_t(set.front())]) continue;
      if (result.listed_all) {
        for (std::size_t i = 0; i < set.size(); ++i)
          for (std::size_t j = i + 1; j < set.size(); ++j) add(set[i], set[j]);
      } else {
        for (std::size_t j = 1; j < set.size(); ++j) add(set.front(), set[j]);
      }
    }
    std::sort(all.begin(), all.end());
    *pairs = std::move(all);
  }
  if (detail_out) *detail_out = result;
  return count;
}

namespace detail {

bool face_pair_beside(const std::array<int, 3>& fi, const std::array<int, 3>& gi, const Vec3* f, const Vec3* g) {
  return beside_plane(plane_of(f), fi, gi, g);
}

bool face_pair_crosses(const std::array<int, 3>& fi, const std::array<int, 3>& gi, const Vec3* f, const Vec3* g) {
  FaceGeom a, b;
  for (int k = 0; k < 3; ++k) a.p[k] = f[k], b.p[k] = g[k];
  a.plane = plane_of(a.p), b.plane = plane_of(b.p);
  return crossing(fi, gi, a, b);
}

}  // namespace detail

std::size_t count_self_intersections(const Mesh& mesh, std::vector<std::pair<int, int>>* pairs, int threads,
                                     SelfIntersectionCount* detail) {
  return SelfIntersectionFinder().count(mesh, pairs, threads, detail);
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
