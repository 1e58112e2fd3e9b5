// OBJ writer: `v` lines in the shortest digits that read back exactly, then
// 1-based `f` triangles.
#include "core/io/writers.h"

namespace bmd::io {

void write_obj(AtomicFile& out, const Soup& m) {
  out.write("# BMD Studio\n");
  for (const auto& p : m.vertices) {
    out.write("v ");
    put_number(out, p[0]);
    out.write(" ");
    put_number(out, p[1]);
    out.write(" ");
    put_number(out, p[2]);
    out.write("\n");
  }
  for (const auto& t : m.triangles) {
    out.write("f ");
    put_integer(out, t[0] + 1);
    out.write(" ");
    put_integer(out, t[1] + 1);
    out.write(" ");
    put_integer(out, t[2] + 1);
    out.write("\n");
  }
}

}  // namespace bmd::io
