// What the process holds, for --benchmark's accounting of the viewer's
// buffers: the resident set now and at its peak (/proc/self/status, bytes;
// the allocator is mimalloc, which glibc's counters do not see). GL buffers
// on llvmpipe are process memory too.
#pragma once

#include "core/mesh.h"

#include <chrono>
#include <cstddef>
#include <string>
#include <vector>

namespace bmd::viewer {

struct MemorySample {
  std::size_t rss = 0;       // VmRSS
  std::size_t peak_rss = 0;  // VmHWM
};
MemorySample sample_memory();

// One phase of a load (or of the frame loop) and the resident memory it added.
struct PhaseMemory {
  std::string phase;         // e.g. "mesh"; printed as mem_load_<phase>_bytes_per_vertex
  long long rss_delta = 0;   // bytes, may be negative (temporaries freed)
  double ms = 0;             // its wall time; printed as load_<phase>_ms
};

// Records the resident set between marks: mark("x") attributes what was
// added since the previous mark to phase "x". Process-wide: another thread
// allocating meanwhile counts too.
class MemoryLedger {
 public:
  MemoryLedger();
  void mark(std::string phase);
  const std::vector<PhaseMemory>& phases() const { return phases_; }

 private:
  std::size_t last_;
  std::chrono::steady_clock::time_point last_time_;
  std::vector<PhaseMemory> phases_;
};

// Bytes an OpenMesh mesh holds: its connectivity arrays and every property
// (points, status, ...), by element count (not vector capacity).
std::size_t mesh_bytes(const Mesh& mesh);

// One buffer the viewer holds and its size (Document::buffers).
struct BufferBytes {
  std::string name;  // printed as buf_<name>_bytes_per_vertex
  std::size_t bytes = 0;
};

}  // namespace bmd::viewer
