// The filter's kernels: e^x, the order-free sums of a neighbourhood's
// weights, each compiled for several instruction sets, and the choice among
// them. Model units throughout (t^2 and h as the caller measured them).
//
// Compiled with -fno-trapping-math -ffp-contract=off (core/CMakeLists.txt):
// the first lets GCC turn the selects into vector blends, the second keeps
// multiply-adds apart so that every variant gives the same bits.
#include "core/filter/kernels.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <immintrin.h>
#include <limits>

namespace bmd::detail {
namespace {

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
__attribute__((always_inline)) inline void weighted_sums_body(const double* t2, const double* h, int n, int padded,
                                                            double a, double b, int rho_exp, double* w, double* wh,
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
__attribute__((always_inline)) inline double order_free_sum_body(const double* x, int n) {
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


// The portable loops, compiled once per instruction set. (These were
// target_clones; explicit variants let a test run each one on a CPU that has
// them, instead of only the one the loader picks.)
__attribute__((target("avx512f"))) void weighted_sums_avx512f(const double* t2, const double* h, int n, int padded,
                                                            double a, double b, int rho_exp, double* w, double* wh,
                                                            double* sum_wh, double* sum_w) {
  weighted_sums_body(t2, h, n, padded, a, b, rho_exp, w, wh, sum_wh, sum_w);
}
__attribute__((target("avx2"))) void weighted_sums_avx2(const double* t2, const double* h, int n, int padded, double a,
                                                      double b, int rho_exp, double* w, double* wh, double* sum_wh,
                                                      double* sum_w) {
  weighted_sums_body(t2, h, n, padded, a, b, rho_exp, w, wh, sum_wh, sum_w);
}
void weighted_sums_portable(const double* t2, const double* h, int n, int padded, double a, double b, int rho_exp,
                            double* w, double* wh, double* sum_wh, double* sum_w) {
  weighted_sums_body(t2, h, n, padded, a, b, rho_exp, w, wh, sum_wh, sum_w);
}
__attribute__((target("avx512f"))) double order_free_sum_avx512f(const double* x, int n) {
  return order_free_sum_body(x, n);
}
__attribute__((target("avx2"))) double order_free_sum_avx2(const double* x, int n) { return order_free_sum_body(x, n); }
double order_free_sum_portable(const double* x, int n) { return order_free_sum_body(x, n); }

std::atomic<Kernel> g_forced{Kernel::Auto};

// The hand-written AVX-512 kernels also need BW, VL (the list gathers) and BMI.
bool has_avx512_full() {
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
         __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("bmi");
}

}  // namespace

bool cpu_supports(Kernel k) {
  __builtin_cpu_init();
  switch (k) {
    case Kernel::Avx512: return has_avx512_full();
    case Kernel::Avx512Auto: return __builtin_cpu_supports("avx512f");
    case Kernel::Avx2: return __builtin_cpu_supports("avx2");
    case Kernel::Auto:
    case Kernel::Portable: return true;
  }
  return false;
}

void force_kernel(Kernel k) { g_forced.store(k, std::memory_order_relaxed); }

Kernel active_kernel() {
  const Kernel forced = g_forced.load(std::memory_order_relaxed);
  if (forced != Kernel::Auto && cpu_supports(forced)) return forced;
  // The order the loader's target_clones resolution used: AVX-512 F, AVX2, baseline.
  for (Kernel k : {Kernel::Avx512, Kernel::Avx512Auto, Kernel::Avx2})
    if (cpu_supports(k)) return k;
  return Kernel::Portable;
}

Kernels kernels() {
  switch (active_kernel()) {
    case Kernel::Avx512: return {weighted_sums_avx512, order_free_sum_avx512f, true};
    case Kernel::Avx512Auto: return {weighted_sums_avx512f, order_free_sum_avx512f, false};
    case Kernel::Avx2: return {weighted_sums_avx2, order_free_sum_avx2, false};
    default: return {weighted_sums_portable, order_free_sum_portable, false};
  }
}

}  // namespace bmd::detail
