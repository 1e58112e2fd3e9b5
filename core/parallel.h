// Deterministic parallel loops for bmd_core (internal header).
#pragma once

#include "io/io.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>

namespace bmd::detail {

// 0 = all hardware threads.
inline int resolve_threads(int requested) {
  if (requested > 0) return requested;
  unsigned hw = std::thread::hardware_concurrency();
  return hw ? static_cast<int>(hw) : 1;
}

// Indices per chunk: [b, e) with b a multiple of it. The filter's candidate
// lists are kept per chunk of this size (filter/lists.h).
inline constexpr std::size_t kParallelChunk = 1024;

// Runs body(begin, end, worker) over [0, n) in fixed chunks on up to `threads`
// threads of TBB's pool (0 or less: one) (no thread is started per call). `worker` is in
// [0, threads) and no two chunks run on one worker at once, so per-worker
// scratch is safe: each call has its own task_arena, and a thread waiting in
// a nested call only takes that call's chunks. A chunk's bounds never depend
// on the thread that runs it, so results are identical for any thread count.
// Only the calling thread calls `progress`; when it returns false no further
// chunk starts and the call returns false. `chunk` 1 hands out whole work
// items (settings of a search, each a run of steps) one at a time.
template <class Body>
bool parallel_chunks(std::size_t n, int threads, const ProgressFn& progress, Body body,
                     std::size_t chunk = kParallelChunk) {
  const std::size_t chunks = (n + chunk - 1) / chunk;
  std::atomic<std::size_t> done{0};
  std::atomic<bool> cancel{false};
  const std::thread::id caller = std::this_thread::get_id();
  auto run_chunk = [&](std::size_t c, int worker) {
    if (cancel.load(std::memory_order_relaxed)) return;
    const std::size_t b = c * chunk, e = std::min(n, b + chunk);
    body(b, e, worker);
    const std::size_t d = done.fetch_add(e - b) + (e - b);
    if (progress && std::this_thread::get_id() == caller &&
        !progress(static_cast<float>(d) / static_cast<float>(n)))
      cancel = true;
  };
  threads = std::max(1, static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)), chunks)));
  if (threads == 1) {
    for (std::size_t c = 0; c < chunks; ++c) run_chunk(c, 0);
    return !cancel;
  }
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, chunks, 1),
        [&](const tbb::blocked_range<std::size_t>& r) {
          const int worker = tbb::this_task_arena::current_thread_index();
          for (std::size_t c = r.begin(); c != r.end(); ++c) run_chunk(c, worker);
        },
        tbb::simple_partitioner());
  });
  return !cancel;
}

}  // namespace bmd::detail
