// Test helper: starts as a program of the project does, then prints whether
// malloc was asked for huge pages, GLIBC_TUNABLES and its own arguments.
#include "huge_pages.h"

#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  bmd::app::use_huge_pages(argv);
  const char* t = std::getenv("GLIBC_TUNABLES");
  std::printf("%d|%s|", bmd::app::huge_pages_in_use() ? 1 : 0, t ? t : "(unset)");
  for (int i = 1; i < argc; ++i) std::printf("%s%s", argv[i], i + 1 < argc ? " " : "");
  std::printf("\n");
  return 0;
}
