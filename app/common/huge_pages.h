// The programs' heap on 2 MiB pages, in process (bmd, bmd-studio, bmd-bench).
//
// Why: on the 2-core AMD EPYC VM this product is measured on, the first touch
// of a 4 KiB page costs about 15 us, and a 557K-vertex `bmd denoise
// --iterations 5` takes ~105K page faults on glibc's malloc against ~17K with
// 2 MiB pages (user + sys time 3.6 s against 2.0 s; README, Speed).
// How: the programs link mimalloc (Debian's libmimalloc2.0), which then serves
// malloc and operator new for the whole process, and ask it for large OS pages
// (under the kernel's `madvise` THP mode it advises its segments with
// MADV_HUGEPAGE). Nothing restarts and nothing is passed on to children.
// BMD_HUGE_PAGES=0 keeps 4 KiB pages. Sanitizer builds keep the sanitizer's
// allocator and do nothing here.
// Not in the viewer by default: mimalloc 2.0 never decommits memory it got
// as large OS pages, so a long-lived process keeps every phase's peak. At
// 557K vertices that was 250-460 bytes per vertex more after two steps
// (docs/performance.md, Huge pages), and on this session's VM the viewer's
// load and steps were no faster with them. BMD_HUGE_PAGES=1 turns them on.
#pragma once

#include <string>

namespace bmd::app {

// Call first in main(), before threads start and before big allocations:
// asks the allocator for large OS pages when `by_default` and BMD_HUGE_PAGES
// is not 0, or when BMD_HUGE_PAGES=1. Returns whether it did (false without
// mimalloc).
bool use_huge_pages(bool by_default = true);

// Facts for reports (bmd-bench's summary line, the tests).
struct HeapInfo {
  bool mimalloc = false;     // malloc is mimalloc's in this process
  bool large_pages = false;  // and it was asked for large OS pages
  bool advised = false;      // a fresh 32 MiB block sits in a mapping advised for huge pages
  std::string thp_mode;      // /sys/kernel/mm/transparent_hugepage/enabled, e.g. "always [madvise] never"
};
HeapInfo heap_info();

}  // namespace bmd::app
