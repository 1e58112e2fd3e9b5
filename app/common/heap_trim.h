// Freed heap memory back to the OS, for programs that hold big temporaries
// once (a load) and then live on with much less (the viewer).
//
// Why: the heap (mimalloc, huge_pages.h) keeps what a phase freed mapped for
// the next allocation, which is what the steps want, but after a load of a
// big mesh that is hundreds of bytes per vertex the process never needs
// again. How: mimalloc's mi_collect(true) (glibc's malloc_trim(0) in
// sanitizer builds); the next allocation that needs the pages faults them in
// again.
#pragma once

#include <cstddef>

namespace bmd::app {

// Returns the freed memory the allocator holds to the OS. Safe from any
// thread at any time; costs milliseconds.
void release_freed_memory();

}  // namespace bmd::app
