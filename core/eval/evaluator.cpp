#include "core/evaluate.h"

#include "core/errors.h"
#include "core/parallel.h"
#include "core/volume.h"
#include "triangle_bvh.h"

#include <algorithm>
#include <cmath>
#include <limits>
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

// The angle between two (unnormalised) normals, radians; exact 0 for equal ones.
double angle(const Vec3& a, const Vec3& b) { return std::atan2(OpenMesh::cross(a, b).norm(), OpenMesh::dot(a, b)); }

}  // namespace

struct Evaluator::Impl {
  Mesh reference;
  std::vector<std::array<int, 3>> corners;
  std::unique_ptr<TriangleBvh> bvh;
  std::vector<Vec3> normals;  // per reference face, unnormalised
  std::vector<int> vf_begin, vf_faces;  // faces around each reference vertex
  double diagonal = 0;
  double volume = 0;

  const std::vector<Triangle>& tris() const { return bvh->triangles(); }

  // Squared distance of p (current vertex v) to the reference surface,
  // started from the faces around reference vertex v.
  double d2_from_vertex(const Vec3& p, int v) const {
    TriangleBvh::Hit start;
    for (int k = vf_begin[v]; k < vf_begin[v + 1]; ++k) {
      auto h = bvh->distance_to(p, vf_faces[k]);
      if (h.d2 < start.d2 || (h.d2 == start.d2 && h.face < start.face)) start = h;
    }
    return bvh->nearest(p, start).d2;
  }
};

Evaluator::Evaluator(const Mesh& reference, int threads) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  if (reference.n_faces() == 0) throw InvalidMesh("the reference mesh has no faces");
  m.reference = reference;
  m.corners = detail::face_corners(reference);
  m.bvh = std::make_unique<TriangleBvh>(detail::face_triangles(reference, m.corners), threads);
  m.normals.resize(m.corners.size());
  for (std::size_t f = 0; f < m.corners.size(); ++f) m.normals[f] = cross_normal(m.tris()[f]);
  const std::size_t nv = reference.n_vertices();
  m.vf_begin.assign(nv + 1, 0);
  for (const auto& c : m.corners)
    for (int v : c) ++m.vf_begin[v + 1];
  for (std::size_t v = 0; v < nv; ++v) m.vf_begin[v + 1] += m.vf_begin[v];
  m.vf_faces.resize(m.vf_begin[nv]);
  std::vector<int> fill(m.vf_begin.begin(), m.vf_begin.end() - 1);
  for (std::size_t f = 0; f < m.corners.size(); ++f)
    for (int v : m.corners[f]) m.vf_faces[fill[v]++] = static_cast<int>(f);
  m.diagonal = bbox_diagonal(reference);
  m.volume = signed_volume(reference).volume;
}

Evaluator::~Evaluator() = default;
Evaluator::Evaluator(Evaluator&&) noexcept = default;
Evaluator& Evaluator::operator=(Evaluator&&) noexcept = default;

const Mesh& Evaluator::reference() const { return impl_->reference; }
double Evaluator::reference_bbox_diagonal() const { return impl_->diagonal; }

bool Evaluator::same_connectivity(const Mesh& current) const {
  const Impl& m = *impl_;
  if (current.n_vertices() != m.reference.n_vertices() || current.n_faces() != m.reference.n_faces()) return false;
  for (auto f : current.faces()) {
    auto h = current.halfedge_handle(f);
    for (int k = 0; k < 3; ++k) {
      if (current.to_vertex_handle(h).idx() != m.corners[f.idx()][k]) return false;
      h = current.next_halfedge_handle(h);
    }
  }
  return true;
}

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
  r.same_connectivity = same_connectivity(current);
  r.theta_deg = r.ev = r.mean_vertex_distance = r.max_vertex_distance = r.volume_ratio = kNaN;
  r.surface_mean = r.hausdorff = kNaN;
  const Vec3* pts = current.points();
  const std::size_t nv = current.n_vertices(), nf = current.n_faces();

  std::vector<double> d2;  // current vertex -> reference surface, squared
  if (r.same_connectivity) {
    d2.assign(nv, 0);
    auto dist = partials(nv);
    parallel_chunks(nv, threads, {}, [&](std::size_t b, std::size_t e, int) {
      Partial& p = dist[b / kParallelChunk];
      for (std::size_t v = b; v < e; ++v) {
        if (m.vf_begin[v] == m.vf_begin[v + 1]) continue;  // unreferenced: never moved, never counted
        d2[v] = m.d2_from_vertex(pts[v], static_cast<int>(v));
        const double dv = (pts[v] - m.reference.point(m.reference.vertex_handle(static_cast<int>(v)))).norm();
        p.sum += dv;
        p.max = std::max(p.max, dv);
        ++p.count;
      }
    });
    Partial dv = combine(dist);
    r.mean_vertex_distance = dv.count ? dv.sum / static_cast<double>(dv.count) : 0;
    r.max_vertex_distance = dv.max;

    auto theta = partials(nf), ev = partials(nf);
    parallel_chunks(nf, threads, {}, [&](std::size_t b, std::size_t e, int) {
      Partial& t = theta[b / kParallelChunk];
      Partial& a = ev[b / kParallelChunk];
      for (std::size_t f = b; f < e; ++f) {
        const auto& c = m.corners[f];
        const Vec3 n = OpenMesh::cross(pts[c[1]] - pts[c[0]], pts[c[2]] - pts[c[0]]);
        const double area = 0.5 * n.norm();
        a.sum += area * (d2[c[0]] + d2[c[1]] + d2[c[2]]);
        a.max += area;  // the total area, summed in the same chunk order
        if (n.sqrnorm() == 0 || m.normals[f].sqrnorm() == 0) continue;
        t.sum += angle(n, m.normals[f]);
        ++t.count;
      }
    });
    Partial th = combine(theta);
    r.theta_deg = th.count ? th.sum / static_cast<double>(th.count) * kDeg : 0;
    double num = 0, area = 0;
    for (const auto& p : ev) num += p.sum, area += p.max;
    r.ev = area > 0 ? std::sqrt(num / (3 * area)) : 0;
    r.volume_ratio = m.volume != 0 ? signed_volume(current).volume / m.volume : 0;
  }

  const bool surface = options.surface_distance == SurfaceDistance::Always ||
                       (options.surface_distance == SurfaceDistance::Auto && !r.same_connectivity);
  if (surface && nf > 0 && m.diagonal > 0) {
    const auto corners = detail::face_corners(current);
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
    std::vector<Vec3> from_reference;
    for (std::size_t v = 0; v + 1 < m.vf_begin.size(); ++v)
      if (m.vf_begin[v] != m.vf_begin[v + 1]) from_reference.push_back(m.reference.point(m.reference.vertex_handle(static_cast<int>(v))));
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
  const auto corners = same ? m.corners : detail::face_corners(current);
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
      const Vec3& rn = m.normals[g];
      out[f] = (n.sqrnorm() == 0 || rn.sqrnorm() == 0) ? std::numeric_limits<float>::quiet_NaN()
                                                       : static_cast<float>(angle(n, rn) * kDeg);
    }
  });
  return out;
}

}  // namespace bmd
