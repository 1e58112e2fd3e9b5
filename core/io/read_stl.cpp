// STL reader: binary (recognised by its exact size, or by not being text
// while holding at least the declared triangles) or ASCII (a UTF-8 byte order
// mark is skipped). STL is a triangle soup; corners with bit-identical
// coordinates become one vertex.
#include "core/io/readers.h"
#include "core/io/text_scan.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <unordered_map>
#include <vector>

namespace bmd::io {

namespace fs = std::filesystem;

namespace {

struct Welder {
  struct KeyHash {
    std::size_t operator()(const std::array<std::uint64_t, 3>& k) const {
      std::uint64_t h = 0xcbf29ce484222325ull;
      for (auto x : k) h = (h ^ x) * 0x100000001b3ull ^ (x >> 29);
      return static_cast<std::size_t>(h);
    }
  };
  std::unordered_map<std::array<std::uint64_t, 3>, int, KeyHash> index;
  Soup& s;
  explicit Welder(Soup& soup) : s(soup) {}
  int add(const Vec3& p) {
    std::array<std::uint64_t, 3> k{std::bit_cast<std::uint64_t>(p[0]), std::bit_cast<std::uint64_t>(p[1]),
                                   std::bit_cast<std::uint64_t>(p[2])};
    auto [it, fresh] = index.emplace(k, static_cast<int>(s.vertices.size()));
    if (fresh) s.vertices.push_back(p);
    return it->second;
  }
};

void stl_note(LoadReport& rep, std::size_t corners, std::size_t vertices) {
  rep.notes.push_back("STL: " + std::to_string(corners) + " triangle corners merged into " +
                      std::to_string(vertices) + " vertices");
}

Soup read_stl_binary(const fs::path& path, const std::string& data, std::uint32_t n, LoadReport& rep,
                     Progress& progress) {
  // Bytes past the declared triangles are ignored, and said so, as the PLY
  // and OFF readers do with data past their counts.
  const std::uint64_t used = 84 + 50 * std::uint64_t{n};
  Soup s;
  Welder weld(s);
  s.triangles.reserve(n);
  auto* p = reinterpret_cast<const unsigned char*>(data.data()) + 84;
  auto f32 = [&](std::size_t off) {
    unsigned char b[4];
    std::memcpy(b, p + off, 4);
    if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + 4);
    return std::bit_cast<float>(b);
  };
  for (std::uint32_t t = 0; t < n; ++t, p += 50) {
    if ((t & 0x3fff) == 0) progress.parsed(84 + std::size_t{t} * 50, data.size());
    std::array<int, 3> tri;
    for (int c = 0; c < 3; ++c) {
      Vec3 q(f32(12 + 12 * c), f32(16 + 12 * c), f32(20 + 12 * c));
      for (int a = 0; a < 3; ++a)
        if (!std::isfinite(q[a]))
          throw IoError(path, "triangle " + std::to_string(t) + ": coordinate is not finite (" + value_name(q[a]) + ")");
      tri[c] = weld.add(q);
    }
    s.triangles.push_back(tri);
  }
  rep.format = "stl-binary";
  s.attrs.format = "stl";
  rep.file_vertices = s.vertices.size();
  rep.file_faces = n;
  stl_note(rep, std::size_t{n} * 3, s.vertices.size());
  if (data.size() > used)
    rep.notes.push_back(std::to_string(data.size() - used) + " bytes after the " + std::to_string(n) +
                        " triangles the header declares ignored");
  return s;
}

// `start`: where the text begins (after a byte order mark).
Soup read_stl_ascii(const fs::path& path, const std::string& data, std::size_t start, LoadReport& rep,
                    Progress& progress) {
  Text t{data.data() + start, data.data() + data.size()};
  Soup s;
  Welder weld(s);
  std::size_t ln = 1, facets = 0, corners = 0;
  auto expect = [&](std::string_view word, const std::string& ctx) {
    std::string_view tok = t.next(&ln);
    if (tok.empty())
      throw IoError(path, line_prefix(t.line) + ctx + "unexpected end of file (expected '" + std::string(word) + "')");
    if (!iequals(tok, word))
      throw IoError(path, line_prefix(ln) + ctx + "expected '" + std::string(word) + "', found '" + std::string(tok) + "'");
  };
  expect("solid", "");
  t.skip_line();  // solid name
  std::vector<int> c;
  for (;;) {
    std::string_view tok = t.next(&ln);
    if (tok.empty()) throw IoError(path, line_prefix(t.line) + "unexpected end of file (no 'endsolid')");
    if (iequals(tok, "endsolid")) {
      t.skip_line();
      std::string_view more = t.next(&ln);
      if (more.empty()) break;
      if (!iequals(more, "solid"))
        throw IoError(path, line_prefix(ln) + "expected 'solid' or end of file, found '" + std::string(more) + "'");
      t.skip_line();
      continue;
    }
    std::string ctx = "facet " + std::to_string(facets) + ": ";
    if (!iequals(tok, "facet"))
      throw IoError(path, line_prefix(ln) + "expected 'facet' or 'endsolid', found '" + std::string(tok) + "'");
    expect("normal", ctx);
    for (int k = 0; k < 3; ++k) {  // the normal is recomputed, but must be a number
      std::string_view v = t.next(&ln);
      float f;
      if (v.empty()) throw IoError(path, line_prefix(t.line) + ctx + "unexpected end of file");
      if (!parse_float(v, f)) throw IoError(path, line_prefix(ln) + ctx + "bad normal component '" + std::string(v) + "'");
    }
    expect("outer", ctx);
    expect("loop", ctx);
    c.clear();
    for (;;) {
      std::string_view w = t.next(&ln);
      if (w.empty()) throw IoError(path, line_prefix(t.line) + ctx + "unexpected end of file (expected 'endloop')");
      if (iequals(w, "endloop")) break;
      if (!iequals(w, "vertex"))
        throw IoError(path, line_prefix(ln) + ctx + "expected 'vertex' or 'endloop', found '" + std::string(w) + "'");
      double xyz[3];
      for (int k = 0; k < 3; ++k) {
        std::string_view v = t.next(&ln);
        if (v.empty()) throw IoError(path, line_prefix(t.line) + ctx + "unexpected end of file");
        // STL is float32 by definition: round like the binary form does.
        float f;
        if (!parse_float(v, f)) throw IoError(path, line_prefix(ln) + ctx + "bad coordinate '" + std::string(v) + "'");
        if (!std::isfinite(f))
          throw IoError(path, line_prefix(ln) + ctx + "coordinate is not finite (" + std::string(v) + ")");
        xyz[k] = f;
      }
      c.push_back(weld.add(Vec3(xyz[0], xyz[1], xyz[2])));
    }
    if (c.size() < 3)
      throw IoError(path, line_prefix(ln) + ctx + "has " + std::to_string(c.size()) + " corners (at least 3 needed)");
    fan(s, c.data(), c.size(), rep);
    corners += c.size();
    expect("endfacet", ctx);
    ++facets;
    progress.parsed(data.size() - t.remaining(), data.size());
  }
  rep.format = "stl-ascii";
  s.attrs.format = "stl";
  rep.file_vertices = s.vertices.size();
  rep.file_faces = facets;
  stl_note(rep, corners, s.vertices.size());
  return s;
}

}  // namespace

Soup read_stl(const fs::path& path, const std::string& data, LoadReport& rep, Progress& progress) {
  const std::size_t size = data.size();
  std::uint32_t n = 0;
  if (size >= 84) {
    unsigned char b[4];
    std::memcpy(b, data.data() + 80, 4);
    n = static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8 |
        static_cast<std::uint32_t>(b[2]) << 16 | static_cast<std::uint32_t>(b[3]) << 24;
    if (84 + 50 * static_cast<std::uint64_t>(n) == size) return read_stl_binary(path, data, n, rep, progress);
  }
  const std::string mismatch =
      size < 84 ? "too small for a binary STL (" + std::to_string(size) +
                      " bytes, the header alone is 84) and not an ASCII STL"
                : "not an ASCII STL, and as binary STL the header declares " + std::to_string(n) + " triangles (" +
                      std::to_string(84 + 50 * static_cast<std::uint64_t>(n)) + " bytes) but the file has " +
                      std::to_string(size) + " bytes";
  const std::size_t bom = utf8_bom_size(data);
  std::size_t i = bom;
  while (i < size && std::isspace(static_cast<unsigned char>(data[i]))) ++i;
  // Binary files often start with "solid" too; control bytes mean it is one.
  const bool text = size - i >= 5 && iequals(std::string_view(data).substr(i, 5), "solid") &&
                    std::none_of(data.begin(), data.end(), [](char ch) {
                      auto u = static_cast<unsigned char>(ch);
                      return u < 0x20 && u != '\n' && u != '\r' && u != '\t' && u != '\f' && u != '\v';
                    });
  if (text) return read_stl_ascii(path, data, bom, rep, progress);
  if (size >= 84 && 84 + 50 * static_cast<std::uint64_t>(n) < size) return read_stl_binary(path, data, n, rep, progress);
  throw IoError(path, mismatch);
}

}  // namespace bmd::io
