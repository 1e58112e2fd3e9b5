// The filter's kernels (core/filter/kernels.cpp, gather_avx512.cpp): every
// instruction-set variant gives the portable kernels' bits. Each variant is
// forced in turn; one this CPU cannot run is skipped, not passed.
#include "core/filter/kernels.h"

#include "core/filter/bilateral.h"
#include "core/io/io.h"
#include "fixtures.h"

#include <gtest/gtest.h>

using namespace bmd;
using detail::Kernel;

namespace {

const char* name(Kernel k) {
  switch (k) {
    case Kernel::Avx512: return "Avx512";
    case Kernel::Avx512Auto: return "Avx512Auto";
    case Kernel::Avx2: return "Avx2";
    case Kernel::Portable: return "Portable";
    case Kernel::Auto: return "Auto";
  }
  return "?";
}

// Restores the CPU's choice however the test ends.
struct Forced {
  explicit Forced(Kernel k) { detail::force_kernel(k); }
  ~Forced() { detail::force_kernel(Kernel::Auto); }
};

// Positions hash after three steps per case (connected with lists, ball,
// adaptive) on the noisy bunny with kernel `k`.
std::vector<std::uint64_t> run(Kernel k) {
  Forced forced(k);
  EXPECT_EQ(detail::active_kernel(), k);
  static const Mesh base = load_mesh(test::data_path("benchmark/Bunny0.2/Noisy.obj"));
  static const auto topo = std::make_shared<const MeshTopology>(build_topology(base));
  std::vector<std::uint64_t> hashes;
  for (int c = 0; c < 3; ++c) {
    BilateralParams p;
    p.sigma_c = mean_edge_length(base);
    p.sigma_s = 0.3 * p.sigma_c;
    if (c == 1) p.neighbourhood = Neighbourhood::Ball;
    if (c == 2) p.adaptive = true;
    Mesh m = base;
    BilateralFilter filter(topo);
    for (int step = 0; step < 3; ++step) {
      filter.step(m, p);
      hashes.push_back(positions_hash(m));
    }
  }
  return hashes;
}

class KernelVariant : public testing::TestWithParam<Kernel> {};

TEST_P(KernelVariant, GivesThePortableBits) {
  const Kernel k = GetParam();
  if (!detail::cpu_supports(k)) GTEST_SKIP() << "this CPU cannot run the " << name(k) << " kernels";
  const auto portable = run(Kernel::Portable);
  const auto variant = run(k);
  ASSERT_EQ(variant.size(), portable.size());
  for (std::size_t i = 0; i < portable.size(); ++i)
    EXPECT_EQ(variant[i], portable[i]) << name(k) << ", case " << i / 3 << " step " << i % 3;
}

INSTANTIATE_TEST_SUITE_P(All, KernelVariant, testing::Values(Kernel::Avx512, Kernel::Avx512Auto, Kernel::Avx2),
                         [](const auto& info) { return std::string(name(info.param)); });

TEST(Kernels, AutoIsTheBestTheCpuHas) {
  const Kernel best = detail::cpu_supports(Kernel::Avx512)       ? Kernel::Avx512
                      : detail::cpu_supports(Kernel::Avx512Auto) ? Kernel::Avx512Auto
                      : detail::cpu_supports(Kernel::Avx2)       ? Kernel::Avx2
                                                                 : Kernel::Portable;
  EXPECT_EQ(detail::active_kernel(), best);
  EXPECT_TRUE(detail::kernels().avx512_gather == (best == Kernel::Avx512));
}

}  // namespace
