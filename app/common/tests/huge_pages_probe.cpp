// Test helper: starts as the programs do (as the viewer does with
// --viewer), then prints heap_info() as "mimalloc=M large_pages=L advised=A".
#include "huge_pages.h"

#include <cstdio>
#include <cstring>

int main(int argc, char** argv) {
  const bool viewer = argc > 1 && std::strcmp(argv[1], "--viewer") == 0;
  bmd::app::use_huge_pages(!viewer);
  const bmd::app::HeapInfo h = bmd::app::heap_info();
  std::printf("mimalloc=%d large_pages=%d advised=%d\n", h.mimalloc, h.large_pages, h.advised);
  return 0;
}
