// Freed heap memory back to the OS (heap_trim.h says why).
#include "heap_trim.h"

#ifdef BMD_HAVE_MIMALLOC
#include <mimalloc.h>
#else
#include <malloc.h>
#endif

namespace bmd::app {

void release_freed_memory() {
#ifdef BMD_HAVE_MIMALLOC
  mi_collect(true);
#elif defined(__GLIBC__)
  malloc_trim(0);
#endif
}

}  // namespace bmd::app
