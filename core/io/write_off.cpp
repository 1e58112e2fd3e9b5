// OFF writer: header, exact-digit vertices, triangles. The comment's `#`
// lines follow the keyword line: readers that allow comments at all allow
// them there, while some insist that "OFF" comes first.
#include "core/io/writers.h"

namespace bmd::io {

void write_off(AtomicFile& out, const Soup& m, const std::vector<std::string>& comment) {
  out.write("OFF\n");
  for (const auto& l : comment) out.write("# " + l + "\n");
  out.write(std::to_string(m.vertices.size()) + " " + std::to_string(m.triangles.size()) + " 0\n");
  for (const auto& p : m.vertices) put_point_line(out, p);
  for (const auto& t : m.triangles) {
    out.write("3 ");
    put_triangle_line(out, t, 0);
  }
}

}  // namespace bmd::io
