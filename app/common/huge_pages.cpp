#include "huge_pages.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>

#if defined(__GLIBC__)
#include <gnu/libc-version.h>
#endif
#include <unistd.h>

namespace bmd::app {

namespace {

constexpr const char* kTunable = "glibc.malloc.hugetlb";

bool has_tunable(const char* tunables) { return tunables && std::strstr(tunables, kTunable); }

}  // namespace

StartEnv current_start_env() {
  StartEnv e;
  e.tunables = std::getenv("GLIBC_TUNABLES");
  e.opt_out = std::getenv("BMD_HUGE_PAGES");
  e.ld_preload = std::getenv("LD_PRELOAD");
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  e.thp_mode.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
#if defined(__GLIBC__)
  std::sscanf(gnu_get_libc_version(), "%d.%d", &e.glibc_major, &e.glibc_minor);
#endif
  return e;
}

std::optional<std::string> huge_page_tunables(const StartEnv& env) {
  if (has_tunable(env.tunables)) return std::nullopt;
  if (env.opt_out && std::strcmp(env.opt_out, "0") == 0) return std::nullopt;
  if (env.ld_preload && std::strstr(env.ld_preload, "vgpreload")) return std::nullopt;
  // "[always]" or "[madvise]" is the mode in force; glibc's tunable madvises.
  if (env.thp_mode.find("[always]") == std::string::npos && env.thp_mode.find("[madvise]") == std::string::npos)
    return std::nullopt;
  if (env.glibc_major < 2 || (env.glibc_major == 2 && env.glibc_minor < 35)) return std::nullopt;
  std::string value = env.tunables && *env.tunables ? std::string(env.tunables) + ":" : std::string();
  return value + kTunable + "=1";
}

void use_huge_pages(char** argv) {
#if defined(__linux__) && defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
  const std::optional<std::string> value = huge_page_tunables(current_start_env());
  if (!value) return;
  const char* old = std::getenv("GLIBC_TUNABLES");
  const std::string saved = old ? old : "";
  if (setenv("GLIBC_TUNABLES", value->c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Still here: the exec failed (no /proc, say). Carry on as started.
  if (old) setenv("GLIBC_TUNABLES", saved.c_str(), 1);
  else unsetenv("GLIBC_TUNABLES");
#else
  (void)argv;
#endif
}

bool huge_pages_in_use() {
  const char* t = std::getenv("GLIBC_TUNABLES");
  return t && std::strstr(t, "glibc.malloc.hugetlb=1");
}

}  // namespace bmd::app
