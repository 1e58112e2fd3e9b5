// STL writer, binary or ASCII: float32 corners and a recomputed unit normal
// per triangle. STL has one place for text: the ASCII `solid` name and the
// binary 80-byte header, which carry the comment's lines joined by "; ".
#include "core/io/writers.h"

#include "core/errors.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>

namespace bmd::io {

void check_stl_range(const std::vector<Vec3>& vertices, const std::filesystem::path& path) {
  for (std::size_t v = 0; v < vertices.size(); ++v)
    for (int a = 0; a < 3; ++a) {
      const double x = vertices[v][a];
      const float f = static_cast<float>(x);
      const char* why = std::isinf(f) ? "is beyond" : (x != 0 && f == 0) ? "is too small for" : nullptr;
      if (!why) continue;
      char b[32];
      const auto r = std::to_chars(b, b + sizeof b, x);  // the shortest digits that give x back
      throw IoError(path, "vertex " + std::to_string(v) + ": coordinate " + std::string(b, r.ptr) + " " + why +
                              " STL's float32 (about 1.2e-38 to 3.4e38): save as .ply, .obj or .off, which keep "
                              "every double");
    }
}

namespace {

// The binary header's text: ASCII only (a UTF-8 sequence becomes '?', as the
// header has no encoding), at most 80 bytes, and never starting with "solid",
// which would make readers that look no further take the file for ASCII STL.
std::string binary_header_text(const std::string& summary) {
  std::string a;
  for (std::size_t i = 0; i < summary.size(); ++i) {
    const auto c = static_cast<unsigned char>(summary[i]);
    if (c < 0x80) a += static_cast<char>(c);
    else if ((c & 0xc0) != 0x80) a += '?';  // a lead byte; its continuation bytes are dropped
  }
  std::size_t k = a.find_first_not_of(" \t");
  std::string head = k == std::string::npos ? "" : a.substr(k, 5);
  for (auto& ch : head) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (head == "solid") a = "bmd: " + a;
  if (a.size() > 80) a.resize(80);
  return a;
}

}  // namespace

void write_stl(AtomicFile& out, const Soup& m, Encoding encoding, const std::vector<std::string>& comment) {
  const bool ascii = encoding == Encoding::Ascii;
  if (m.triangles.size() > 0xffffffffull) throw IoError(out.target(), "too many faces for STL");
  auto normal = [&](const std::array<int, 3>& t) {
    Vec3 n = OpenMesh::cross(m.vertices[t[1]] - m.vertices[t[0]], m.vertices[t[2]] - m.vertices[t[0]]);
    double l = n.norm();
    return l > 0 ? Vec3(n / l) : Vec3(0, 0, 0);
  };
  const std::string summary = comment_summary(comment);
  if (ascii) {
    // The name runs to the line's end; without a comment it stays "bmd".
    const std::string name = summary.empty() ? "bmd" : summary;
    out.write("solid " + name + "\n");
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
    out.write("endsolid " + name + "\n");
    return;
  }
  // The header must not start with "solid", or readers may take it for ASCII.
  char header[80];
  std::memset(header, ' ', sizeof header);
  const std::string id = summary.empty() ? std::string("BMD Studio binary STL") : binary_header_text(summary);
  std::memcpy(header, id.data(), id.size());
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
