// PLY writer: double x, y, z and uchar/int triangle lists, ASCII or binary
// little endian; the comment as `comment` lines of the header.
#include "core/io/writers.h"

namespace bmd::io {

void write_ply(AtomicFile& out, const Soup& m, Encoding encoding, const std::vector<std::string>& comment) {
  const bool ascii = encoding == Encoding::Ascii;
  out.write(std::string("ply\nformat ") + (ascii ? "ascii" : "binary_little_endian") + " 1.0\ncomment BMD Studio\n");
  for (const auto& l : comment) out.write("comment " + l + "\n");
  out.write("element vertex " + std::to_string(m.vertices.size()) +
            "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
            std::to_string(m.triangles.size()) + "\nproperty list uchar int vertex_indices\nend_header\n");
  for (const auto& p : m.vertices) {
    for (int a = 0; a < 3; ++a) {
      if (ascii) {
        if (a) out.write(" ");
        put_number(out, p[a]);
      } else {
        put_le(out, p[a]);
      }
    }
    if (ascii) out.write("\n");
  }
  for (const auto& t : m.triangles) {
    if (ascii) {
      out.write("3");
      for (int c : t) {
        out.write(" ");
        put_integer(out, c);
      }
      out.write("\n");
    } else {
      put_le(out, std::uint8_t{3});
      for (int c : t) put_le(out, static_cast<std::int32_t>(c));
    }
  }
}

}  // namespace bmd::io
