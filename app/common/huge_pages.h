// Start-up policy shared by bmd, bmd-studio and bmd-bench: malloc backed by
// transparent huge pages.
//
// Why: on the 2-core VMs this product is measured on, the first touch of a
// 4 KiB page costs about 15 us (a 2.2M-vertex `bmd denoise` spent half of its
// 15 s in page faults). In the kernel's `madvise` THP mode, glibc 2.35 and
// later back malloc's memory with 2 MiB pages when the tunable
// glibc.malloc.hugetlb=1 is set, but read tunables only when a process starts,
// so the program executes itself once more with it set. BMD_HUGE_PAGES=0
// turns this off (for debuggers, say, which see the second start).
#pragma once

#include <optional>
#include <string>

namespace bmd::app {

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kSanitizerBuild = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
inline constexpr bool kSanitizerBuild = true;
#else
inline constexpr bool kSanitizerBuild = false;
#endif
#else
inline constexpr bool kSanitizerBuild = false;
#endif

// What the process starts with: GLIBC_TUNABLES, BMD_HUGE_PAGES, LD_PRELOAD and
// the restart marker (null when unset), whether it runs with elevated
// privileges (AT_SECURE: glibc then drops tunables) or was started through the
// dynamic loader by name (then /proc/self/exe is the loader), the kernel's THP
// mode (the text of /sys/kernel/mm/transparent_hugepage/enabled, e.g.
// "always [madvise] never") and glibc's version.
struct StartEnv {
  const char* tunables = nullptr;
  const char* opt_out = nullptr;
  const char* ld_preload = nullptr;
  const char* restarted = nullptr;
  bool secure = false;
  bool via_loader = false;
  std::string thp_mode;
  int glibc_major = 0, glibc_minor = 0;
};

// This process's.
StartEnv current_start_env();

// The GLIBC_TUNABLES value to execute again with, or nothing when any of these
// holds: this is already the second start; the tunable is there (the user's
// choice); BMD_HUGE_PAGES=0; anything is preloaded (Valgrind, heaptrack and
// the like would lose the run to the new image); the process is privileged or
// was started through the loader; the THP mode is not `madvise` (`always`
// needs no advice, `never` takes none); glibc is older than 2.35.
std::optional<std::string> huge_page_tunables(const StartEnv& env);

// Call first in main(), before any thread starts: executes the program again
// (same path, so the same process name, and the same arguments) with
// glibc.malloc.hugetlb=1 when huge_page_tunables says so. Returns (having
// done nothing) otherwise, in sanitizer builds, or if the exec fails.
void use_huge_pages(char** argv);

// Whether malloc's heap in this process is advised for huge pages (the "hg"
// flag of its [heap] mapping in /proc/self/smaps): the fact, for reports.
bool huge_pages_in_use();

}  // namespace bmd::app
