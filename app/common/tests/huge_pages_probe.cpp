// Test helper: starts as the programs do, then prints heap_info() as
// "mimalloc=M large_pages=L advised=A".
#include "huge_pages.h"

#include <cstdio>

int main() {
  bmd::app::use_huge_pages();
  const bmd::app::HeapInfo h = bmd::app::heap_info();
  std::printf("mimalloc=%d large_pages=%d advised=%d\n", h.mimalloc, h.large_pages, h.advised);
  return 0;
}
