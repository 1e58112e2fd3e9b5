// OFF writers: the plain one (header, exact-digit vertices, faces; COFF
// with 0..255 colours when the soup has them), and the one that puts a kept
// file back: its head, each vertex line with new coordinates (and, in
// NOFF, a new normal) before what followed them, then the faces as they
// were. The comment's `#` lines follow the keyword line: readers that allow
// comments at all allow them there, while some insist that "OFF" comes first.
#include "core/io/text_scan.h"
#include "core/io/verbatim.h"
#include "core/io/writers.h"

namespace bmd::io {

void write_off(AtomicFile& out, const Soup& m, const std::vector<std::string>& comment) {
  const bool rgb = m.attrs.colors.size() == 3 * m.vertices.size() && !m.vertices.empty();
  out.write(rgb ? "COFF\n" : "OFF\n");
  for (const auto& l : comment) out.write("# " + l + "\n");
  for (const auto& l : m.attrs.comments) out.write("# " + printable(l) + "\n");
  const std::size_t faces = m.attrs.arity.empty() ? m.triangles.size() : m.attrs.arity.size();
  out.write(std::to_string(m.vertices.size()) + " " + std::to_string(faces) + " 0\n");
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    if (!rgb) {
      put_point_line(out, m.vertices[i]);
      continue;
    }
    const Vec3& p = m.vertices[i];
    for (int a = 0; a < 3; ++a) {
      put_number(out, p[a]);
      out.write(" ");
    }
    for (int c = 0; c < 3; ++c) {
      put_integer(out, static_cast<int>(std::clamp(m.attrs.colors[3 * i + c], 0.f, 1.f) * 255.f + 0.5f));
      out.write(" ");
    }
    out.write("255\n");
  }
  if (m.attrs.arity.empty()) {
    for (const auto& t : m.triangles) {
      out.write("3 ");
      put_triangle_line(out, t, 0);
    }
    return;
  }
  std::size_t k = 0;
  for (std::uint32_t n : m.attrs.arity) {
    put_integer(out, n);
    for (std::uint32_t c = 0; c < n; ++c) {
      out.write(" ");
      put_integer(out, m.attrs.corners[k++]);
    }
    out.write("\n");
  }
}

void write_off_verbatim(AtomicFile& out, const OffVerbatim& v, const Soup& s, const std::vector<Vec3>& normals,
                        const std::vector<std::string>& comment) {
  // The keyword line first, then bmd's lines, then the rest of the head.
  const std::size_t eol = v.head.find('\n');
  const std::size_t cut = eol == std::string::npos ? v.head.size() : eol + 1;
  out.write(std::string_view(v.head).substr(0, cut));
  if (cut == v.head.size() && cut && v.head.back() != '\n') out.write("\n");
  out.write("# BMD Studio\n");
  for (const auto& l : comment) out.write("# " + l + "\n");
  out.write(std::string_view(v.head).substr(cut));
  std::uint32_t begin = 0;
  for (std::size_t i = 0; i < s.vertices.size(); ++i) {
    std::string_view rest = std::string_view(v.extras).substr(begin, v.extra_end[i] - begin);
    begin = v.extra_end[i];
    const Vec3& p = s.vertices[i];
    put_number(out, p[0]);
    out.write(" ");
    put_number(out, p[1]);
    out.write(" ");
    put_number(out, p[2]);
    if (v.normals && !normals.empty()) {
      // The old normal's three words give way to the new one.
      std::size_t i0 = 0;
      for (int w = 0; w < 3; ++w) {
        i0 = rest.find_first_not_of(" \t\f\v", i0);
        if (i0 == std::string_view::npos) break;
        i0 = rest.find_first_of(" \t\f\v", i0);
        if (i0 == std::string_view::npos) i0 = rest.size();
      }
      rest = i0 == std::string_view::npos ? std::string_view{} : rest.substr(i0);
      for (int a = 0; a < 3; ++a) {
        out.write(" ");
        put_number(out, normals[i][a]);
      }
    }
    out.write(rest);
    out.write("\n");
  }
  out.write(v.tail);
}

}  // namespace bmd::io
