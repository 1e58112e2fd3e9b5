// OFF writer: header, exact-digit vertices, triangles.
#include "core/io/writers.h"

namespace bmd::io {

void write_off(AtomicFile& out, const Soup& m) {
  out.write("OFF\n" + std::to_string(m.vertices.size()) + " " + std::to_string(m.triangles.size()) + " 0\n");
  for (const auto& p : m.vertices) put_point_line(out, p);
  for (const auto& t : m.triangles) {
    out.write("3 ");
    put_triangle_line(out, t, 0);
  }
}

}  // namespace bmd::io
