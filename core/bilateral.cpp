#include "bilateral.h"

#include "errors.h"
#include "parallel.h"
#include "volume.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <immintrin.h>
#include <limits>
#include <thread>
#include <type_traits>
#include <unordered_map>

namespace bmd {
namespace {

using detail::parallel_chunks;
using detail::resolve_threads;


// e^x for x <= 0, to about 1e-15 relative: range reduction x = k ln2 + r with
// |r| <= ln2/2 and a degree-12 Taylor polynomial; arguments below -700
// (e^-700 < 1e-304) give exactly 0. Branch-free so loops over it vectorise,
// and the vector and scalar clones of its callers compute the same bits.
__attribute__((always_inline)) inline double exp_nonpositive(double x0) {
  constexpr double log2e = 1.4426950408889634074;
  constexpr double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10;
  constexpr double shifter = 0x1.8p52;  // adding it rounds to an integer held in the low mantissa bits
  const double x = x0 < -700.0 ? -700.0 : x0;
  const double t = x * log2e + shifter;
  const double k = t - shifter;
  const double r = (x - k * ln2_hi) - k * ln2_lo;
  // Taylor coefficients 1/k!, evaluated by Estrin's scheme: a shallow tree
  // instead of one long chain of dependent operations.
  const double r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
  const double a01 = 1.0 + r, a23 = 0.5 + r * (1.0 / 6.0), a45 = 1.0 / 24.0 + r * (1.0 / 120.0),
               a67 = 1.0 / 720.0 + r * (1.0 / 5040.0), a89 = 1.0 / 40320.0 + r * (1.0 / 362880.0),
               a1011 = 1.0 / 3628800.0 + r * (1.0 / 39916800.0);
  const double b0 = a01 + r2 * a23, b1 = a45 + r2 * a67, b2 = a89 + r2 * a1011;
  const double c0 = b0 + r4 * b1, c1 = b2 + r4 * (1.0 / 479001600.0);
  const double p = c0 + r8 * c1;
  const std::uint64_t bits = (std::bit_cast<std::uint64_t>(t) + 1023) << 52;
  const double v = p * std::bit_cast<double>(bits);
  return x0 < -700.0 ? 0.0 : v;
}

// 2^k for k in [-1022, 1023], exactly.
inline double pow2(int k) { return std::bit_cast<double>(static_cast<std::uint64_t>(k + 1023) << 52); }

// Order-free sums (below) from the maximum |term|'s bits: the scale 2^s that
// puts every term on an integer grid of spacing 2^-49 of the maximum or finer
// (coarser only past 4096 terms, so that n terms fit an int64).
inline void grid_scale(std::int64_t max_bits, int n, int& s) {
  int e = static_cast<int>(max_bits >> 52) - 1022;  // max |x| < 2^e
  if (max_bits < 0x0010000000000000ll) std::frexp(std::bit_cast<double>(max_bits), &e);  // subnormal
  s = std::min(50, 62 - static_cast<int>(std::bit_width(static_cast<unsigned>(n)))) - e;
}
// Sum of x[0..n) on the grid of scale 2^s (|x| 2^s < 2^51): each term rounded
// to an integer, the integers added exactly.
inline std::int64_t grid_sum(const double* x, int n, int s) {
  const double f = pow2(s / 2), g = pow2(s - s / 2);  // 2^s as two finite factors
  constexpr double shifter = 0x1.8p52;               // bits(y + shifter) - bits(shifter) = round(y)
  constexpr std::int64_t shifter_bits = std::bit_cast<std::int64_t>(shifter);
  std::int64_t acc = 0;
  for (int i = 0; i < n; ++i) acc += std::bit_cast<std::int64_t>((x[i] * f) * g + shifter) - shifter_bits;
  return acc;
}
inline double from_grid(std::int64_t acc, int s) {
  return (-s >= -1022 && -s <= 1023) ? static_cast<double>(acc) * pow2(-s) : std::ldexp(static_cast<double>(acc), -s);
}

// The common case of the sums below in one pass: w <= 1 and |w h| <= |h| < rho
// < 2^(rho_exp - 1), so fixed grids of 2^-50 and 2^(rho_exp - 50) hold every
// term; valid when the largest weight is at least 2^-4 (then the grid of w is
// 2^-46 of it or finer) and there are fewer than 4096 terms.
constexpr double kFastMinWeight = 0x1p-4;
inline bool fast_grid_ok(int n, int rho_exp) { return n < 4096 && rho_exp > -970 && rho_exp < 970; }

// For the neighbours k < n (arrays padded to `padded`, a multiple of 8, with
// finite values): w_k = exp(-t2_k a - h_k^2 b), and the sums of w_k h_k
// and of w_k in a way that does not depend on the order of the neighbours: each
// term is rounded to one fixed-point grid and the integers are added exactly.
// The grids are fixed (above) when the weights allow, otherwise set by each
// sum's largest |term| (a second pass). A vertex's neighbours come in one order
// from a cached list and in another from a fresh search; the step must not
// depend on which. NaN if a term is not finite. rho < 2^(rho_exp - 1). Integer
// and exact IEEE operations only, so the AVX-512, AVX2 and default clones give
// the same bits.
__attribute__((target_clones("avx512f", "avx2", "default"))) void weighted_sums(
    const double* t2, const double* h, int n, int padded, double a, double b, int rho_exp, double* w, double* wh,
    double* sum_wh, double* sum_w) {
  constexpr double shifter = 0x1.8p52;  // bits(y + shifter) - bits(shifter) = round(y) for |y| < 2^51
  constexpr std::int64_t shifter_bits = std::bit_cast<std::int64_t>(shifter);
  const bool fast = fast_grid_ok(n, rho_exp);
  const double fw = 0x1p50, fwh = fast ? pow2(50 - rho_exp) : 0.0;
  std::uint64_t aw = 0, awh = 0;  // unsigned: wraps harmlessly if a term is not finite
  constexpr std::uint64_t abs_mask = 0x7FFFFFFFFFFFFFFFull;
  // Bits of max |w h| and max w; for non-negative doubles the integer order of
  // the bits is the value order (signed: AVX2 compares signed 64-bit lanes).
  std::int64_t m1 = 0, m2 = 0;
  padded &= ~7;  // [n, padded): padding to whole vectors, weight 0
  for (int i = 0; i < padded; ++i) {
    const double wi = i < n ? exp_nonpositive(-t2[i] * a - h[i] * h[i] * b) : 0.0;
    const double whi = wi * h[i];
    w[i] = wi;
    wh[i] = whi;
    const std::int64_t b1 = static_cast<std::int64_t>(std::bit_cast<std::uint64_t>(whi) & abs_mask);
    const std::int64_t b2 = static_cast<std::int64_t>(std::bit_cast<std::uint64_t>(wi) & abs_mask);
    m1 = b1 > m1 ? b1 : m1;
    m2 = b2 > m2 ? b2 : m2;
    aw += static_cast<std::uint64_t>(std::bit_cast<std::int64_t>(wi * fw + shifter) - shifter_bits);
    awh += static_cast<std::uint64_t>(std::bit_cast<std::int64_t>(whi * fwh + shifter) - shifter_bits);
  }
  constexpr std::int64_t inf_bits = 0x7FF0000000000000ll;
  if (m1 >= inf_bits || m2 >= inf_bits) {
    *sum_wh = *sum_w = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  if (fast && m2 >= std::bit_cast<std::int64_t>(kFastMinWeight)) {
    *sum_w = static_cast<double>(static_cast<std::int64_t>(aw)) * 0x1p-50;
    *sum_wh = static_cast<double>(static_cast<std::int64_t>(awh)) * pow2(rho_exp - 50);
    return;
  }
  int s1 = 0, s2 = 0;
  grid_scale(m1, n, s1);
  grid_scale(m2, n, s2);
  *sum_wh = m1 ? from_grid(grid_sum(wh, padded, s1), s1) : 0.0;
  *sum_w = m2 ? from_grid(grid_sum(w, padded, s2), s2) : 0.0;
}

__attribute__((target("avx512f"), always_inline)) inline __m512d splat(double v) { return _mm512_set1_pd(v); }

// weighted_sums with AVX-512 intrinsics: the same lane-wise operations in the
// same order (so the same bits), without the compiler's loop overheads, which
// dominate at a typical 16-24 neighbours.
__attribute__((target("avx512f"))) void weighted_sums_avx512(const double* t2, const double* h, int n, int padded,
                                                           double a, double b, int rho_exp, double* w, double* wh,
                                                           double* sum_wh, double* sum_w) {
  const bool fast = fast_grid_ok(n, rho_exp);
  const __m512d fw = _mm512_set1_pd(0x1p50), fwh = _mm512_set1_pd(fast ? pow2(50 - rho_exp) : 0.0);
  const __m512i sbits = _mm512_set1_epi64(std::bit_cast<std::int64_t>(0x1.8p52));
  __m512i aw = _mm512_setzero_si512(), awh = _mm512_setzero_si512();
  const __m512d va = _mm512_set1_pd(a), vb = _mm512_set1_pd(b), lim = _mm512_set1_pd(-700.0);
  const __m512d log2e = _mm512_set1_pd(1.4426950408889634074), shifter = _mm512_set1_pd(0x1.8p52);
  const __m512d ln2_hi = _mm512_set1_pd(6.93147180369123816490e-01);
  const __m512d ln2_lo = _mm512_set1_pd(1.90821492927058770002e-10);
  const __m512i abs_mask = _mm512_set1_epi64(0x7FFFFFFFFFFFFFFFll), bias = _mm512_set1_epi64(1023);
  const __m512i sign = _mm512_set1_epi64(static_cast<long long>(0x8000000000000000ull));
  __m512i m1 = _mm512_setzero_si512(), m2 = _mm512_setzero_si512();
  padded &= ~7;
  for (int i = 0; i < padded; i += 8) {
    const __m512d t = _mm512_loadu_pd(t2 + i), hh = _mm512_loadu_pd(h + i);
    const __m512d neg_t = _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(t), sign));  // exactly -t
    const __m512d x0 = _mm512_sub_pd(_mm512_mul_pd(neg_t, va),
                                     _mm512_mul_pd(_mm512_mul_pd(hh, hh), vb));
    const __mmask8 low = _mm512_cmp_pd_mask(x0, lim, _CMP_LT_OQ);
    const __m512d x = _mm512_mask_blend_pd(low, x0, lim);
    const __m512d tt = _mm512_add_pd(_mm512_mul_pd(x, log2e), shifter);
    const __m512d k = _mm512_sub_pd(tt, shifter);
    const __m512d r = _mm512_sub_pd(_mm512_sub_pd(x, _mm512_mul_pd(k, ln2_hi)), _mm512_mul_pd(k, ln2_lo));
    const __m512d r2 = _mm512_mul_pd(r, r), r4 = _mm512_mul_pd(r2, r2), r8 = _mm512_mul_pd(r4, r4);
    const __m512d a01 = _mm512_add_pd(splat(1.0), r);
    const __m512d a23 = _mm512_add_pd(splat(0.5), _mm512_mul_pd(r, splat(1.0 / 6.0)));
    const __m512d a45 = _mm512_add_pd(splat(1.0 / 24.0), _mm512_mul_pd(r, splat(1.0 / 120.0)));
    const __m512d a67 = _mm512_add_pd(splat(1.0 / 720.0), _mm512_mul_pd(r, splat(1.0 / 5040.0)));
    const __m512d a89 = _mm512_add_pd(splat(1.0 / 40320.0), _mm512_mul_pd(r, splat(1.0 / 362880.0)));
    const __m512d a1011 = _mm512_add_pd(splat(1.0 / 3628800.0), _mm512_mul_pd(r, splat(1.0 / 39916800.0)));
    const __m512d b0 = _mm512_add_pd(a01, _mm512_mul_pd(r2, a23)), b1 = _mm512_add_pd(a45, _mm512_mul_pd(r2, a67)),
                  b2 = _mm512_add_pd(a89, _mm512_mul_pd(r2, a1011));
    const __m512d c0 = _mm512_add_pd(b0, _mm512_mul_pd(r4, b1)),
                  c1 = _mm512_add_pd(b2, _mm512_mul_pd(r4, splat(1.0 / 479001600.0)));
    const __m512d p = _mm512_add_pd(c0, _mm512_mul_pd(r8, c1));
    const __m512i scale = _mm512_maskz_slli_epi64(0xFF, _mm512_add_epi64(_mm512_castpd_si512(tt), bias), 52);
    const __m512d v = _mm512_mul_pd(p, _mm512_castsi512_pd(scale));
    // Lanes past n (padding) and arguments below -700 weigh exactly 0.
    const __mmask8 valid = static_cast<__mmask8>(n - i >= 8 ? 0xFF : (n > i ? (1u << (n - i)) - 1 : 0));
    const __m512d wi = _mm512_maskz_mov_pd(static_cast<__mmask8>(valid & ~low), v);
    const __m512d whi = _mm512_mul_pd(wi, hh);
    _mm512_storeu_pd(w + i, wi);
    _mm512_storeu_pd(wh + i, whi);
    m1 = _mm512_maskz_max_epi64(0xFF, m1, _mm512_and_si512(_mm512_castpd_si512(whi), abs_mask));
    m2 = _mm512_maskz_max_epi64(0xFF, m2, _mm512_and_si512(_mm512_castpd_si512(wi), abs_mask));
    aw = _mm512_add_epi64(aw, _mm512_sub_epi64(_mm512_castpd_si512(_mm512_add_pd(_mm512_mul_pd(wi, fw), shifter)), sbits));
    awh = _mm512_add_epi64(awh,
                           _mm512_sub_epi64(_mm512_castpd_si512(_mm512_add_pd(_mm512_mul_pd(whi, fwh), shifter)), sbits));
  }
  // Horizontal reductions through memory (GCC 12's reduce intrinsics warn).
  alignas(64) std::int64_t lanes1[8], lanes2[8];
  _mm512_store_si512(lanes1, m1);
  _mm512_store_si512(lanes2, m2);
  std::int64_t mx1 = 0, mx2 = 0;
  for (int l = 0; l < 8; ++l) mx1 = std::max(mx1, lanes1[l]), mx2 = std::max(mx2, lanes2[l]);
  constexpr std::int64_t inf_bits = 0x7FF0000000000000ll;
  if (mx1 >= inf_bits || mx2 >= inf_bits) {
    *sum_wh = *sum_w = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  if (fast && mx2 >= std::bit_cast<std::int64_t>(kFastMinWeight)) {
    _mm512_store_si512(lanes1, aw);
    _mm512_store_si512(lanes2, awh);
    std::uint64_t tw = 0, twh = 0;
    for (int l = 0; l < 8; ++l) tw += static_cast<std::uint64_t>(lanes1[l]), twh += static_cast<std::uint64_t>(lanes2[l]);
    *sum_w = static_cast<double>(static_cast<std::int64_t>(tw)) * 0x1p-50;
    *sum_wh = static_cast<double>(static_cast<std::int64_t>(twh)) * pow2(rho_exp - 50);
    return;
  }
  int s1 = 0, s2 = 0;
  grid_scale(mx1, n, s1);
  grid_scale(mx2, n, s2);
  const __m512d f1 = splat(pow2(s1 / 2)), g1 = splat(pow2(s1 - s1 / 2)), f2 = splat(pow2(s2 / 2)), g2 = splat(pow2(s2 - s2 / 2));
  __m512i acc1 = _mm512_setzero_si512(), acc2 = _mm512_setzero_si512();
  for (int i = 0; i < padded; i += 8) {
    const __m512d y1 = _mm512_add_pd(_mm512_mul_pd(_mm512_mul_pd(_mm512_loadu_pd(wh + i), f1), g1), shifter);
    const __m512d y2 = _mm512_add_pd(_mm512_mul_pd(_mm512_mul_pd(_mm512_loadu_pd(w + i), f2), g2), shifter);
    acc1 = _mm512_add_epi64(acc1, _mm512_sub_epi64(_mm512_castpd_si512(y1), sbits));
    acc2 = _mm512_add_epi64(acc2, _mm512_sub_epi64(_mm512_castpd_si512(y2), sbits));
  }
  _mm512_store_si512(lanes1, acc1);
  _mm512_store_si512(lanes2, acc2);
  std::int64_t t1 = 0, t2s = 0;
  for (int l = 0; l < 8; ++l) t1 += lanes1[l], t2s += lanes2[l];
  *sum_wh = mx1 ? from_grid(t1, s1) : 0.0;
  *sum_w = mx2 ? from_grid(t2s, s2) : 0.0;
}

// The same order-free sum for one array (the adaptive mode's moments).
__attribute__((target_clones("avx512f", "avx2", "default"))) double order_free_sum(const double* x, int n) {
  constexpr std::uint64_t abs_mask = 0x7FFFFFFFFFFFFFFFull;
  std::int64_t mb = 0;
  for (int i = 0; i < n; ++i) {
    const std::int64_t b = static_cast<std::int64_t>(std::bit_cast<std::uint64_t>(x[i]) & abs_mask);
    mb = b > mb ? b : mb;
  }
  if (mb >= 0x7FF0000000000000ll) return std::numeric_limits<double>::quiet_NaN();
  if (mb == 0) return 0;
  int s = 0;
  grid_scale(mb, n, s);
  return from_grid(grid_sum(x, n, s), s);
}

// Area-weighted normal of slot v from its 1-ring: the sum of its faces' cross
// products, normalised; zero if undefined. For an interior vertex the faces are
// the consecutive pairs of its ring (OpenMesh circulates outgoing halfedges
// clockwise, so the face of the i-th is (v, q_i, q_(i-1))), which needs only the
// ring's positions; other vertices go through their face list.
Vec3 area_normal(const Vec3* p, const MeshTopology& t, std::size_t v) {
  const int kb = t.vv_off[v], ke = t.vv_off[v + 1];
  Vec3 s(0, 0, 0);
  const Vec3 c = p[v];
  if (ke - kb >= 3 && t.vf_off[v + 1] - t.vf_off[v] == ke - kb) {
    Vec3 prev = p[t.vv[ke - 1]] - c;
    for (int k = kb; k < ke; ++k) {
      const Vec3 cur = p[t.vv[k]] - c;
      s += OpenMesh::cross(cur, prev);
      prev = cur;
    }
  } else {
    for (int k = t.vf_off[v]; k < t.vf_off[v + 1]; ++k) {
      const auto& f = t.faces[t.vf[k]];
      s += OpenMesh::cross(p[f[1]] - p[f[0]], p[f[2]] - p[f[0]]);
    }
  }
  const double l = s.norm();
  return (l > 0 && std::isfinite(l)) ? s / l : Vec3(0, 0, 0);
}

// The mesh's positions in slot order (plus `spare` zero entries past the
// end), copied on `threads` threads: every pass over the adjacency reads these,
// so that a vertex and its neighbours sit close together in memory.
void slot_positions(const Mesh& mesh, const MeshTopology& topo, int threads, std::vector<Vec3>& p,
                    std::size_t spare = 0) {
  const std::size_t n = topo.n_vertices;
  p.resize(n + spare);
  std::fill(p.begin() + static_cast<std::ptrdiff_t>(n), p.end(), Vec3(0, 0, 0));
  const Vec3* points = n ? mesh.points() : nullptr;
  parallel_chunks(n, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t s = b; s < e; ++s) p[s] = points[topo.order[s]];
  });
}

// Per-vertex normals in slot order: sum of the incident (k-ring) face normals,
// area-weighted (raw cross products) or unit, normalised; zero if undefined.
void compute_normals(const std::vector<Vec3>& p, const MeshTopology& t, int rings, NormalWeighting weighting,
                     int threads, std::vector<Vec3>& normals) {
  const std::size_t n = t.n_vertices;  // p may hold padding past the last vertex
  normals.assign(n, Vec3(0, 0, 0));
  auto face_normal = [&](int f) {
    const auto& c = t.faces[f];
    Vec3 fn = OpenMesh::cross(p[c[1]] - p[c[0]], p[c[2]] - p[c[0]]);  // |fn| = 2 area
    if (weighting == NormalWeighting::UnitSum) {
      double l = fn.norm();
      fn = l > 0 ? fn / l : Vec3(0, 0, 0);
    }
    return fn;
  };
  auto finish = [](const Vec3& s) {
    double l = s.norm();
    return (l > 0 && std::isfinite(l)) ? s / l : Vec3(0, 0, 0);
  };
  if (rings <= 1) {
    parallel_chunks(n, threads, {}, [&](std::size_t b, std::size_t e, int) {
      for (std::size_t v = b; v < e; ++v) {
        if (weighting == NormalWeighting::Area) {
          normals[v] = area_normal(p.data(), t, v);
          continue;
        }
        Vec3 s(0, 0, 0);
        for (int k = t.vf_off[v]; k < t.vf_off[v + 1]; ++k) s += face_normal(t.vf[k]);
        normals[v] = finish(s);
      }
    });
    return;
  }
  // k-ring: faces incident to any vertex within k edges, each counted once, in
  // breadth-first order (fixed for a mesh).
  struct alignas(64) Marks {
    std::vector<std::uint32_t> v, f;
    std::uint32_t epoch = 0;
    std::vector<int> frontier, next;
  };
  std::vector<Marks> marks(threads);
  for (auto& m : marks) m.v.assign(n, 0), m.f.assign(t.faces.size(), 0);
  parallel_chunks(n, threads, {}, [&](std::size_t b, std::size_t e, int w) {
    Marks& m = marks[w];
    for (std::size_t v = b; v < e; ++v) {
      const std::uint32_t stamp = ++m.epoch;
      Vec3 s(0, 0, 0);
      m.frontier.assign(1, static_cast<int>(v));
      m.v[v] = stamp;
      for (int r = 0; r < rings && !m.frontier.empty(); ++r) {
        m.next.clear();
        for (int u : m.frontier) {
          for (int k = t.vf_off[u]; k < t.vf_off[u + 1]; ++k) {
            int f = t.vf[k];
            if (m.f[f] != stamp) m.f[f] = stamp, s += face_normal(f);
          }
          for (int k = t.vv_off[u]; k < t.vv_off[u + 1]; ++k) {
            int q = t.vv[k];
            if (m.v[q] != stamp) m.v[q] = stamp, m.next.push_back(q);
          }
        }
        std::swap(m.frontier, m.next);
      }
      normals[v] = finish(s);
    }
  });
}

// Uniform hash grid over the surface vertices for the `ball` neighbourhood.
struct Grid {
  double cell = 1;
  Vec3 origin{0, 0, 0};
  std::unordered_map<std::uint64_t, std::pair<int, int>> cells;  // key -> [begin, end) of `members`
  std::vector<int> members;

  static std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) {
    auto u = [](std::int64_t a) { return static_cast<std::uint64_t>(a + (1 << 20)) & 0x1FFFFF; };
    return (u(x) << 42) | (u(y) << 21) | u(z);
  }
  std::array<std::int64_t, 3> coord(const Vec3& q) const {
    return {static_cast<std::int64_t>(std::floor((q[0] - origin[0]) / cell)),
            static_cast<std::int64_t>(std::floor((q[1] - origin[1]) / cell)),
            static_cast<std::int64_t>(std::floor((q[2] - origin[2]) / cell))};
  }
};

Grid build_grid(const std::vector<Vec3>& p, const MeshTopology& t, double cell) {
  Grid g;
  g.cell = cell;
  double inf = std::numeric_limits<double>::infinity();
  g.origin = Vec3(inf, inf, inf);
  for (std::size_t i = 0; i < t.n_vertices; ++i)
    if (!t.isolated[i]) g.origin.minimize(p[i]);
  std::vector<std::pair<std::uint64_t, int>> keyed;
  keyed.reserve(t.n_vertices);
  for (std::size_t i = 0; i < t.n_vertices; ++i) {
    if (t.isolated[i]) continue;  // unreferenced vertices are not part of the surface
    auto c = g.coord(p[i]);
    keyed.emplace_back(Grid::key(c[0], c[1], c[2]), static_cast<int>(i));
  }
  std::sort(keyed.begin(), keyed.end());
  g.members.resize(keyed.size());
  for (std::size_t i = 0; i < keyed.size(); ++i) {
    g.members[i] = keyed[i].second;
    auto [it, inserted] = g.cells.try_emplace(keyed[i].first, static_cast<int>(i), static_cast<int>(i) + 1);
    if (!inserted) it->second.second = static_cast<int>(i) + 1;
  }
  return g;
}

void validate(const BilateralParams& p) {
  if (p.normal_rings < 1)
    throw InvalidArgument("normal rings must be >= 1 (got " + std::to_string(p.normal_rings) + ")");
  if (p.threads < 0) throw InvalidArgument("threads must be >= 0 (got " + std::to_string(p.threads) + ")");
  if (p.adaptive) return;
  if (!(p.sigma_c > 0) || !std::isfinite(p.sigma_c))
    throw InvalidArgument("sigma_c must be a positive number (got " + std::to_string(p.sigma_c) + ")");
  if (!(p.sigma_s > 0) || !std::isfinite(p.sigma_s))
    throw InvalidArgument("sigma_s must be a positive number (got " + std::to_string(p.sigma_s) + ")");
  if (p.rho < 0 || !std::isfinite(p.rho))
    throw InvalidArgument("rho must be >= 0 (0 means 2 sigma_c; got " + std::to_string(p.rho) + ")");
}

static_assert(sizeof(Vec3) == 3 * sizeof(double), "positions are read as a flat double array");

// The vector kernels below need AVX-512 F/BW/VL (and BMI for the bit loops).
std::atomic<bool> g_portable_only{false};  // detail::force_portable_kernels (tests)

bool cpu_has_avx512() {
  if (g_portable_only.load(std::memory_order_relaxed)) return false;
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
         __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("bmi");
}

struct Centre {
  double x, y, z, nx, ny, nz, rho2;
};

// Per-thread scratch, on its own cache lines so threads do not share them.
struct alignas(64) Scratch {
  std::vector<std::uint32_t> stamp;  // per slot: id of the last search that reached it
  std::uint32_t epoch = 0;
  std::vector<int> queue;
  std::vector<double> t2, h, w, wh;  // per neighbour: squared distance, offset, weight, weight * offset
  std::vector<double> pt2, ph;       // per list entry (vector gather)
  std::vector<double> bt2, bh;       // a batch of neighbourhoods, each padded to whole vectors
  std::vector<std::uint8_t> from;    // list recording: per inner vertex, its parent's queue index

  // A fresh id for a search; `span` consecutive ids are reserved (a list search
  // marks each vertex with id + its queue index).
  std::uint32_t next_stamp(std::uint32_t span = 1) {
    if (epoch > std::numeric_limits<std::uint32_t>::max() - 2 * span) {  // about to wrap: clear the marks
      std::fill(stamp.begin(), stamp.end(), 0);
      epoch = 0;
    }
    const std::uint32_t id = epoch + 1;
    epoch += span;
    return id;
  }
  void room(std::size_t count) {
    if (t2.size() < count) t2.resize(2 * count), h.resize(2 * count);
  }
};

// Breadth-first search over mesh edges from `vi`, expanding only through
// vertices within rho; (t^2, h) of the vertices reached go to s.t2, s.h.
int search_vertex(Scratch& s, const MeshTopology& topo, const double* P, int vi, const Centre& c) {
  const std::uint32_t stamp = s.next_stamp();
  const int* off = topo.vv_off.data();
  const int* adj = topo.vv.data();
  std::uint32_t* mark = s.stamp.data();
  std::size_t qn = 1, cnt = 0;
  if (s.queue.size() < 64) s.queue.resize(64);
  s.queue[0] = vi;
  mark[vi] = stamp;
  for (std::size_t qi = 0; qi < qn; ++qi) {
    const int u = s.queue[qi];
    const int kb = off[u], ke = off[u + 1];
    // Room for every neighbour of u, so the inner loop needs no checks.
    if (qn + (ke - kb) > s.queue.size()) s.queue.resize(2 * (qn + (ke - kb)));
    s.room(cnt + (ke - kb));
    int* queue = s.queue.data();
    double* T2 = s.t2.data();
    double* H = s.h.data();
    for (int k = kb; k < ke; ++k) {
      const int q = adj[k];
      if (mark[q] == stamp) continue;
      mark[q] = stamp;
      const double dx = P[3 * q] - c.x, dy = P[3 * q + 1] - c.y, dz = P[3 * q + 2] - c.z;
      const double t2 = dx * dx + dy * dy + dz * dz;
      if (!(t2 < c.rho2)) continue;
      T2[cnt] = t2;
      H[cnt] = c.nx * dx + c.ny * dy + c.nz * dz;
      ++cnt;
      queue[qn++] = q;
    }
  }
  return static_cast<int>(cnt);
}

// ---- Candidate lists ---------------------------------------------------------
//
// For centre v, recorded by a breadth-first search at radius R = 1.1 rho: the
// vertices it reached inside R ("inner", with the queue index of the vertex
// they were reached from) and the vertices it tested and left outside ("rim":
// every neighbour of an inner vertex that is not itself inner). At a later step
// the list proves the connected rho-neighbourhood exactly if
//   (a) no rim vertex is within rho: the neighbourhood cannot leave the inner
//       set, since a path out would pass a rim vertex within rho; and
//   (b) every inner vertex within rho was reached from one within rho (or from
//       v): then all of them are connected to v inside the rho-ball.
// Then the neighbourhood is exactly the inner vertices within rho. Otherwise the
// vertex is searched afresh. The margin 0.1 rho keeps (a) true for many steps.

constexpr double kListMargin = 1.1;
constexpr std::size_t kChunk = 1024;  // slots per list chunk (= parallel_chunks' chunk)
constexpr unsigned kMaxInner = 253;   // inner entries per list (queue indices 1..253)
constexpr unsigned kMaxEntries = 65535;

// Per vertex of a chunk: where its list is. kind 0: no list (searched every
// step), 1: slot offsets as int16, 2: as int32 (a neighbour far away in slot order).
struct ListHead {
  std::uint32_t begin = 0;   // first entry in delta16 or delta32
  std::uint32_t pbegin = 0;  // first inner entry's parent in `parent`
  std::uint16_t count = 0;  // inner + rim entries
  std::uint8_t inner = 0;   // inner entries (first in the list)
  std::uint8_t kind = 0;
};

struct ListChunk {
  std::vector<ListHead> head;        // per slot of the chunk
  std::vector<std::int16_t> delta16;  // candidate slot - centre slot
  std::vector<std::int32_t> delta32;
  std::vector<std::uint8_t> parent;  // per inner entry: queue index of the vertex it was reached from (0 = v)
  std::size_t bytes() const {
    return head.capacity() * sizeof(ListHead) + delta16.capacity() * 2 + delta32.capacity() * 4 + parent.capacity();
  }
};

// Records the list of centre `vi` (radius^2 R2) into `ch`; returns the head.
// An inner entry's parent is the vertex it was first reached from. kind 0 if
// the list would be too long. As cheap as a search: the same loop, into scratch
// arrays, copied once.
ListHead record_list(Scratch& s, const MeshTopology& topo, const double* P, int vi, const Centre& c, double R2,
                     ListChunk& ch) {
  const std::uint32_t stamp = s.next_stamp();
  const int* off = topo.vv_off.data();
  const int* adj = topo.vv.data();
  std::uint32_t* mark = s.stamp.data();
  if (s.queue.size() < 2 * kMaxEntries + 2) s.queue.resize(2 * kMaxEntries + 2);
  if (s.from.size() < kMaxInner + 1) s.from.resize(kMaxInner + 1);
  int* queue = s.queue.data();  // [0, qn): v and the inner vertices
  int* rim = queue + kMaxEntries + 1;
  std::uint8_t* from = s.from.data();
  std::size_t qn = 1, rn = 0;
  queue[0] = vi;
  mark[vi] = stamp;
  ListHead head;
  int lo = vi, hi = vi;
  for (std::size_t qi = 0; qi < qn; ++qi) {
    const int u = queue[qi];
    for (int k = off[u]; k < off[u + 1]; ++k) {
      const int q = adj[k];
      if (mark[q] == stamp) continue;
      mark[q] = stamp;
      lo = std::min(lo, q), hi = std::max(hi, q);
      const double dx = P[3 * q] - c.x, dy = P[3 * q + 1] - c.y, dz = P[3 * q + 2] - c.z;
      if (dx * dx + dy * dy + dz * dz < R2) {
        if (qn > kMaxInner) return head;
        from[qn] = static_cast<std::uint8_t>(qi);
        queue[qn++] = q;
      } else {
        if (qn - 1 + rn >= kMaxEntries) return head;
        rim[rn++] = q;
      }
    }
  }
  const std::size_t inner = qn - 1, count = inner + rn;
  head.count = static_cast<std::uint16_t>(count);
  head.inner = static_cast<std::uint8_t>(inner);
  const bool small = vi - lo <= 32767 && hi - vi <= 32767;
  head.kind = small ? 1 : 2;
  head.pbegin = static_cast<std::uint32_t>(ch.parent.size());
  ch.parent.insert(ch.parent.end(), from + 1, from + qn);
  auto emit = [&](auto& delta) {
    const std::size_t at = delta.size();
    head.begin = static_cast<std::uint32_t>(at);
    delta.resize(at + count);
    auto* d = delta.data() + at;
    using D = std::remove_reference_t<decltype(*d)>;
    for (std::size_t i = 0; i < inner; ++i) d[i] = static_cast<D>(queue[i + 1] - vi);
    for (std::size_t i = 0; i < rn; ++i) d[inner + i] = static_cast<D>(rim[i] - vi);
  };
  if (small) emit(ch.delta16);
  else emit(ch.delta32);
  return head;
}

// The neighbourhood of `vi` from its list: (t^2, h) of the inner entries within
// rho into T2, H; -1 if the list does not prove the neighbourhood. Branch-free
// over the entries, so the CPU never mispredicts on the geometry.
template <class Delta>
int listed_gather(const Delta* delta, const std::uint8_t* parent, const ListHead& hd, int vi, const double* P,
                  const Centre& c, double* T2, double* H) {
  std::uint8_t acc[256];  // by queue index: within rho and connected to v through the parents
  acc[0] = 1;
  unsigned fail = 0;
  int cnt = 0;
  for (unsigned j = 0; j < hd.inner; ++j) {
    const int q = vi + delta[j];
    const double dx = P[3 * q] - c.x, dy = P[3 * q + 1] - c.y, dz = P[3 * q + 2] - c.z;
    const double t2 = dx * dx + dy * dy + dz * dz;
    const unsigned w = t2 < c.rho2;
    const unsigned pa = acc[parent[j]];
    fail |= w & (pa ^ 1u);  // within rho, but its parent is not
    acc[j + 1] = static_cast<std::uint8_t>(w & pa);
    T2[cnt] = t2;
    H[cnt] = c.nx * dx + c.ny * dy + c.nz * dz;
    cnt += static_cast<int>(w & pa);
  }
  for (unsigned j = hd.inner; j < hd.count; ++j) {  // the rim: none may be within rho
    const int q = vi + delta[j];
    const double dx = P[3 * q] - c.x, dy = P[3 * q + 1] - c.y, dz = P[3 * q + 2] - c.z;
    fail |= dx * dx + dy * dy + dz * dz < c.rho2;
  }
  return fail ? -1 : cnt;
}

// The same with AVX-512, eight entries at a time: the rim first (any within rho
// ends the look), then the inner entries into a bit mask of those within rho,
// then the parent test and the compaction over its set bits. Same arithmetic
// in the same order, so the same bits as above.
constexpr unsigned kVectorMaxEntries = 1024;

// (x, y, z, next x) of vertices a and b in one register.
__attribute__((always_inline, target("avx512f"))) inline __m512d load_pair(const double* P, std::int32_t a,
                                                                         std::int32_t b) {
  return _mm512_maskz_insertf64x4(0xFF, _mm512_castpd256_pd512(_mm256_loadu_pd(P + 3 * std::ptrdiff_t{a})),
                                  _mm256_loadu_pd(P + 3 * std::ptrdiff_t{b}), 1);
}

// Offsets d = q - v of the eight entries [j, j + 8) (lanes outside `m` read v
// itself): each vertex's (x, y, z, next x) by one plain load, transposed into
// x, y and z vectors, which is cheaper than three gathers.
template <class Delta>
__attribute__((always_inline, target("avx512f,avx512bw,avx512vl"))) inline void load8(
    const Delta* delta, __mmask8 m, int vi, const double* P, const Centre& c, __m512d& dx, __m512d& dy, __m512d& dz) {
  // Slots by scalar loads: no vector-to-integer moves on the way to the
  // addresses. `m` is a prefix mask; entries past it read v itself (and
  // delta[l] is only read inside the mask).
  const int rem = std::popcount(static_cast<unsigned>(m));
  std::int32_t q[8];
  for (int l = 0; l < 8; ++l) q[l] = vi + (l < rem ? static_cast<std::int32_t>(delta[l]) : 0);
  const __m512d z01 = load_pair(P, q[0], q[1]), z23 = load_pair(P, q[2], q[3]), z45 = load_pair(P, q[4], q[5]),
                z67 = load_pair(P, q[6], q[7]);
  // From two registers of (x, y, z, w) pairs: x0 x1 x2 x3 y0 y1 y2 y3, and z0 z1 z2 z3 (twice).
  const __m512i pick_xy = _mm512_set_epi64(13, 9, 5, 1, 12, 8, 4, 0);
  const __m512i pick_z = _mm512_set_epi64(14, 10, 6, 2, 14, 10, 6, 2);
  const __m512d xy0 = _mm512_permutex2var_pd(z01, pick_xy, z23), xy1 = _mm512_permutex2var_pd(z45, pick_xy, z67);
  const __m512d zz0 = _mm512_permutex2var_pd(z01, pick_z, z23), zz1 = _mm512_permutex2var_pd(z45, pick_z, z67);
  dx = _mm512_sub_pd(_mm512_maskz_shuffle_f64x2(0xFF, xy0, xy1, 0x44), _mm512_set1_pd(c.x));
  dy = _mm512_sub_pd(_mm512_maskz_shuffle_f64x2(0xFF, xy0, xy1, 0xEE), _mm512_set1_pd(c.y));
  dz = _mm512_sub_pd(_mm512_maskz_shuffle_f64x2(0xFF, zz0, zz1, 0x44), _mm512_set1_pd(c.z));
}

// Inner entries [j, min(j + 8, inner)): their lane mask, t^2 and h.
template <class Delta>
__attribute__((always_inline, target("avx512f,avx512bw,avx512vl"))) inline void inner8(
    const Delta* delta, unsigned j, unsigned inner, int vi, const double* P, const Centre& c, __mmask8& m,
    __m512d& t2, __m512d& h) {
  m = inner - j >= 8 ? __mmask8(0xFF) : static_cast<__mmask8>((1u << (inner - j)) - 1);
  __m512d dx, dy, dz;
  load8(delta + j, m, vi, P, c, dx, dy, dz);
  t2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
  h = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(_mm512_set1_pd(c.nx), dx), _mm512_mul_pd(_mm512_set1_pd(c.ny), dy)),
                    _mm512_mul_pd(_mm512_set1_pd(c.nz), dz));
}

template <class Delta>
__attribute__((target("avx512f,avx512bw,avx512vl,bmi"))) int listed_gather_avx512(
    const Delta* delta, const std::uint8_t* parent, const ListHead& hd, int vi, const double* P, const Centre& c,
    double* pt2, double* ph, double* T2, double* H) {
  const __m512d r2 = _mm512_set1_pd(c.rho2);
  const unsigned inner = hd.inner, count = hd.count;
  // The rim first, [inner, count): none may be within rho (then no need to look further).
  for (unsigned j = inner; j < count; j += 8) {
    const __mmask8 m = count - j >= 8 ? __mmask8(0xFF) : static_cast<__mmask8>((1u << (count - j)) - 1);
    __m512d dx, dy, dz;
    load8(delta + j, m, vi, P, c, dx, dy, dz);
    const __m512d t2 =
        _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
    if (_mm512_mask_cmp_pd_mask(m, t2, r2, _CMP_LT_OQ)) return -1;
  }
  if (inner <= 64) {
    // One word holds every "within rho" bit. Blocks in order: a parent's queue
    // index is below its child's, so its bit is set by the time it is tested
    // (the block's own bits go in first). Entries within rho are compressed
    // into T2, H in list order, as the general loop below does.
    std::uint64_t within = 0;
    int cnt = 0;
    for (unsigned j = 0; j < inner; j += 8) {
      __mmask8 m;
      __m512d t2, h;
      inner8(delta, j, inner, vi, P, c, m, t2, h);
      const __mmask8 in = _mm512_mask_cmp_pd_mask(m, t2, r2, _CMP_LT_OQ);
      within |= static_cast<std::uint64_t>(in) << j;
      // Parent queue indices (0 = v itself, always within) of the eight entries.
      const __m512i par = _mm512_maskz_cvtepu8_epi64(0xFF, _mm_maskz_loadu_epi8(m, parent + j));
      const __mmask8 at_v = _mm512_cmpeq_epi64_mask(par, _mm512_setzero_si512());
      const __m512i bit = _mm512_and_si512(
          _mm512_maskz_srlv_epi64(0xFF, _mm512_set1_epi64(static_cast<long long>(within)),
                                  _mm512_sub_epi64(par, _mm512_set1_epi64(1))),
          _mm512_set1_epi64(1));
      const __mmask8 parent_in = at_v | _mm512_test_epi64_mask(bit, bit);
      if (in & ~parent_in) return -1;  // within rho, but its parent is not
      _mm512_storeu_pd(T2 + cnt, _mm512_maskz_compress_pd(in, t2));
      _mm512_storeu_pd(H + cnt, _mm512_maskz_compress_pd(in, h));
      cnt += std::popcount(static_cast<unsigned>(in));
    }
    return cnt;
  }
  // Inner entries [0, inner): t^2, h and a bit for "within rho".
  std::uint64_t within[kMaxInner / 64 + 1] = {};
  for (unsigned j = 0; j < inner; j += 8) {
    __mmask8 m;
    __m512d t2, h;
    inner8(delta, j, inner, vi, P, c, m, t2, h);
    _mm512_storeu_pd(pt2 + j, t2);
    _mm512_storeu_pd(ph + j, h);
    within[j >> 6] |= static_cast<std::uint64_t>(_mm512_mask_cmp_pd_mask(m, t2, r2, _CMP_LT_OQ)) << (j & 63);
  }
  // Each inner entry within rho needs its parent (queue index, 0 = v) within rho too.
  int cnt = 0;
  for (unsigned w = 0; 64 * w < inner; ++w) {
    for (std::uint64_t bits = within[w]; bits; bits &= bits - 1) {
      const unsigned j = 64 * w + static_cast<unsigned>(std::countr_zero(bits));
      const unsigned par = parent[j];
      if (par && !((within[(par - 1) >> 6] >> ((par - 1) & 63)) & 1)) return -1;
      T2[cnt] = pt2[j];
      H[cnt] = ph[j];
      ++cnt;
    }
  }
  return cnt;
}

}  // namespace

void detail::force_portable_kernels(bool on) { g_portable_only = on; }

struct BilateralWorkspace::Impl {
  // What the lists were built for.
  std::uint64_t topology_id = 0;
  double rho = 0;
  bool lists_valid = false;
  std::size_t misses = 0, centres = 0;  // last step: listed centres whose list failed, all centres
  std::vector<ListChunk> chunks;
  // Buffers reused from step to step (no page faults for fresh memory).
  std::vector<Scratch> scratch;
  std::vector<Vec3> p, normals;  // normals: each slot's normal, then its new position
  std::size_t bytes() const {
    std::size_t b = (p.capacity() + normals.capacity()) * sizeof(Vec3) + chunks.capacity() * sizeof(ListChunk);
    for (const auto& c : chunks) b += c.bytes();
    for (const auto& s : scratch)
      b += s.stamp.capacity() * 4 + s.queue.capacity() * 4 + s.from.capacity() +
           (s.t2.capacity() + s.h.capacity() + s.w.capacity() + s.wh.capacity() + s.pt2.capacity() + s.ph.capacity() +
            s.bt2.capacity() + s.bh.capacity()) *
               8;
    return b;
  }
};

BilateralWorkspace::BilateralWorkspace() : impl_(std::make_unique<Impl>()) {}
BilateralWorkspace::~BilateralWorkspace() = default;
BilateralWorkspace::BilateralWorkspace(BilateralWorkspace&&) noexcept = default;
BilateralWorkspace& BilateralWorkspace::operator=(BilateralWorkspace&&) noexcept = default;
std::size_t BilateralWorkspace::bytes() const { return impl_ ? impl_->bytes() : 0; }

struct WorkspaceAccess {
  static BilateralWorkspace::Impl& get(BilateralWorkspace& w) {
    if (!w.impl_) w.impl_ = std::make_unique<BilateralWorkspace::Impl>();
    return *w.impl_;
  }
};

namespace {

// Lists built for this topology and radius, and not missed by over 10% of
// the listed centres in the last step (a miss costs one search; a rebuild
// about three).
bool lists_current(const BilateralWorkspace::Impl& ws, const MeshTopology& topo, double rho) {
  return ws.lists_valid && ws.topology_id == topo.id && ws.rho == rho && ws.misses * 10 <= ws.centres;
}

// `prepare_only`: build the candidate lists (if they need building) and stop;
// the mesh is then only read.
BilateralStats step_impl(Mesh& mesh, const BilateralParams& params, const MeshTopology& topo,
                         BilateralWorkspace::Impl& ws, bool use_lists, const ProgressFn& progress,
                         bool prepare_only = false) {
  validate(params);
  BilateralStats stats;
  if (prepare_only) {  // nothing to build: return before any of the step's setup
    const bool lists = use_lists && params.neighborhood == Neighborhood::Connected && !params.adaptive;
    if (!lists || lists_current(ws, topo, params.rho > 0 ? params.rho : 2 * params.sigma_c)) return stats;
  }
  const int threads = resolve_threads(params.threads);
  const std::size_t n = topo.n_vertices;
  if (params.preserve_volume && !prepare_only) {
    auto vi = signed_volume(mesh);
    stats.volume_before = vi.volume;
    stats.volume_closed_virtually = vi.loops_closed > 0;
  }
  std::vector<Vec3>& p = ws.p;
  slot_positions(mesh, topo, threads, p, 1);  // one spare: the vector gather reads 4 doubles from a vertex's x
  // 1-ring area-weighted normals (the default) are computed in the main loop,
  // next to the neighbourhood that reads the same positions.
  const bool fused_normals = params.normal_rings <= 1 && params.normal_weighting == NormalWeighting::Area;
  if (fused_normals) ws.normals.resize(n);
  else compute_normals(p, topo, params.normal_rings, params.normal_weighting, threads, ws.normals);
  std::vector<Vec3>& normals = ws.normals;

  // Adaptive: sigma_c per vertex = shortest incident edge, rho = 2 sigma_c.
  const double rho_fixed = params.rho > 0 ? params.rho : 2 * params.sigma_c;
  std::vector<double> sigma_c_v;
  double max_rho = rho_fixed;
  if (params.adaptive) {
    sigma_c_v.assign(n, 0);
    max_rho = 0;
    for (std::size_t v = 0; v < n; ++v) {
      double m = std::numeric_limits<double>::infinity();
      for (int k = topo.vv_off[v]; k < topo.vv_off[v + 1]; ++k) m = std::min(m, (p[topo.vv[k]] - p[v]).norm());
      sigma_c_v[v] = std::isfinite(m) ? m : 0;
      max_rho = std::max(max_rho, 2 * sigma_c_v[v]);
    }
  }

  Grid grid;
  if (params.neighborhood == Neighborhood::Ball) {
    double cell = max_rho;
    if (params.adaptive) {
      // Radii vary: cells of the mean radius stay small, and each query scans as
      // many cells as its own radius needs.
      double sum = 0;
      std::size_t cnt = 0;
      for (double s : sigma_c_v)
        if (s > 0) sum += 2 * s, ++cnt;
      cell = cnt ? sum / cnt : 1;
    }
    if (!(cell > 0) || !std::isfinite(cell)) cell = 1;
    grid = build_grid(p, topo, cell);
  }

  const bool connected = params.neighborhood == Neighborhood::Connected;
  // Candidate lists: fixed-radius connected neighbourhoods only. Rebuilt when
  // built for another topology or radius, or when over 10% of the listed
  // centres missed in the last step (a miss costs one search; a rebuild about
  // three).
  use_lists = use_lists && connected && !params.adaptive;
  bool rebuild = false;
  if (use_lists) {
    rebuild = !lists_current(ws, topo, rho_fixed);
    if (rebuild) {
      ws.chunks.resize((n + kChunk - 1) / kChunk);  // each chunk is cleared (keeping its memory) when rebuilt
      ws.topology_id = topo.id;
      ws.rho = rho_fixed;
      ws.lists_valid = false;
    }
  } else if (ws.lists_valid || !ws.chunks.empty()) {
    ws.chunks.clear();
    ws.chunks.shrink_to_fit();
    ws.lists_valid = false;
  }
  const double R2 = rho_fixed * rho_fixed * kListMargin * kListMargin;

  // Stats per chunk of slots, added in chunk order at the end (so they do not
  // depend on the thread count).
  struct ChunkStats {
    std::size_t moved = 0, nbrs = 0;
    double total = 0, max = 0;
  };
  std::vector<ChunkStats> chunk_stats((n + kChunk - 1) / kChunk);
  ws.scratch.resize(threads);
  for (auto& s : ws.scratch) {
    if (connected && s.stamp.size() != n) s.stamp.assign(n, 0), s.epoch = 0;
    s.room(256);
    if (use_lists && s.pt2.size() < kVectorMaxEntries + 8) {
      s.pt2.resize(kVectorMaxEntries + 8);
      s.ph.resize(kVectorMaxEntries + 8);
    }
  }
  const double inv2sc2_fixed = 1.0 / (2 * params.sigma_c * params.sigma_c);
  const int rho_exp_fixed = rho_fixed > 0 ? std::ilogb(rho_fixed) + 2 : 0;
  const double inv2ss2_fixed = 1.0 / (2 * params.sigma_s * params.sigma_s);
  const double* P = p[0].data();
  const bool avx512 = cpu_has_avx512();

  // A vertex takes part as a centre if it has faces, a normal, a finite position
  // and (adaptive) a radius.
  auto centre = [&](std::size_t vi, Centre& c) {
    if (fused_normals) normals[vi] = area_normal(p.data(), topo, vi);
    const Vec3& nv = normals[vi];
    if (topo.isolated[vi] || nv.sqrnorm() == 0) return false;
    const Vec3& v = p[vi];
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) return false;
    double rho = rho_fixed;
    if (params.adaptive) {
      if (!(sigma_c_v[vi] > 0)) return false;
      rho = 2 * sigma_c_v[vi];
    }
    c = {v[0], v[1], v[2], nv[0], nv[1], nv[2], rho * rho};
    return true;
  };

  // Weights and displacement of centre vi from its `count` neighbours in t2, h
  // (padded with zeros to a multiple of 8).
  auto finish = [&](Scratch& s, std::size_t vi, int count, const double* t2, const double* h, ChunkStats& cs) {
    if (count <= 0) return false;
    double inv2sc2 = inv2sc2_fixed, inv2ss2 = inv2ss2_fixed;
    const std::size_t cnt = static_cast<std::size_t>(count);
    const std::size_t padded = (cnt + 7) & ~std::size_t{7};
    if (s.w.size() < padded) s.w.resize(2 * padded), s.wh.resize(2 * padded);
    if (params.adaptive) {
      const double sc = sigma_c_v[vi];
      inv2sc2 = 1.0 / (2 * sc * sc);
      for (std::size_t k = 0; k < cnt; ++k) s.w[k] = std::abs(h[k]), s.wh[k] = h[k] * h[k];
      const double m1 = order_free_sum(s.w.data(), count) / count;
      const double m2 = order_free_sum(s.wh.data(), count) / count;
      const double ss = std::sqrt(std::max(0.0, m2 - m1 * m1));
      if (!(ss > 0)) return false;  // all offsets alike: nothing to tell noise from shape
      inv2ss2 = 1.0 / (2 * ss * ss);
    }
    double sum = 0, norm = 0;
    // rho < 2^(rho_exp - 1) for the fixed grid of w h.
    const int rho_exp = params.adaptive ? std::ilogb(2 * sigma_c_v[vi]) + 2 : rho_exp_fixed;
    (avx512 ? weighted_sums_avx512 : weighted_sums)(t2, h, count, static_cast<int>(padded), inv2sc2, inv2ss2, rho_exp,
                                                    s.w.data(), s.wh.data(), &sum, &norm);
    if (params.include_self) norm += 1.0;  // t = 0, h = 0: weight 1, no offset
    if (!(norm > 0)) return false;
    const double d = sum / norm;
    if (!std::isfinite(d)) return false;
    // The normal's slot now takes the new position (applied after the loop).
    normals[vi] = p[vi] + normals[vi] * d;
    ++cs.moved;
    cs.nbrs += cnt;
    cs.total += std::abs(d);
    cs.max = std::max(cs.max, std::abs(d));
    return true;
  };

  auto ball_vertex = [&](Scratch& s, std::size_t vi, const Centre& c) {
    const double rho = std::sqrt(c.rho2);
    const auto gc = grid.coord(p[vi]);
    const std::int64_t r = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(rho / grid.cell)));
    int count = 0;
    for (std::int64_t x = gc[0] - r; x <= gc[0] + r; ++x)
      for (std::int64_t y = gc[1] - r; y <= gc[1] + r; ++y)
        for (std::int64_t z = gc[2] - r; z <= gc[2] + r; ++z) {
          auto it = grid.cells.find(Grid::key(x, y, z));
          if (it == grid.cells.end()) continue;
          s.room(static_cast<std::size_t>(count + it->second.second - it->second.first));
          for (int k = it->second.first; k < it->second.second; ++k) {
            const int q = grid.members[k];
            if (q == static_cast<int>(vi)) continue;
            const double dx = P[3 * q] - c.x, dy = P[3 * q + 1] - c.y, dz = P[3 * q + 2] - c.z;
            const double t2 = dx * dx + dy * dy + dz * dz;
            if (!(t2 < c.rho2)) continue;
            s.t2[count] = t2;
            s.h[count] = c.nx * dx + c.ny * dy + c.nz * dz;
            ++count;
          }
        }
    return count;
  };

  std::vector<std::size_t> chunk_misses(use_lists ? ws.chunks.size() : 0, 0);
  std::vector<std::size_t> chunk_centres(chunk_misses.size(), 0);
  // parallel_chunks hands out [b, e) with b a multiple of kChunk.
  static_assert(kChunk == 1024, "list chunks must match parallel_chunks' chunk");
  bool finished = parallel_chunks(n, threads, progress, [&](std::size_t b, std::size_t e, int w) {
    Scratch& s = ws.scratch[w];
    ListChunk* ch = use_lists ? &ws.chunks[b / kChunk] : nullptr;
    if (ch && rebuild) {
      ch->head.assign(e - b, ListHead{});
      ch->delta16.clear(), ch->delta32.clear(), ch->parent.clear();
      ch->delta16.reserve((e - b) * 48), ch->parent.reserve((e - b) * 26);
    }
    std::size_t misses = 0, centres = 0;
    ChunkStats local_stats;  // written once at the end: no cache line shared with another thread's chunk
    // Batches of kBatch vertices: gather all, then weigh all. Each weighting is
    // a chain of dependent operations; side by side the CPU overlaps them.
    constexpr std::size_t kBatch = 16;
    for (std::size_t bb = b; bb < e; bb += kBatch) {
      const std::size_t be = std::min(e, bb + kBatch);
      std::size_t at[kBatch];
      int counts[kBatch];
      std::size_t used = 0;
      // A search's (t^2, h) from s.t2, s.h into the batch buffer.
      auto to_batch = [&](int count) {
        const std::size_t need = used + static_cast<std::size_t>(count) + 8;
        if (s.bt2.size() < need) s.bt2.resize(2 * need), s.bh.resize(2 * need);
        std::copy(s.t2.begin(), s.t2.begin() + count, s.bt2.begin() + static_cast<std::ptrdiff_t>(used));
        std::copy(s.h.begin(), s.h.begin() + count, s.bh.begin() + static_cast<std::ptrdiff_t>(used));
      };
      // Normals and centres of the batch first: short independent chains side by side.
      Centre cs[kBatch];
      bool is_centres[kBatch];
      for (std::size_t vi = bb; vi < be; ++vi) is_centres[vi - bb] = centre(vi, cs[vi - bb]);
      for (std::size_t vi = bb; vi < be; ++vi) {
        const std::size_t k = vi - bb;
        counts[k] = -1;
        at[k] = used;
        const Centre& c = cs[k];
        const bool is_centre = is_centres[k];
        if (ch && rebuild && is_centre) ch->head[vi - b] = record_list(s, topo, P, static_cast<int>(vi), c, R2, *ch);
        if (!is_centre || prepare_only) continue;
        int count = -1;
        if (connected) {
          if (ch && ch->head[vi - b].kind) {
            ++centres;
            const ListHead& hd = ch->head[vi - b];
            // Straight into the batch buffer (room for every entry plus padding).
            const std::size_t need = used + hd.count + 8;
            if (s.bt2.size() < need) s.bt2.resize(2 * need), s.bh.resize(2 * need);
            double* T2 = s.bt2.data() + used;
            double* H = s.bh.data() + used;
            if (avx512 && hd.count <= kVectorMaxEntries) {
              count = hd.kind == 1
                          ? listed_gather_avx512(ch->delta16.data() + hd.begin, ch->parent.data() + hd.pbegin, hd,
                                                 static_cast<int>(vi), P, c, s.pt2.data(), s.ph.data(), T2, H)
                          : listed_gather_avx512(ch->delta32.data() + hd.begin, ch->parent.data() + hd.pbegin, hd,
                                                 static_cast<int>(vi), P, c, s.pt2.data(), s.ph.data(), T2, H);
            } else {
              count = hd.kind == 1 ? listed_gather(ch->delta16.data() + hd.begin, ch->parent.data() + hd.pbegin, hd,
                                                   static_cast<int>(vi), P, c, T2, H)
                                   : listed_gather(ch->delta32.data() + hd.begin, ch->parent.data() + hd.pbegin, hd,
                                                   static_cast<int>(vi), P, c, T2, H);
            }
            misses += count < 0;
          }
          if (count < 0) {
            count = search_vertex(s, topo, P, static_cast<int>(vi), c);
            to_batch(count);
          }
        } else {
          count = ball_vertex(s, vi, c);
          to_batch(count);
        }
        if (count <= 0) continue;
        // Padded with zeros to whole vectors.
        const std::size_t padded = (static_cast<std::size_t>(count) + 7) & ~std::size_t{7};
        for (std::size_t j = used + static_cast<std::size_t>(count); j < used + padded; ++j) s.bt2[j] = 0, s.bh[j] = 0;
        counts[k] = count;
        used += padded;
      }
      for (std::size_t vi = bb; vi < be; ++vi) {
        const std::size_t k = vi - bb;
        const bool moved =
            counts[k] > 0 && finish(s, vi, counts[k], s.bt2.data() + at[k], s.bh.data() + at[k], local_stats);
        if (!moved) normals[vi] = p[vi];  // stays
      }
    }
    if (ch && rebuild) {  // exact sizes: the lists stay for many steps
      ch->delta16.shrink_to_fit(), ch->delta32.shrink_to_fit(), ch->parent.shrink_to_fit();
    }
    if (ch) chunk_misses[b / kChunk] = misses, chunk_centres[b / kChunk] = centres;
    chunk_stats[b / kChunk] = local_stats;
  });
  if (!finished) {
    if (rebuild) ws.chunks.clear();  // half-built
    throw Cancelled();
  }
  if (use_lists) {
    ws.lists_valid = true;
    ws.misses = ws.centres = 0;
    for (std::size_t k = 0; k < chunk_misses.size(); ++k) ws.misses += chunk_misses[k], ws.centres += chunk_centres[k];
    stats.vertices_listed = ws.centres - ws.misses;
    stats.list_misses = ws.misses;
    stats.lists_rebuilt = rebuild;
  }

  if (prepare_only) {
    // The step's output buffer too: first-touch page faults belong here, not
    // in the first step.
    if (fused_normals) ws.normals.assign(n, Vec3(0, 0, 0));
    return stats;
  }
  // Apply all new positions at once (each slot writes its own vertex).
  Vec3* out = n ? &mesh.point(Mesh::VertexHandle(0)) : nullptr;  // OpenMesh keeps points contiguous
  parallel_chunks(n, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t vi = b; vi < e; ++vi) out[topo.order[vi]] = normals[vi];
  });
  double total = 0;
  std::size_t nbr_sum = 0;
  for (const ChunkStats& c : chunk_stats) {
    stats.vertices_moved += c.moved;
    nbr_sum += c.nbrs;
    total += c.total;
    stats.max_displacement = std::max(stats.max_displacement, c.max);
  }
  stats.vertices_fixed = n - stats.vertices_moved;
  stats.mean_neighbours = stats.vertices_moved ? static_cast<double>(nbr_sum) / stats.vertices_moved : 0;
  stats.mean_displacement = stats.vertices_moved ? total / stats.vertices_moved : 0;
  if (params.preserve_volume) {
    stats.volume_scale = restore_volume(mesh, stats.volume_before);
    stats.volume_after = signed_volume(mesh).volume;
  }
  return stats;
}

void check_topology(const Mesh& mesh, const MeshTopology& topology) {
  if (topology.n_vertices != mesh.n_vertices() || topology.n_faces != mesh.n_faces())
    throw InvalidArgument("topology was built for another mesh (" + std::to_string(topology.n_vertices) +
                          " vertices, " + std::to_string(topology.n_faces) + " faces)");
}

}  // namespace

BilateralStats bilateral_step(Mesh& mesh, const BilateralParams& params, const ProgressFn& progress) {
  validate(params);
  BilateralWorkspace::Impl ws;
  return step_impl(mesh, params, build_topology(mesh), ws, false, progress);
}

BilateralStats bilateral_step(Mesh& mesh, const MeshTopology& topology, const BilateralParams& params,
                              const ProgressFn& progress) {
  check_topology(mesh, topology);
  BilateralWorkspace::Impl ws;
  return step_impl(mesh, params, topology, ws, false, progress);
}

BilateralStats bilateral_step(Mesh& mesh, const MeshTopology& topology, const BilateralParams& params,
                              BilateralWorkspace& workspace, const ProgressFn& progress) {
  check_topology(mesh, topology);
  return step_impl(mesh, params, topology, WorkspaceAccess::get(workspace), true, progress);
}

void bilateral_prepare(const Mesh& mesh, const MeshTopology& topology, const BilateralParams& params,
                       BilateralWorkspace& workspace, const ProgressFn& progress) {
  check_topology(mesh, topology);
  // Only read: prepare_only returns before anything is written.
  step_impl(const_cast<Mesh&>(mesh), params, topology, WorkspaceAccess::get(workspace), true, progress, true);
}

BilateralStats bilateral_denoise(Mesh& mesh, const BilateralParams& params, int iterations,
                                 const ProgressFn& progress) {
  if (iterations < 0) throw InvalidArgument("iterations must be >= 0 (got " + std::to_string(iterations) + ")");
  validate(params);
  const MeshTopology topo = build_topology(mesh);
  BilateralWorkspace::Impl ws;
  BilateralStats last;
  for (int i = 0; i < iterations; ++i) {
    ProgressFn sub;
    if (progress)
      sub = [&](float f) { return progress((static_cast<float>(i) + f) / static_cast<float>(iterations)); };
    // Lists pay off from the second step on.
    last = step_impl(mesh, params, topo, ws, iterations > 1, sub);
  }
  return last;
}
std::vector<Vec3> filter_normals(const Mesh& mesh, int rings, NormalWeighting weighting, int threads) {
  if (rings < 1) throw InvalidArgument("normal rings must be >= 1 (got " + std::to_string(rings) + ")");
  return filter_normals(mesh, build_topology(mesh), rings, weighting, threads);
}

std::vector<Vec3> filter_normals(const Mesh& mesh, const MeshTopology& topo, int rings, NormalWeighting weighting,
                                 int threads) {
  if (rings < 1) throw InvalidArgument("normal rings must be >= 1 (got " + std::to_string(rings) + ")");
  check_topology(mesh, topo);
  threads = resolve_threads(threads);
  std::vector<Vec3> p;
  slot_positions(mesh, topo, threads, p);
  std::vector<Vec3> in_slots;
  compute_normals(p, topo, rings, weighting, threads, in_slots);
  std::vector<Vec3> out(p.size());
  parallel_chunks(p.size(), threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t s = b; s < e; ++s) out[topo.order[s]] = in_slots[s];
  });
  return out;
}

void area_normals_float(const Mesh& mesh, const MeshTopology& topo, std::span<float> xyz, int threads) {
  check_topology(mesh, topo);
  if (xyz.size() != 3 * topo.n_vertices)
    throw InvalidArgument("normals need " + std::to_string(3 * topo.n_vertices) + " floats (got " +
                          std::to_string(xyz.size()) + ")");
  // The slot-ordered copy first (reading the mesh through `order` in the
  // rings is several times slower).
  threads = resolve_threads(threads);
  const std::size_t n = topo.n_vertices;
  std::vector<Vec3> p;
  slot_positions(mesh, topo, threads, p);
  parallel_chunks(n, threads, {}, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t s = b; s < e; ++s) {
      const Vec3 nv = area_normal(p.data(), topo, s);
      float* out = &xyz[3 * static_cast<std::size_t>(topo.order[s])];
      for (int k = 0; k < 3; ++k) out[k] = static_cast<float>(nv[k]);
    }
  });
}

void laplacian_smooth(Mesh& mesh, double lambda, int iterations) {
  std::vector<Vec3> p = positions(mesh);
  for (int it = 0; it < iterations; ++it) {
    std::vector<Vec3> next = p;
    for (auto v : mesh.vertices()) {
      Vec3 c(0, 0, 0);
      int k = 0;
      for (auto w : mesh.vv_range(v)) c += p[w.idx()], ++k;
      if (k) next[v.idx()] = p[v.idx()] + lambda * (c / k - p[v.idx()]);
    }
    p.swap(next);
  }
  set_positions(mesh, p);
}

}  // namespace bmd
