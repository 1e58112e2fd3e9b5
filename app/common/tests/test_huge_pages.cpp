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

// Output of the probe program run as `env -u LD_PRELOAD <env_args> probe`,
// with two arguments, one holding a space. Preloads are cleared: a tool's
// (Valgrind's) is not passed on to the probe anyway.
std::string probe(const std::string& env_args) {
  std::string cmd = "env -u LD_PRELOAD " + env_args + " " + BMD_HUGE_PAGES_PROBE + " first 'second arg'";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return "popen failed";
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = pclose(p);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) out += " (exit " + std::to_string(status) + ")";
  return out;
}

const std::string kArgs = std::string("[") + BMD_HUGE_PAGES_PROBE + "][first][second arg]\n";

}  // namespace

TEST(HugePages, AddsTheTunableWhenTheSystemCanUseIt) {
  EXPECT_EQ(huge_page_tunables(capable()), "glibc.malloc.hugetlb=1");
  StartEnv e = capable();
  e.tunables = "glibc.malloc.arena_max=2";  // the user's own tunables are kept
  EXPECT_EQ(huge_page_tunables(e), "glibc.malloc.arena_max=2:glibc.malloc.hugetlb=1");
  e.tunables = "";
  EXPECT_EQ(huge_page_tunables(e), "glibc.malloc.hugetlb=1");
  e.ld_preload = "";  // set but empty: nothing preloaded
  EXPECT_EQ(huge_page_tunables(e), "glibc.malloc.hugetlb=1");
  e.opt_out = "1";
  EXPECT_EQ(huge_page_tunables(e), "glibc.malloc.hugetlb=1");
}

TEST(HugePages, LeavesTheProcessAloneOtherwise) {
  auto without = [](auto change) {
    StartEnv e = capable();
    change(e);
    return huge_page_tunables(e).has_value();
  };
  EXPECT_FALSE(without([](StartEnv& e) { e.restarted = "1"; }));                    // the second start
  EXPECT_FALSE(without([](StartEnv& e) { e.tunables = "glibc.malloc.hugetlb=0"; }));  // the user's choice
  EXPECT_FALSE(without([](StartEnv& e) { e.opt_out = "0"; }));
  EXPECT_FALSE(without([](StartEnv& e) { e.ld_preload = "/usr/libexec/valgrind/vgpreload_core-amd64-linux.so"; }));
  EXPECT_FALSE(without([](StartEnv& e) { e.ld_preload = "libheaptrack_preload.so"; }));
  EXPECT_FALSE(without([](StartEnv& e) { e.secure = true; }));      // setuid: glibc drops tunables
  EXPECT_FALSE(without([](StartEnv& e) { e.via_loader = true; }));  // /proc/self/exe is ld.so
  EXPECT_FALSE(without([](StartEnv& e) { e.thp_mode = "[always] madvise never"; }));  // glibc adds nothing then
  EXPECT_FALSE(without([](StartEnv& e) { e.thp_mode = "always madvise [never]"; }));
  EXPECT_FALSE(without([](StartEnv& e) { e.thp_mode = ""; }));  // no such file: no THP in this kernel
  EXPECT_FALSE(without([](StartEnv& e) { e.glibc_minor = 34; }));  // the tunable came with 2.35
}

TEST(HugePages, TheProgramRestartsOnceWithItsArgumentsAndGetsHugePages) {
  // What this machine allows decides what the probe must print.
  StartEnv here = bmd::app::current_start_env();
  here.tunables = here.opt_out = here.ld_preload = here.restarted = nullptr;
  const bool capable_here = !bmd::app::kSanitizerBuild && huge_page_tunables(here).has_value();
  const std::string on = capable_here ? "1|" : "0|";
  EXPECT_EQ(probe("-u GLIBC_TUNABLES -u BMD_HUGE_PAGES -u BMD_HUGE_PAGES_RESTARTED"),
            on + (capable_here ? "glibc.malloc.hugetlb=1" : "(unset)") + "|(unset)|" + kArgs);
  EXPECT_EQ(probe("-u GLIBC_TUNABLES -u BMD_HUGE_PAGES GLIBC_TUNABLES=glibc.malloc.arena_max=4"),
            on + (capable_here ? "glibc.malloc.arena_max=4:glibc.malloc.hugetlb=1" : "glibc.malloc.arena_max=4") +
                "|(unset)|" + kArgs);
  EXPECT_EQ(probe("-u GLIBC_TUNABLES BMD_HUGE_PAGES=0"), "0|(unset)|(unset)|" + kArgs);
  EXPECT_EQ(probe("GLIBC_TUNABLES=glibc.malloc.hugetlb=0"), "0|glibc.malloc.hugetlb=0|(unset)|" + kArgs);
}
