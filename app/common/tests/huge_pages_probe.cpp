// Test helper: starts as a program of the project does, then prints whether
// malloc's heap is on huge pages, GLIBC_TUNABLES, the restart marker, and its
// arguments (argv[0] included), each in brackets.
#include "huge_pages.h"

#include <cstdio>
#include <cstdlib>
#include <vector>

int main(int argc, char** argv) {
  bmd::app::use_huge_pages(argv);
  // Grow the heap (small blocks stay below malloc's mmap threshold), so it has a mapping to look at.
  std::vector<void*> blocks;
  for (int i = 0; i < 4096; ++i) blocks.push_back(std::malloc(1024));
  const char* t = std::getenv("GLIBC_TUNABLES");
  const char* marker = std::getenv("BMD_HUGE_PAGES_RESTARTED");
  std::printf("%d|%s|%s|", bmd::app::huge_pages_in_use() ? 1 : 0, t ? t : "(unset)", marker ? marker : "(unset)");
  for (int i = 0; i < argc; ++i) std::printf("[%s]", argv[i]);
  std::printf("\n");
  for (void* b : blocks) std::free(b);
  return 0;
}
