// Deterministic parallel loops for bmd_core (internal header).
#pragma once

#include "io.h"

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace bmd::detail {

// 0 = all hardware threads.
inline int resolve_threads(int requested) {
  if (requested > 0) return requested;
  unsigned hw = std::thread::hardware_concurrency();
  return hw ? static_cast<int>(hw) : 1;
}

// Indices per chunk handed to a thread: [b, e) with b a multiple of it. The
// filter's candidate lists are kept per chunk of this size (filter/lists.h).
inline constexpr std::size_t kParallelChunk = 1024;

// Runs body(begin, end, worker) over [0, n) in chunks on `threads` threads. The
// calling thread works too and is the only one that calls `progress`. Which
// thread computes a vertex never changes its value, so results are identical
// for any thread count. `chunk` 1 hands out whole work items (settings of a
// search, each a run of steps) one at a time.
template <class Body>
bool parallel_chunks(std::size_t n, int threads, const ProgressFn& progress, Body body,
                     std::size_t chunk = kParallelChunk) {
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> cancel{false};
  auto work = [&](int worker, bool report) {
    for (;;) {
      if (cancel.load(std::memory_order_relaxed)) return;
      std::size_t b = next.fetch_add(chunk);
      if (b >= n) return;
      std::size_t e = std::min(n, b + chunk);
      body(b, e, worker);
      std::size_t d = done.fetch_add(e - b) + (e - b);
      if (report && progress && !progress(static_cast<float>(d) / static_cast<float>(n))) cancel = true;
    }
  };
  threads = std::max(1, std::min<int>(threads, static_cast<int>(n / chunk) + 1));
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(work, i, false);
  work(0, true);
  for (auto& t : pool) t.join();
  return !cancel;
}

}  // namespace bmd::detail
