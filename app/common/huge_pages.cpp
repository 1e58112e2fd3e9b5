#include "huge_pages.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>

#if defined(__GLIBC__)
#include <gnu/libc-version.h>
#endif
#if defined(__linux__)
#include <sys/auxv.h>
#endif
#include <limits.h>
#include <unistd.h>

namespace bmd::app {

namespace {

constexpr const char* kTunable = "glibc.malloc.hugetlb";
// Set for the second start only: no environment filtering can make a loop.
constexpr const char* kRestartMarker = "BMD_HUGE_PAGES_RESTARTED";

}  // namespace

StartEnv current_start_env() {
  StartEnv e;
  e.tunables = std::getenv("GLIBC_TUNABLES");
  e.opt_out = std::getenv("BMD_HUGE_PAGES");
  e.ld_preload = std::getenv("LD_PRELOAD");
  e.restarted = std::getenv(kRestartMarker);
#if defined(__linux__)
  e.secure = getauxval(AT_SECURE) != 0;
  e.via_loader = getauxval(AT_BASE) == 0;  // started as `ld.so PROGRAM`: the kernel loaded no interpreter
#endif
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  e.thp_mode.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
#if defined(__GLIBC__)
  std::sscanf(gnu_get_libc_version(), "%d.%d", &e.glibc_major, &e.glibc_minor);
#endif
  return e;
}

std::optional<std::string> huge_page_tunables(const StartEnv& env) {
  if (env.restarted) return std::nullopt;
  if (env.tunables && std::strstr(env.tunables, kTunable)) return std::nullopt;
  if (env.opt_out && std::strcmp(env.opt_out, "0") == 0) return std::nullopt;
  if (env.ld_preload && *env.ld_preload) return std::nullopt;
  if (env.secure || env.via_loader) return std::nullopt;
  if (env.thp_mode.find("[madvise]") == std::string::npos) return std::nullopt;
  if (env.glibc_major < 2 || (env.glibc_major == 2 && env.glibc_minor < 35)) return std::nullopt;
  std::string value = env.tunables && *env.tunables ? std::string(env.tunables) + ":" : std::string();
  return value + kTunable + "=1";
}

void use_huge_pages(char** argv) {
#if defined(__linux__) && defined(__GLIBC__)
  if (kSanitizerBuild) return;
  const StartEnv env = current_start_env();
  const std::optional<std::string> value = huge_page_tunables(env);
  // The second start: leave the environment as the user had it, but for the tunable.
  if (env.restarted) unsetenv(kRestartMarker);
  if (!value) return;
  // The program's own path (not /proc/self/exe, which would name the process "exe").
  char path[PATH_MAX];
  const ssize_t len = readlink("/proc/self/exe", path, sizeof path - 1);
  if (len <= 0) return;
  path[len] = '\0';
  if (std::strstr(path, " (deleted)")) return;  // replaced since it started (a rebuild): run as is
  const char* old = std::getenv("GLIBC_TUNABLES");
  const std::string saved = old ? old : "";
  if (setenv("GLIBC_TUNABLES", value->c_str(), 1) != 0 || setenv(kRestartMarker, "1", 1) != 0) return;
  execv(path, argv);
  // Still here: the exec failed. Carry on as started.
  if (old) setenv("GLIBC_TUNABLES", saved.c_str(), 1);
  else unsetenv("GLIBC_TUNABLES");
  unsetenv(kRestartMarker);
#else
  (void)argv;
#endif
}

bool huge_pages_in_use() {
  std::ifstream f("/proc/self/smaps");
  std::string line;
  bool in_heap = false;
  while (std::getline(f, line)) {
    if (line.find(" [heap]") != std::string::npos) in_heap = true;
    else if (in_heap && line.rfind("VmFlags:", 0) == 0) return (line + " ").find(" hg ") != std::string::npos;
  }
  return false;
}

}  // namespace bmd::app
