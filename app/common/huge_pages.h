// The programs' heap on 2 MiB pages, in process (bmd and bmd-bench; bmd-studio
// when asked).
//
// Why: on the 2-core AMD EPYC VM this product is measured on, the first touch
// of a 4 KiB page costs about 15 us, and a 557K-vertex `bmd denoise
// --iterations 5` takes ~105K page faults on glibc's malloc against ~17K with
// 2 MiB pages (user + sys time 3.6 s against 2.0 s; README, Speed).
// How: the programs link mimalloc (Debian's libmimalloc2.0), which then serves
// malloc and operator new for the whole process, and ask it for large OS pages
// (under the kernel's `madvise` THP mode it advises its segments with
// MADV_HUGEPAGE). Nothing restarts and nothing is passed on to children.
// BMD_HUGE_PAGES=0 keeps 4 KiB pages, any other non-empty value asks for 2 MiB
// pages. Sanitizer builds keep the sanitizer's allocator and do nothing here.
// Not in the viewer by default: mimalloc 2.0 never decommits memory it got
// as large OS pages, so a long-lived process keeps every phase's peak: at
// 557K vertices about 420 bytes per vertex more after two steps
// (docs/performance.md, Huge pages). What they buy is cheap first touches,
// which matters where a page fault is slow (15 us on one VM, 3 on another).
#pragma once

#include <string>

namespace bmd::app {

// Call first in main(), before threads start and before big allocations:
// asks the allocator for large OS pages when BMD_HUGE_PAGES is set and not 0,
// or, when it is unset or empty, when `by_default`. Returns whether it did
// (false without mimalloc).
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
