// Whole work items on TBB's pool, for callers outside bmd_core that have a
// list of independent jobs (a sweep's settings).
#pragma once

#include <cstddef>
#include <functional>

namespace bmd {

// Runs fn(i) for every i in [0, n), each item whole on one thread, on up to
// `threads` threads (0: all hardware threads). Returns when all are done; an
// exception from fn is rethrown here (fn should catch what it can report).
void for_each_item(std::size_t n, int threads, const std::function<void(std::size_t)>& fn);

}  // namespace bmd
