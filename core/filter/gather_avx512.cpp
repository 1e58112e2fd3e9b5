// The candidate-list gather with AVX-512, eight entries at a time (declared
// and described in lists.h). Model units. Compiled with the filter's flags
// (core/CMakeLists.txt): no FMA contraction, so the bits equal listed_gather's.
#include "core/filter/lists.h"

#include <bit>
#include <immintrin.h>

namespace bmd::detail {
namespace {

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

}  // namespace

template <class Delta>
BMD_GATHER_TARGET int listed_gather_avx512(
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

template BMD_GATHER_TARGET int listed_gather_avx512(const std::int16_t*, const std::uint8_t*, const ListHead&, int,
                                                    const double*, const Centre&, double*, double*, double*, double*);
template BMD_GATHER_TARGET int listed_gather_avx512(const std::int32_t*, const std::uint8_t*, const ListHead&, int,
                                                    const double*, const Centre&, double*, double*, double*, double*);

}  // namespace bmd::detail
