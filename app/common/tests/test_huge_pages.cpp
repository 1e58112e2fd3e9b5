// The programs' heap: mimalloc serves malloc, and its large blocks are advised
// for huge pages unless BMD_HUGE_PAGES=0. Run through a probe program so each
// case starts a fresh process (the option is process-wide).
#include "huge_pages.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

std::string probe(const std::string& env_args, const std::string& args = "") {
  std::string cmd = "env -u LD_PRELOAD -u BMD_HUGE_PAGES " + env_args + " " + BMD_HUGE_PAGES_PROBE + " " + args;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return "popen failed";
  std::string out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  pclose(p);
  return out;
}

bool thp_advisable() {
  const std::string mode = bmd::app::heap_info().thp_mode;
  return mode.find("[madvise]") != std::string::npos || mode.find("[always]") != std::string::npos;
}

}  // namespace

#ifdef BMD_HAVE_MIMALLOC

TEST(HugePages, MallocIsMimallocWithLargePages) {
  EXPECT_EQ(probe(""), thp_advisable() ? "mimalloc=1 large_pages=1 advised=1\n"
                                       : "mimalloc=1 large_pages=1 advised=0\n");
}

TEST(HugePages, OptOutKeepsSmallPages) {
  EXPECT_EQ(probe("BMD_HUGE_PAGES=0"), "mimalloc=1 large_pages=0 advised=0\n");
}

TEST(HugePages, TheViewerKeepsSmallPagesUnlessAsked) {
  EXPECT_EQ(probe("", "--viewer"), "mimalloc=1 large_pages=0 advised=0\n");
  EXPECT_EQ(probe("BMD_HUGE_PAGES=1", "--viewer"), thp_advisable() ? "mimalloc=1 large_pages=1 advised=1\n"
                                                                  : "mimalloc=1 large_pages=1 advised=0\n");
  // Empty is unset: each program's default.
  EXPECT_EQ(probe("BMD_HUGE_PAGES=", "--viewer"), "mimalloc=1 large_pages=0 advised=0\n");
  EXPECT_EQ(probe("BMD_HUGE_PAGES=").substr(0, 24), "mimalloc=1 large_pages=1");
}

TEST(HugePages, AdvisedInThisProcessToo) {
  if (!thp_advisable()) GTEST_SKIP() << "the kernel's THP mode takes no advice";
  if (std::getenv("BMD_HUGE_PAGES")) GTEST_SKIP() << "BMD_HUGE_PAGES is set in the test's environment";
  ASSERT_TRUE(bmd::app::use_huge_pages());
  EXPECT_TRUE(bmd::app::heap_info().advised);
}

#else

TEST(HugePages, SanitizerBuildKeepsItsAllocator) {
  GTEST_SKIP() << "built without mimalloc (sanitizer build): nothing to check";
}

#endif
