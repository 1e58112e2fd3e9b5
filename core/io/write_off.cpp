// OFF writer: header, exact-digit vertices, triangles.
#include "core/io/writers.h"

namespace bmd::io {

void write_off(AtomicFile& out, const Soup& m) {
  out.write("OFF\n" + std::to_string(m.vertices.size()) + " " + std::to_string(m.triangles.size()) + " 0\n");
  for (const auto& p : m.vertices) {
    put_number(out, p[0]);
    out.write(" ");
    put_number(out, p[1]);
    out.write(" ");
    put_number(out, p[2]);
    out.write("\n");
  }
  for (const auto& t : m.triangles) {
    out.write("3 ");
    put_integer(out, t[0]);
    out.write(" ");
    put_integer(out, t[1]);
    out.write(" ");
    put_integer(out, t[2]);
    out.write("\n");
  }
}

}  // namespace bmd::io
