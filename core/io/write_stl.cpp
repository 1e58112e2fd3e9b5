// STL writer, binary or ASCII: float32 corners and a recomputed unit normal
// per triangle.
#include "core/io/writers.h"

#include "core/errors.h"

#include <cstring>

namespace bmd::io {

void write_stl(AtomicFile& out, const Soup& m, Encoding encoding) {
  const bool ascii = encoding == Encoding::Ascii;
  if (m.triangles.size() > 0xffffffffull) throw IoError(out.target(), "too many faces for STL");
  auto normal = [&](const std::array<int, 3>& t) {
    Vec3 n = OpenMesh::cross(m.vertices[t[1]] - m.vertices[t[0]], m.vertices[t[2]] - m.vertices[t[0]]);
    double l = n.norm();
    return l > 0 ? Vec3(n / l) : Vec3(0, 0, 0);
  };
  if (ascii) {
    out.write("solid bmd\n");
    for (const auto& t : m.triangles) {
      Vec3 n = normal(t);
      out.write("facet normal ");
      for (int a = 0; a < 3; ++a) {
        if (a) out.write(" ");
        put_number(out, static_cast<float>(n[a]));
      }
      out.write("\nouter loop\n");
      for (int c : t) {
        out.write("vertex ");
        for (int a = 0; a < 3; ++a) {
          if (a) out.write(" ");
          // The float's exact value in double digits: every reader, float or
          // double, gets the stored float back.
          put_number(out, static_cast<double>(static_cast<float>(m.vertices[c][a])));
        }
        out.write("\n");
      }
      out.write("endloop\nendfacet\n");
    }
    out.write("endsolid bmd\n");
    return;
  }
  // The header must not start with "solid", or readers may take it for ASCII.
  char header[80];
  std::memset(header, ' ', sizeof header);
  const char id[] = "BMD Studio binary STL";
  std::memcpy(header, id, sizeof id - 1);
  out.write(header, sizeof header);
  put_le(out, static_cast<std::uint32_t>(m.triangles.size()));
  for (const auto& t : m.triangles) {
    Vec3 n = normal(t);
    for (int a = 0; a < 3; ++a) put_le(out, static_cast<float>(n[a]));
    for (int c : t)
      for (int a = 0; a < 3; ++a) put_le(out, static_cast<float>(m.vertices[c][a]));
    put_le(out, std::uint16_t{0});
  }
}

}  // namespace bmd::io
