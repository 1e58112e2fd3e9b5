// libFuzzer target for one mesh reader; BMD_FUZZ_FORMAT ("obj", "ply", "off"
// or "stl") picks which. A clean bmd::IoError is the expected answer to bad
// bytes; anything else (a crash, a sanitizer report, another exception, a
// non-finite coordinate in a mesh that loaded) is a finding.
#include "core/errors.h"
#include "core/io/io.h"
#include "core/io/readers.h"
#include "core/mesh.h"
#include "core/volume.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#ifndef BMD_FUZZ_FORMAT
#error "define BMD_FUZZ_FORMAT"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const char* name = "fuzz-input." BMD_FUZZ_FORMAT;
  try {
    bmd::LoadReport rep;
    bmd::Mesh m = bmd::load_mesh_from_memory(bytes, BMD_FUZZ_FORMAT, name, &rep);
    for (auto v : m.vertices()) {
      const bmd::Vec3& p = m.point(v);
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
        std::fprintf(stderr, "loaded a non-finite coordinate at vertex %d\n", v.idx());
        std::abort();
      }
    }
    if (m.n_vertices() != rep.file_vertices + rep.vertices_added_by_split &&
        rep.format.rfind("stl", 0) != 0) {
      std::fprintf(stderr, "vertex count %zu != file %zu + split %zu\n", m.n_vertices(), rep.file_vertices,
                   rep.vertices_added_by_split);
      std::abort();
    }
    // The scan read it: tinyobjloader must read the same structure.
    if (std::string_view(BMD_FUZZ_FORMAT) == "obj") bmd::io::check_obj_agreement(name, std::string(bytes));
    // What `bmd info` does right after loading.
    (void)bmd::summarize(m);
    (void)bmd::signed_volume(m);
  } catch (const bmd::IoError& e) {
    if (e.reason().empty() || std::string_view(e.what()).find(name) == std::string_view::npos) {
      std::fprintf(stderr, "IoError without a reason or the file name: '%s'\n", e.what());
      std::abort();
    }
    // An "internal:" disagreement of tinyobjloader with the scan is a reader
    // bug, not a bad file.
    if (e.reason().rfind("internal: tinyobjloader", 0) == 0) {
      std::fprintf(stderr, "%s\n", e.what());
      std::abort();
    }
  }
  return 0;
}
