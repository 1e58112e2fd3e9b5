// The filter's arithmetic kernels (internal header, not installed): the
// weights w = exp(-t^2 a - h^2 b) of a neighbourhood and their order-free
// sums. Units: whatever the caller's positions are in (model units); a and b
// are 1 / (2 sigma^2) in the inverse square of those units.
//
// Every kernel exists in several instruction sets that give the same bits:
// integer and exact IEEE operations only, no FMA contraction (see the compile
// flags in core/CMakeLists.txt). Which one runs is chosen once from the CPU;
// tests can force each (force_kernel) to check that they agree.
#pragma once

#include <cstdint>

namespace bmd::detail {

enum class Kernel {
  Auto,       // the fastest this CPU has (what the product runs)
  Avx512,     // hand-written AVX-512 sums and list gathers
  Avx512Auto, // the portable loops compiled for AVX-512 F (auto-vectorised)
  Avx2,       // the portable loops compiled for AVX2
  Portable,   // the portable loops for baseline x86-64
};

// True if this CPU can run `k` (Auto and Portable always).
bool cpu_supports(Kernel k);
// Tests only: makes every later step use `k` (Auto restores the CPU's choice).
// Throws nothing; a kernel the CPU lacks falls back to the CPU's choice.
void force_kernel(Kernel k);
// The kernel steps use now (never Auto).
Kernel active_kernel();

// For the neighbours k < n (arrays padded to `padded`, a multiple of 8, with
// finite values): w_k = exp(-t2_k a - h_k^2 b) into w, w_k h_k into wh, and
// the sums of w_k h_k and of w_k, each term rounded to one fixed-point grid
// and the integers added exactly, so that the sums do not depend on the order
// of the neighbours (a cached list and a fresh search give them in different
// orders). NaN if a term is not finite. rho < 2^(rho_exp - 1).
using WeightedSums = void (*)(const double* t2, const double* h, int n, int padded, double a, double b,
                              int rho_exp, double* w, double* wh, double* sum_wh, double* sum_w);
// The same order-free sum of x[0..n) (the adaptive mode's moments).
using OrderFreeSum = double (*)(const double* x, int n);

struct Kernels {
  WeightedSums weighted_sums;
  OrderFreeSum order_free_sum;
  bool avx512_gather;  // read candidate lists with listed_gather_avx512
};
// The kernels of active_kernel().
Kernels kernels();

}  // namespace bmd::detail
