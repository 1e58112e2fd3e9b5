// Internal to core/io: one writer per format, each writing a validated Soup
// (see soup_of) into an AtomicFile, plus the number formatting they share.
#pragma once

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/io/io.h"
#include "core/io/mesh_build.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace bmd::io {

// `comment`: SaveOptions::comment made safe by comment_lines.
void write_obj(AtomicFile& out, const Soup& m, const std::vector<std::string>& comment = {});
void write_ply(AtomicFile& out, const Soup& m, Encoding encoding, const std::vector<std::string>& comment = {});
void write_off(AtomicFile& out, const Soup& m, const std::vector<std::string>& comment = {});
void write_stl(AtomicFile& out, const Soup& m, Encoding encoding, const std::vector<std::string>& comment = {});

// STL stores float32: a coordinate beyond its range (it would be written as
// inf) or one that is not 0 but rounds to 0 (a mesh at 1e-300 would become a
// point) is an IoError naming the vertex and the formats that keep doubles.
// Before any byte is written (write_stl.cpp).
void check_stl_range(const std::vector<Vec3>& vertices, const std::filesystem::path& path);

// The plain writer of `fmt` ("obj", "ply", "off", "stl"); write_soup.cpp.
void write_format(AtomicFile& out, const std::string& fmt, const Soup& s, Encoding encoding,
                  const std::vector<std::string>& comment);

// save_mesh for a soup (write_soup.cpp): format from the extension, every
// check before the first byte (IoError naming `path`), written atomically.
// save_mesh(m) writes exactly save_soup(soup_of(m)).
void save_soup(const Soup& s, const std::filesystem::path& path, const SaveOptions& options = {});

// save_mesh with options.attributes (write_carried.cpp): the file as it
// came, with the mesh's positions; every check before the first byte.
SaveReport save_with_attributes(const Mesh& m, const FileAttributes& a, const std::filesystem::path& path,
                                const SaveOptions& options);
// The same for a mesh held as arrays (bmd merge): its vertices' positions
// and its faces, in the order the loaded Mesh had them.
SaveReport save_with_attributes(const std::vector<Vec3>& points, const std::vector<std::array<int, 3>>& triangles,
                                const FileAttributes& a, const std::filesystem::path& path,
                                const SaveOptions& options);

// The caller's comment lines as they may be written: printable() turns a
// newline, CR, NUL or other control byte into "\xHH" text, so a line can
// neither end early nor start a data line of its own.
inline std::vector<std::string> comment_lines(const std::vector<std::string>& lines) {
  std::vector<std::string> out;
  out.reserve(lines.size());
  for (const auto& l : lines) out.push_back(printable(l));
  return out;
}

// The lines of comment_lines() joined by "; ", for STL's single name.
inline std::string comment_summary(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += (s.empty() ? "" : "; ") + l;
  return s;
}

// The shortest form that reads back exactly (std::to_chars).
inline void put_number(AtomicFile& out, double v) {
  char b[32];
  auto r = std::to_chars(b, b + sizeof b, v);
  out.write(std::string_view(b, static_cast<std::size_t>(r.ptr - b)));
}

inline void put_float(AtomicFile& out, float v) {
  char b[32];
  auto r = std::to_chars(b, b + sizeof b, v);
  out.write(std::string_view(b, static_cast<std::size_t>(r.ptr - b)));
}

inline void put_integer(AtomicFile& out, long long v) {
  char b[24];
  auto r = std::to_chars(b, b + sizeof b, v);
  out.write(std::string_view(b, static_cast<std::size_t>(r.ptr - b)));
}

// "x y z\n" in put_number's exact digits (OBJ and OFF vertex lines, after
// the caller's prefix).
inline void put_point_line(AtomicFile& out, const Vec3& p) {
  put_number(out, p[0]);
  out.write(" ");
  put_number(out, p[1]);
  out.write(" ");
  put_number(out, p[2]);
  out.write("\n");
}

// "a b c\n" with `base` added to each corner index (OBJ counts from 1).
inline void put_triangle_line(AtomicFile& out, const std::array<int, 3>& t, int base) {
  put_integer(out, t[0] + base);
  out.write(" ");
  put_integer(out, t[1] + base);
  out.write(" ");
  put_integer(out, t[2] + base);
  out.write("\n");
}

// Little endian whatever the host, as binary PLY (our choice) and STL require.
template <class T>
void put_le(AtomicFile& out, T v) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
  out.write(b, sizeof(T));
}

}  // namespace bmd::io
