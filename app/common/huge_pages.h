// Start-up policy shared by bmd, bmd-studio and bmd-bench: malloc backed by
// transparent huge pages.
//
// Why: on the 2-core VMs this product is measured on, the first touch of a
// 4 KiB page costs about 15 us (a 2.2M-vertex `bmd denoise` spent half of its
// 15 s in page faults). glibc 2.35 and later back malloc's memory with 2 MiB
// pages when the tunable glibc.malloc.hugetlb=1 is set, but reads tunables only
// when a process starts, so the program executes itself once more with it set.
// Opt out with BMD_HUGE_PAGES=0.
#pragma once

#include <optional>
#include <string>

namespace bmd::app {

// What the process starts with: GLIBC_TUNABLES, BMD_HUGE_PAGES and LD_PRELOAD
// (null when unset), the kernel's THP mode (the text of
// /sys/kernel/mm/transparent_hugepage/enabled, e.g. "always [madvise] never")
// and glibc's version.
struct StartEnv {
  const char* tunables = nullptr;
  const char* opt_out = nullptr;
  const char* ld_preload = nullptr;
  std::string thp_mode;
  int glibc_major = 0, glibc_minor = 0;
};

// This process's.
StartEnv current_start_env();

// The GLIBC_TUNABLES value to execute again with, or nothing: no when the
// tunable is already there (set by the user, or this is the second start),
// BMD_HUGE_PAGES=0, the kernel's THP is off or unknown, glibc is older than
// 2.35, or the program runs under Valgrind (its preload: a new image would run
// outside it).
std::optional<std::string> huge_page_tunables(const StartEnv& env);

// Call first in main(), before any thread starts: executes the program again
// with glibc.malloc.hugetlb=1 when huge_page_tunables says so. Returns (having
// done nothing) otherwise, in sanitizer builds, or if the exec fails.
void use_huge_pages(char** argv);

// Whether malloc in this process was asked for huge pages (for reports).
bool huge_pages_in_use();

}  // namespace bmd::app
