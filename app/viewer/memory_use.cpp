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
  // A property of a type OpenMesh does not know the size of reports a
  // meaningless size_of (n times UnknownSize, wrapping): it counts at least
  // a byte per element. A Mesh holds none (core/mesh.h). Bits of a bool
  // property are the exception: of unknown element size, a true size_of.
  auto add = [&b](auto begin, auto end) {
    for (auto it = begin; it != end; ++it) {
      if (!*it) continue;
      const std::size_t each = (*it)->element_size();
      if (each != OpenMesh::BaseProperty::UnknownSize) b += (*it)->n_elements() * each;
      else if (dynamic_cast<const OpenMesh::PropertyT<bool>*>(*it)) b += (*it)->size_of();
      else b += (*it)->n_elements();
    }
  };
  add(m.vprops_begin(), m.vprops_end());
  add(m.hprops_begin(), m.hprops_end());
  add(m.eprops_begin(), m.eprops_end());
  add(m.fprops_begin(), m.fprops_end());
  return b;
}

}  // namespace bmd::viewer
