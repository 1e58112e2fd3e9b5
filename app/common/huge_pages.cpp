// In-process huge pages through mimalloc (huge_pages.h says why).
#include "huge_pages.h"

#ifdef BMD_HAVE_MIMALLOC
#include <mimalloc.h>
#endif

#include <sys/mman.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <new>
#include <sstream>
#include <cerrno>

#ifdef BMD_HAVE_MIMALLOC
namespace {

// Set by use_huge_pages(); read by every mmap of the process.
std::atomic<bool> advise_big_maps{false};

// mimalloc 2.0 advises its segments only when it maps them at an aligned
// hint, and it gives no hint above 1 GiB (for ASLR): a block of 1 GiB or more
// (the self-intersection finder's triangles and planes at 8.9M vertices, 1.2
// GB each) lands on 4 KiB pages, whose faults cost ~4 s per GB on this VM
// against ~0.3 s on 2 MiB pages. So blocks that big are advised here.
constexpr std::size_t kBigMap = std::size_t{1} << 30;

}  // namespace

// The executable's mmap takes the place of libc's for mimalloc (and every
// other library): the same system call, then the advice for the big
// anonymous private mappings only, and only once use_huge_pages() ran.
extern "C" void* mmap(void* addr, std::size_t len, int prot, int flags, int fd, off_t offset) noexcept {
  // syscall() returns -1 (MAP_FAILED) and sets errno as libc's mmap does.
  void* p = reinterpret_cast<void*>(syscall(SYS_mmap, addr, len, prot, flags, fd, offset));
  if (p != MAP_FAILED && len >= kBigMap && (flags & MAP_ANONYMOUS) && (flags & MAP_PRIVATE) && !(flags & MAP_FIXED) &&
      (prot & PROT_WRITE) && advise_big_maps.load(std::memory_order_relaxed)) {
    const int saved = errno;
    madvise(p, len, MADV_HUGEPAGE);  // a hint: failure leaves 4 KiB pages
    errno = saved;
  }
  return p;
}
#endif

namespace bmd::app {

bool use_huge_pages() {
#ifdef BMD_HAVE_MIMALLOC
  const char* opt = std::getenv("BMD_HUGE_PAGES");
  if (opt && std::strcmp(opt, "0") == 0) return false;
  mi_option_set_enabled(mi_option_large_os_pages, true);
  advise_big_maps.store(true, std::memory_order_relaxed);
  return true;
#else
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
  // Above 1 GiB, where mimalloc does not advise by itself (see mmap above).
  // Reserved, not touched: its pages are never faulted in.
  constexpr std::size_t kBig = std::size_t{5} << 28;  // 1.25 GiB
  std::unique_ptr<char[]> big(new (std::nothrow) char[kBig]);
  h.advised_big = big && mapping_advised(big.get());
  return h;
}

}  // namespace bmd::app
