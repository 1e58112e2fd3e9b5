// In-process huge pages through mimalloc (huge_pages.h says why).
#include "huge_pages.h"

#ifdef BMD_HAVE_MIMALLOC
#include <mimalloc.h>
#endif

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

namespace bmd::app {

bool use_huge_pages(bool by_default) {
#ifdef BMD_HAVE_MIMALLOC
  const char* opt = std::getenv("BMD_HUGE_PAGES");
  const bool on = opt && *opt ? std::strcmp(opt, "0") != 0 : by_default;
  if (!on) return false;
  mi_option_set_enabled(mi_option_large_os_pages, true);
  return true;
#else
  (void)by_default;
  return false;
#endif
}

namespace {

// Whether the mapping holding `p` has the "hg" (MADV_HUGEPAGE) flag.
bool mapping_advised(const void* p) {
  const auto addr = reinterpret_cast<std::uintptr_t>(p);
  std::ifstream f("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(f, line)) {
    std::uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    // A mapping's first line: "lo-hi perms offset dev inode [path]".
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      inside = lo <= addr && addr < hi;
      continue;
    }
    if (inside && line.rfind("VmFlags:", 0) == 0) return line.find(" hg") != std::string::npos;
  }
  return false;
}

}  // namespace

HeapInfo heap_info() {
  HeapInfo h;
  std::ifstream thp("/sys/kernel/mm/transparent_hugepage/enabled");
  std::getline(thp, h.thp_mode);
  // Above mimalloc's large-object limit (16 MiB), so the block gets a segment of
  // its own, made now (the first segment predates main and use_huge_pages).
  constexpr std::size_t kBlock = 32u << 20;
  std::unique_ptr<char[]> block(new char[kBlock]);
  block[0] = 1;  // commit its first page, as a real buffer would
#ifdef BMD_HAVE_MIMALLOC
  h.mimalloc = mi_is_in_heap_region(block.get());
  h.large_pages = mi_option_is_enabled(mi_option_large_os_pages);
#endif
  h.advised = mapping_advised(block.get());
  return h;
}

}  // namespace bmd::app
