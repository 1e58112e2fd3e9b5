#include "huge_pages.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <string>

using bmd::app::huge_page_tunables;
using bmd::app::StartEnv;

namespace {

StartEnv capable() {
  StartEnv e;
  e.thp_mode = "always [madvise] never\n";
  e.glibc_major = 2;
  e.glibc_minor = 36;
  return e;
}

// Output of the probe program run under `env_prefix` (an `env ...` command).
std::string probe(const std::string& env_prefix) {
  std::string cmd = env_prefix + " " + BMD_HUGE_PAGES_PROBE + " first 'second arg'";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return "popen failed";
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = pclose(p);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) out += " (exit " + std::to_string(status) + ")";
  return out;
}

}  // namespace

TEST(HugePages, AddsTheTunableWhenTheSystemCanUseIt) {
  EXPECT_EQ(huge_page_tunables(capable()), "glibc.malloc.hugetlb=1");
  StartEnv e = capable();
  e.thp_mode = "[always] madvise never";
  EXPECT_EQ(huge_page_tunables(e), "glibc.malloc.hugetlb=1");
  e.tunables = "glibc.malloc.arena_max=2";  // the user's own tunables are kept
  EXPECT_EQ(huge_page_tunables(e), "glibc.malloc.arena_max=2:glibc.malloc.hugetlb=1");
  e.tunables = "";
  EXPECT_EQ(huge_page_tunables(e), "glibc.malloc.hugetlb=1");
}

TEST(HugePages, LeavesTheProcessAloneOtherwise) {
  StartEnv e = capable();
  e.tunables = "glibc.malloc.hugetlb=0";  // the user's choice, or the second start
  EXPECT_FALSE(huge_page_tunables(e));
  e = capable();
  e.opt_out = "0";
  EXPECT_FALSE(huge_page_tunables(e));
  e.opt_out = "1";
  EXPECT_TRUE(huge_page_tunables(e));
  e = capable();
  e.thp_mode = "always madvise [never]";
  EXPECT_FALSE(huge_page_tunables(e));
  e.thp_mode = "";  // no such file: no THP in this kernel
  EXPECT_FALSE(huge_page_tunables(e));
  e = capable();
  e.glibc_minor = 34;  // the tunable came with 2.35
  EXPECT_FALSE(huge_page_tunables(e));
  e = capable();
  e.ld_preload = "/usr/libexec/valgrind/vgpreload_core-amd64-linux.so";
  EXPECT_FALSE(huge_page_tunables(e));
}

TEST(HugePages, TheProgramRestartsOnceWithItsArguments) {
  // What this machine allows decides what the probe must print.
  StartEnv here = bmd::app::current_start_env();
  here.tunables = nullptr;
  here.opt_out = nullptr;
#if defined(__SANITIZE_ADDRESS__)
  const bool capable_here = false;  // sanitizer builds never restart (their runtime owns malloc)
#else
  const bool capable_here = huge_page_tunables(here).has_value();
#endif
  EXPECT_EQ(probe("env -u GLIBC_TUNABLES -u BMD_HUGE_PAGES"),
            capable_here ? "1|glibc.malloc.hugetlb=1|first second arg\n" : "0|(unset)|first second arg\n");
  EXPECT_EQ(probe("env -u GLIBC_TUNABLES -u BMD_HUGE_PAGES GLIBC_TUNABLES=glibc.malloc.arena_max=4"),
            capable_here ? "1|glibc.malloc.arena_max=4:glibc.malloc.hugetlb=1|first second arg\n"
                         : "0|glibc.malloc.arena_max=4|first second arg\n");
  EXPECT_EQ(probe("env -u GLIBC_TUNABLES BMD_HUGE_PAGES=0"), "0|(unset)|first second arg\n");
  EXPECT_EQ(probe("env GLIBC_TUNABLES=glibc.malloc.hugetlb=0"), "0|glibc.malloc.hugetlb=0|first second arg\n");
}
