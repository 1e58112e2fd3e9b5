#include "core/eval/evaluate.h"

#include "core/errors.h"
#include "core/parallel.h"
#include "core/topology.h"
#include "core/volume.h"
#include "angle.h"
#include "closest_point.h"
#include "triangle_bvh.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>

namespace bmd {
namespace {

using detail::kParallelChunk;
using detail::parallel_chunks;
using detail::Triangle;
using detail::TriangleBvh;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = 180.0 / M_PI;

// Sums kept per fixed chunk of indices and added in chunk order, so a total
// has the same bits for any thread count.
struct Partial {
  double sum = 0, max = 0;
  std::size_t count = 0;
};
Partial combine(const std::vector<Partial>& parts) {
  Partial t;
  for (const auto& p : parts) {
    t.sum += p.sum;
    t.max = std::max(t.max, p.max);
    t.count += p.count;
  }
  return t;
}
std::vector<Partial> partials(std::size_t n) { return std::vector<Partial>((n + kParallelChunk - 1) / kParallelChunk); }

Vec3 cross_normal(const Triangle& t) { return OpenMesh::cross(t.p[1] - t.p[0], t.p[2] - t.p[0]); }


}  // namespace

struct Evaluator::Impl {
  Mesh reference;
  std::vector<std::array<int, 3>> corners;  // per reference face, in the mesh's order
  // The BVH holds the faces sorted along the vertices' Morton curve, so that
  // a vertex's ring and the leaves a query visits sit close in memory (the
  // passes are bound by fetching triangles). BVH face k is reference face
  // bvh_face[k]; ring_faces and bvh_corners use the BVH's numbering.
  std::unique_ptr<TriangleBvh> bvh;
  std::vector<int> bvh_face;
  std::vector<std::array<int, 3>> bvh_corners;
  std::vector<Vec3> normals;  // per reference face (mesh order), unnormalised
  double diagonal = 0;
  double volume = 0;
  std::vector<std::vector<int>> loops;  // the reference's boundary loops, which signed_volume closes

  const std::vector<Triangle>& tris() const { return bvh->triangles(); }

  // The per-vertex passes run along a Morton curve of the reference's
  // vertices (rank r is vertex order[r]), so consecutive
  // queries share rings and BVH nodes in cache. What those passes read per
  // vertex is stored by rank too: read by mesh index from a Morton walk, each
  // of these arrays missed the cache once per vertex, and those misses were
  // most of the pass.
  std::vector<int> order;
  std::vector<int> ring_begin, ring_faces;  // per rank: the faces around it (BVH numbering)
  std::vector<Vec3> ref_by_rank;            // the reference's positions, by rank
  // Per rank: the reference vertex's distance to the nearest face not around
  // it (model units; infinity when every face is around it). A current vertex
  // within that of its reference position has its nearest face among the ring
  // whenever the ring's best distance plus the displacement stays below it
  // (triangle inequality), which spares the BVH for nearly every vertex.
  // Stored as floats rounded down: a bound only has to stay a bound.
  std::vector<float> clearance;
  // Noise moves a vertex mostly along its normal, which the bound above
  // charges in full although it barely brings the vertex nearer the faces
  // beyond its ring. So each vertex also keeps the clearance of two points
  // lifted off it along its normal, v +- lift (|lift| = half its clearance;
  // float, exact as stored): any point a bounds dist(p, not-ring) from below
  // by clearance(a) - |p - a|, and a lifted point near p makes that tight.
  std::vector<std::array<float, 3>> lift;
  std::vector<std::array<float, 2>> lifted_clearance;  // at v + lift, v - lift; rounded down
  double scale = 0;  // largest |coordinate| of the reference, model units

  // Whether a ring distance of `ring` (slack included) is proven smaller than
  // p's distance to every face not around the vertex of rank r.
  bool lifted_proof(const Vec3& p, std::size_t r, double ring) const {
    const Vec3 l(lift[r][0], lift[r][1], lift[r][2]);
    const Vec3 d = p - ref_by_rank[r];
    const int side = OpenMesh::dot(d, l) >= 0 ? 0 : 1;  // the nearer lifted point
    return ring < lifted_clearance[r][side] - (side == 0 ? d - l : d + l).norm();
  }

  // Per-call scratch, kept between calls (a pool: calls may overlap).
  struct Scratch {
    std::vector<double> d2, dv;
  };
  mutable std::mutex pool_mutex;
  mutable std::vector<std::unique_ptr<Scratch>> pool;
  class Buffers {
   public:
    explicit Buffers(const Impl& m) : m_(m) {
      std::lock_guard lock(m.pool_mutex);
      if (!m.pool.empty()) s_ = std::move(m.pool.back()), m.pool.pop_back();
      else s_ = std::make_unique<Scratch>();
    }
    ~Buffers() {
      std::lock_guard lock(m_.pool_mutex);
      m_.pool.push_back(std::move(s_));
    }
    Buffers(const Buffers&) = delete;
    Buffers& operator=(const Buffers&) = delete;
    Scratch* operator->() const { return s_.get(); }

   private:
    const Impl& m_;
    std::unique_ptr<Scratch> s_;
  };

  // Squared distance of p (the current position of the vertex of rank r, at
  // distance dv from its reference position) to the reference surface.
  double d2_from_vertex(const Vec3& p, std::size_t r, double dv) const {
    TriangleBvh::Hit start;
    const auto& t = tris();
    for (int k = ring_begin[r]; k < ring_begin[r + 1]; ++k) {
      const int f = ring_faces[k];
      // The distance to the face's plane bounds the distance to the face
      // (it spares the full computation for about a fifth of ring faces).
      const double plane = OpenMesh::dot(bvh->unit_normal(f), p - t[f].p[0]);
      if (plane * plane > start.d2) continue;
      const TriangleBvh::Hit h{detail::point_triangle_distance2(p, t[f].p[0], t[f].p[1], t[f].p[2]), f};
      if (h.d2 < start.d2 || (h.d2 == start.d2 && h.face < start.face)) start = h;
    }
    // Slack for the rounding of the computed distances, which are exact to a
    // few ulps of the coordinates: 1e-9 of them is millions of ulps.
    const double tol = 1e-9 * (scale + std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2])}));
    if (std::sqrt(start.d2) + dv + tol < clearance[r]) return start.d2;
    if (lifted_proof(p, r, std::sqrt(start.d2) + tol)) return start.d2;
    return bvh->nearest(p, start).d2;
  }

  bool same_connectivity(const Mesh& current, int threads) const {
    if (current.n_vertices() != reference.n_vertices() || current.n_faces() != reference.n_faces()) return false;
    std::atomic<bool> same{true};
    parallel_chunks(corners.size(), detail::resolve_threads(threads), {}, [&](std::size_t b, std::size_t e, int) {
      for (std::size_t f = b; f < e && same.load(std::memory_order_relaxed); ++f) {
        auto h = current.halfedge_handle(Mesh::FaceHandle(static_cast<int>(f)));
        for (int k = 0; k < 3; ++k) {
          if (current.to_vertex_handle(h).idx() != corners[f][k]) same = false;
          h = current.next_halfedge_handle(h);
        }
      }
    });
    return same;
  }

  // rank[v]: the rank of reference vertex v (order inverted).
  void compute_clearance(const std::vector<int>& rank, int threads) {
    const std::size_t nv = order.size();
    clearance.assign(nv, std::numeric_limits<float>::infinity());
    lift.assign(nv, {0, 0, 0});
    lifted_clearance.assign(nv, {0, 0});  // proves nothing
    parallel_chunks(nv, threads, {}, [&](std::size_t b, std::size_t e, int) {
      for (std::size_t r = b; r < e; ++r) {
        const int* ring = ring_faces.data() + ring_begin[r];
        const int n = ring_begin[r + 1] - ring_begin[r];
        if (n == 0) continue;
        auto around = [&](int f) { return std::find(ring, ring + n, f) != ring + n; };
        // Start from the next ring out (faces at the ring's other corners) so
        // that the search prunes from its first node.
        TriangleBvh::Hit start;
        for (int k = 0; k < n; ++k)
          for (int u : bvh_corners[ring[k]]) {
            const std::size_t ru = static_cast<std::size_t>(rank[u]);
            if (ru == r) continue;
            for (int j = ring_begin[ru]; j < ring_begin[ru + 1]; ++j) {
              const int g = ring_faces[j];
              if (around(g)) continue;
              auto h = bvh->distance_to(ref_by_rank[r], g);
              if (h.d2 < start.d2) start = h;
            }
          }
        const auto hit = bvh->nearest_excluding(ref_by_rank[r], start, ring, n);
        if (hit.face < 0) continue;
        const double c = std::sqrt(hit.d2);
        clearance[r] = detail::round_down(c);
        Vec3 normal(0, 0, 0);  // area-weighted, of the reference ring
        for (int k = 0; k < n; ++k) normal += cross_normal(tris()[ring[k]]);
        const double len = normal.norm();
        if (!(len > 0) || !std::isfinite(len)) continue;
        const Vec3 l = normal * (0.5 * c / len);
        lift[r] = {static_cast<float>(l[0]), static_cast<float>(l[1]), static_cast<float>(l[2])};
        const Vec3 lf(lift[r][0], lift[r][1], lift[r][2]);
        for (int side = 0; side < 2; ++side) {
          const Vec3 a = side == 0 ? ref_by_rank[r] + lf : ref_by_rank[r] - lf;
          const auto h = bvh->nearest_excluding(a, bvh->distance_to(a, hit.face), ring, n);
          lifted_clearance[r][side] = detail::round_down(std::sqrt(h.d2));
        }
      }
    });
  }
};

Evaluator::Evaluator(const Mesh& reference, int threads) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  if (reference.n_faces() == 0) throw InvalidMesh("the reference mesh has no faces");
  m.reference = reference;
  m.corners = detail::face_corners(reference, threads);
  const std::size_t nv = reference.n_vertices(), nf = m.corners.size();
  m.order = morton_order(reference);
  m.bvh_face = detail::faces_along_curve(reference, m.corners);
  m.bvh_corners.resize(nf);
  for (std::size_t k = 0; k < nf; ++k) m.bvh_corners[k] = m.corners[m.bvh_face[k]];
  m.bvh = std::make_unique<TriangleBvh>(detail::face_triangles(reference, m.bvh_corners), threads);
  m.normals.resize(nf);
  for (std::size_t k = 0; k < nf; ++k) m.normals[m.bvh_face[k]] = cross_normal(m.tris()[k]);
  std::vector<int> rank(nv);  // only while building: the passes walk by rank
  for (std::size_t r = 0; r < nv; ++r) rank[m.order[r]] = static_cast<int>(r);
  m.ref_by_rank.resize(nv);
  const Vec3* ref = reference.points();
  for (std::size_t r = 0; r < nv; ++r) m.ref_by_rank[r] = ref[m.order[r]];
  m.ring_begin.assign(nv + 1, 0);
  for (const auto& c : m.corners)
    for (int v : c) ++m.ring_begin[rank[v] + 1];
  for (std::size_t r = 0; r < nv; ++r) m.ring_begin[r + 1] += m.ring_begin[r];
  m.ring_faces.resize(m.ring_begin[nv]);
  std::vector<int> fill(m.ring_begin.begin(), m.ring_begin.end() - 1);
  for (std::size_t k = 0; k < nf; ++k)
    for (int v : m.bvh_corners[k]) m.ring_faces[fill[rank[v]]++] = static_cast<int>(k);
  for (auto v : reference.vertices())
    for (int k = 0; k < 3; ++k) m.scale = std::max(m.scale, std::abs(reference.point(v)[k]));
  m.compute_clearance(rank, detail::resolve_threads(threads));
  m.diagonal = bbox_diagonal(reference);
  const auto vol = signed_volume(reference);
  m.volume = vol.volume;
  m.loops = boundary_loops(reference);
}

Evaluator::~Evaluator() = default;
Evaluator::Evaluator(Evaluator&&) noexcept = default;
Evaluator& Evaluator::operator=(Evaluator&&) noexcept = default;

const Mesh& Evaluator::reference() const { return impl_->reference; }
double Evaluator::reference_bbox_diagonal() const { return impl_->diagonal; }

bool Evaluator::same_connectivity(const Mesh& current) const { return impl_->same_connectivity(current, 0); }

std::string Evaluator::units_warning(const Mesh& current) const {
  const double a = bbox_diagonal(current), b = impl_->diagonal;
  if (!(a > 10 * b) && !(b > 10 * a)) return {};
  std::ostringstream s;
  s << "the bounding boxes differ by more than 10x (diagonal " << a << " against the reference's " << b
    << "): the meshes may be in different units";
  return s.str();
}

std::vector<double> Evaluator::distances_to_reference(const std::vector<Vec3>& points, int threads) const {
  std::vector<double> d(points.size());
  const TriangleBvh& bvh = *impl_->bvh;
  parallel_chunks(points.size(), detail::resolve_threads(threads), {}, [&](std::size_t b, std::size_t e, int) {
    TriangleBvh::Hit last;
    for (std::size_t i = b; i < e; ++i) {
      // Neighbouring points are usually near the same face: start from the last one.
      TriangleBvh::Hit start = last.face >= 0 ? bvh.distance_to(points[i], last.face) : TriangleBvh::Hit{};
      last = bvh.nearest(points[i], start);
      d[i] = std::sqrt(last.d2);
    }
  });
  return d;
}

ReferenceMetrics Evaluator::evaluate(const Mesh& current, const EvalOptions& options) const {
  const Impl& m = *impl_;
  const int threads = detail::resolve_threads(options.threads);
  ReferenceMetrics r;
  r.same_connectivity = m.same_connectivity(current, threads);
  r.theta_deg = r.ev = r.mean_vertex_distance = r.max_vertex_distance = r.volume_ratio = kNaN;
  r.surface_mean = r.hausdorff = kNaN;
  const Vec3* pts = current.points();
  const std::size_t nv = current.n_vertices(), nf = current.n_faces();

  // The per-call arrays come from a pool: fresh pages cost more to fault in
  // on first touch than this pass takes to fill them.
  Impl::Buffers buffers(m);
  std::vector<double>& d2 = buffers->d2;  // by mesh vertex: current vertex -> reference surface, squared
  if (r.same_connectivity) {
    d2.assign(nv, 0);
    std::vector<double>& dvs = buffers->dv;  // by rank: |current - reference|
    dvs.assign(nv, 0);
    parallel_chunks(nv, threads, {}, [&](std::size_t b, std::size_t e, int) {
      for (std::size_t i = b; i < e; ++i) {
        // The current positions are the one per-vertex array not by rank.
        if (i + 8 < e) __builtin_prefetch(&pts[m.order[i + 8]]);
        if (m.ring_begin[i] == m.ring_begin[i + 1]) continue;  // unreferenced: never moved, never counted
        const int v = m.order[i];
        dvs[i] = (pts[v] - m.ref_by_rank[i]).norm();
        d2[v] = m.d2_from_vertex(pts[v], i, dvs[i]);
      }
    });
    auto dist = partials(nv);
    parallel_chunks(nv, threads, {}, [&](std::size_t b, std::size_t e, int) {
      Partial p;  // local, stored once: neighbouring chunks share cache lines
      for (std::size_t i = b; i < e; ++i) {
        if (m.ring_begin[i] == m.ring_begin[i + 1]) continue;
        p.sum += dvs[i];
        p.max = std::max(p.max, dvs[i]);
        ++p.count;
      }
      dist[b / kParallelChunk] = p;
    });
    Partial dv = combine(dist);
    r.mean_vertex_distance = dv.count ? dv.sum / static_cast<double>(dv.count) : 0;
    r.max_vertex_distance = dv.max;

    // The volume as signed_volume sums it (tetrahedra from the vertex
    // centroid, boundary loops closed by fans), the faces in chunks so that
    // they run in parallel; the same connectivity has the reference's loops.
    const Vec3 o = vertex_centroid(current);
    auto theta = partials(nf), ev = partials(nf), six_v = partials(nf);
    parallel_chunks(nf, threads, {}, [&](std::size_t b, std::size_t e, int) {
      // Summed in locals and stored once per chunk: the chunks' partials sit
      // side by side, and two threads adding into one cache line made this
      // pass slower on two threads than on one.
      Partial t, a, six;
      for (std::size_t f = b; f < e; ++f) {
        const auto& c = m.corners[f];
        const Vec3 n = OpenMesh::cross(pts[c[1]] - pts[c[0]], pts[c[2]] - pts[c[0]]);
        const double area = 0.5 * n.norm();
        a.sum += area * (d2[c[0]] + d2[c[1]] + d2[c[2]]);
        six.sum += OpenMesh::dot(pts[c[0]] - o, OpenMesh::cross(pts[c[1]] - o, pts[c[2]] - o));
        a.max += area;  // the total area, summed in the same chunk order
        if (m.normals[f].sqrnorm() == 0) continue;  // no reference normal: nothing to compare
        // A face the result collapsed has no normal: it scores the angle of
        // no information, 90 degrees, so that a collapse never looks perfect.
        t.sum += n.sqrnorm() == 0 ? 0.5 * M_PI : detail::angle_between(n, m.normals[f]);
        t.max += n.sqrnorm() == 0 ? 1 : 0;  // the collapsed faces, counted in the same chunk order
        ++t.count;
      }
      theta[b / kParallelChunk] = t, ev[b / kParallelChunk] = a, six_v[b / kParallelChunk] = six;
    });
    Partial th = combine(theta);
    r.theta_deg = th.count ? th.sum / static_cast<double>(th.count) * kDeg : 0;
    r.degenerate_faces = 0;
    for (const auto& p : theta) r.degenerate_faces += std::size_t(p.max);
    double num = 0, area = 0;
    for (const auto& p : ev) num += p.sum, area += p.max;
    // No area at all (every face collapsed): Ev has nothing to weigh by.
    r.ev = area > 0 ? std::sqrt(num / (3 * area)) : kNaN;
    double six = combine(six_v).sum;
    for (const auto& loop : m.loops) {
      Vec3 lc(0, 0, 0);
      for (int v : loop) lc += pts[v];
      lc = lc / static_cast<double>(loop.size()) - o;
      for (std::size_t i = 0; i < loop.size(); ++i)
        six += OpenMesh::dot(pts[loop[(i + loop.size() - 1) % loop.size()]] - o, OpenMesh::cross(pts[loop[i]] - o, lc));
    }
    const double volume = six / 6.0;
    r.volume_ratio = m.volume != 0 ? volume / m.volume : 0;
  }

  const bool surface = options.surface_distance == SurfaceDistance::Always ||
                       (options.surface_distance == SurfaceDistance::Auto && !r.same_connectivity);
  if (surface && nf > 0 && m.diagonal > 0) {
    const auto corners = detail::face_corners(current, threads);
    std::vector<char> used(nv, 0);
    for (const auto& c : corners)
      for (int v : c) used[v] = 1;
    std::vector<Vec3> from_current;
    for (std::size_t v = 0; v < nv; ++v)
      if (used[v]) from_current.push_back(pts[v]);
    std::vector<double> da;
    if (r.same_connectivity) {
      for (std::size_t v = 0; v < nv; ++v)
        if (used[v]) da.push_back(std::sqrt(d2[v]));
    } else {
      da = distances_to_reference(from_current, threads);
    }
    // The other way: reference vertices against the current surface.
    TriangleBvh current_bvh(detail::face_triangles(current, corners), threads);
    std::vector<Vec3> from_reference;  // along the Morton curve: neighbouring queries share BVH nodes
    for (std::size_t r = 0; r < m.ref_by_rank.size(); ++r)
      if (m.ring_begin[r] != m.ring_begin[r + 1]) from_reference.push_back(m.ref_by_rank[r]);
    std::vector<double> db(from_reference.size());
    parallel_chunks(from_reference.size(), threads, {}, [&](std::size_t b, std::size_t e, int) {
      TriangleBvh::Hit last;
      for (std::size_t i = b; i < e; ++i) {
        auto start = last.face >= 0 ? current_bvh.distance_to(from_reference[i], last.face) : TriangleBvh::Hit{};
        last = current_bvh.nearest(from_reference[i], start);
        db[i] = std::sqrt(last.d2);
      }
    });
    auto one_sided = [&](const std::vector<double>& d) {
      auto parts = partials(d.size());
      for (std::size_t i = 0; i < d.size(); ++i) {
        Partial& p = parts[i / kParallelChunk];
        p.sum += d[i];
        p.max = std::max(p.max, d[i]);
        ++p.count;
      }
      return combine(parts);
    };
    Partial a = one_sided(da), b = one_sided(db);
    if (a.count && b.count) {
      r.surface_mean = 0.5 * (a.sum / static_cast<double>(a.count) + b.sum / static_cast<double>(b.count)) / m.diagonal;
      r.hausdorff = std::max(a.max, b.max) / m.diagonal;
    }
  }
  return r;
}

std::vector<float> Evaluator::face_normal_error_deg(const Mesh& current, int threads) const {
  const Impl& m = *impl_;
  const bool same = same_connectivity(current);
  const auto corners = same ? m.corners : detail::face_corners(current, threads);
  const Vec3* pts = current.points();
  std::vector<float> out(corners.size());
  parallel_chunks(corners.size(), detail::resolve_threads(threads), {}, [&](std::size_t b, std::size_t e, int) {
    TriangleBvh::Hit last;
    for (std::size_t f = b; f < e; ++f) {
      const auto& c = corners[f];
      const Vec3 n = OpenMesh::cross(pts[c[1]] - pts[c[0]], pts[c[2]] - pts[c[0]]);
      int g = static_cast<int>(f);
      if (!same) {
        const Vec3 centroid = (pts[c[0]] + pts[c[1]] + pts[c[2]]) / 3.0;
        auto start = last.face >= 0 ? m.bvh->distance_to(centroid, last.face) : TriangleBvh::Hit{};
        last = m.bvh->nearest(centroid, start);
        g = last.face;
      }
      const Vec3& rn = m.normals[same ? g : m.bvh_face[g]];
      out[f] = (n.sqrnorm() == 0 || rn.sqrnorm() == 0) ? std::numeric_limits<float>::quiet_NaN()
                                                       : static_cast<float>(detail::angle_between(n, rn) * kDeg);
    }
  });
  return out;
}

void require_same_connectivity(const Mesh& result, const Mesh& reference) {
  if (result.n_vertices() != reference.n_vertices() || result.n_faces() != reference.n_faces())
    throw InvalidMesh("meshes differ in size: result has " + std::to_string(result.n_vertices()) + " vertices / " +
                      std::to_string(result.n_faces()) + " faces, reference has " +
                      std::to_string(reference.n_vertices()) + " / " + std::to_string(reference.n_faces()));
  for (auto f : result.faces()) {
    auto rv = result.cfv_begin(f);
    auto cv = reference.cfv_begin(reference.face_handle(f.idx()));
    for (; rv.is_valid() && cv.is_valid(); ++rv, ++cv)
      if (rv->idx() != cv->idx())
        throw InvalidMesh("meshes differ in connectivity: face " + std::to_string(f.idx()) +
                          " has other vertices in the reference");
  }
}

}  // namespace bmd
