// The resident set from /proc (Linux only; zeros elsewhere).
#include "memory_use.h"

#include <cstdio>
#include <cstring>


namespace bmd::viewer {

MemorySample sample_memory() {
  MemorySample s;
  if (std::FILE* f = std::fopen("/proc/self/status", "r")) {
    char line[256];
    while (std::fgets(line, sizeof line, f)) {
      unsigned long long kb = 0;
      if (std::sscanf(line, "VmRSS: %llu kB", &kb) == 1) s.rss = std::size_t(kb) * 1024;
      if (std::sscanf(line, "VmHWM: %llu kB", &kb) == 1) s.peak_rss = std::size_t(kb) * 1024;
    }
    std::fclose(f);
  }
  return s;
}

MemoryLedger::MemoryLedger() : last_(sample_memory().rss), last_time_(std::chrono::steady_clock::now()) {}

void MemoryLedger::mark(std::string phase) {
  const std::size_t now = sample_memory().rss;
  const auto t = std::chrono::steady_clock::now();
  phases_.push_back({std::move(phase), (long long)now - (long long)last_,
                     std::chrono::duration<double, std::milli>(t - last_time_).count()});
  last_ = now;
  last_time_ = t;
}

std::size_t mesh_bytes(const Mesh& m) {
  std::size_t b = m.n_vertices() * sizeof(Mesh::Vertex) + m.n_edges() * sizeof(Mesh::Edge) +
                  m.n_faces() * sizeof(Mesh::Face);
  for (auto it = m.vprops_begin(); it != m.vprops_end(); ++it) if (*it) b += (*it)->size_of();
  for (auto it = m.hprops_begin(); it != m.hprops_end(); ++it) if (*it) b += (*it)->size_of();
  for (auto it = m.eprops_begin(); it != m.eprops_end(); ++it) if (*it) b += (*it)->size_of();
  for (auto it = m.fprops_begin(); it != m.fprops_end(); ++it) if (*it) b += (*it)->size_of();
  return b;
}

}  // namespace bmd::viewer
