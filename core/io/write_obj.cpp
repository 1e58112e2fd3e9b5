// OBJ writer: `v` lines in the shortest digits that read back exactly, then
// 1-based `f` triangles, after the `#` lines of the comment.
#include "core/io/writers.h"

namespace bmd::io {

void write_obj(AtomicFile& out, const Soup& m, const std::vector<std::string>& comment) {
  out.write("# BMD Studio\n");
  for (const auto& l : comment) out.write("# " + l + "\n");
  for (const auto& p : m.vertices) {
    out.write("v ");
    put_point_line(out, p);
  }
  for (const auto& t : m.triangles) {
    out.write("f ");
    put_triangle_line(out, t, 1);
  }
}

}  // namespace bmd::io
