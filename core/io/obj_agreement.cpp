// The agreement check of the OBJ reader against tinyobjloader (one of the
// packages the user chose): tinyobjloader reads the same bytes and must find
// the same vertex count and the same corner indices as the scan. Not on the
// load path -- a second parse of every file doubled the CPU of a load and
// raised its peak 1.8x (557K-vertex OBJ, 61 MB: 4.09 s and 430 MiB with it,
// 1.59 s and 242 MiB without) -- but run by the tests on every OBJ fixture
// and by the fuzzer on every input the reader accepts. tinyobjloader's
// numbers cannot be those of record: 66 % of that file's coordinates differ
// from the correctly rounded value in the last bits.
#include "core/io/obj_scan.h"
#include "core/io/readers.h"
#include "core/io/text_scan.h"

#include <tiny_obj_loader.h>

#include <sstream>

namespace bmd::io {

namespace fs = std::filesystem;

namespace {

// Whether tinyobjloader needs the text rewritten to read it as the scan
// does: a continued line, or a corner with an empty trailing field ("1//",
// "2/2/") -- it reads neither. A cheap over-estimate: any backslash or any
// slash before a blank or a line end.
bool needs_rewrite_for_tinyobj(const std::string& data) {
  if (data.find('\\') != std::string::npos) return true;
  for (std::size_t i = data.find('/'); i != std::string::npos; i = data.find('/', i + 1)) {
    const char n = i + 1 < data.size() ? data[i + 1] : '\n';
    if (n == ' ' || n == '\t' || n == '\n' || n == '\r') return true;
  }
  return false;
}

// The file as tinyobjloader can read it, meaning what the scan reads:
// continued lines joined, and empty trailing fields of the corners of f, l
// and p lines dropped ("1//" -> "1", "2/2/" -> "2/2"). Only the checked
// structure matters here: vertex counts and corner indices.
std::string rewritten_for_tinyobj(const std::string& data) {
  std::string out;
  out.reserve(data.size());
  obj_lines(data, [&](std::string_view s, std::size_t, std::size_t) {
    const bool corners = (s[0] == 'f' || s[0] == 'l' || s[0] == 'p') && (s.size() == 1 || is_space_or_tab(s[1]));
    if (!corners) {
      out.append(s);
    } else {
      out += s[0];
      for_each_word(s.substr(1), [&](std::string_view w) {
        while (!w.empty() && w.back() == '/') w.remove_suffix(1);
        out += ' ';
        out.append(w);
      });
    }
    out += '\n';
  });
  return out;
}

}  // namespace

void check_obj_agreement(const fs::path& path, const std::string& data) {
  const LoadOptions no_progress;
  Progress quiet(no_progress);
  const ObjScan scan = scan_obj(path, data, quiet);
  std::string rewritten;
  if (needs_rewrite_for_tinyobj(data)) rewritten = rewritten_for_tinyobj(data);
  std::istringstream in(rewritten.empty() ? data : rewritten);
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn, err;
  // No MaterialReader: `mtllib` must never make us open another file.
  if (!tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &in, nullptr, /*triangulate=*/false)) {
    const std::string e = err.substr(0, err.find('\n'));
    throw IoError(path, "internal: tinyobjloader failed where the scan read the file" + (e.empty() ? "" : ": " + e));
  }
  const std::size_t tv = attrib.vertices.size() / 3;
  std::size_t tc = 0;
  for (const auto& sh : shapes) tc += sh.mesh.indices.size();
  if (tv != scan.vertices.size() || tc != scan.corners.size())
    throw IoError(path, "internal: tinyobjloader read " + std::to_string(tv) + " vertices and " + std::to_string(tc) +
                            " face corners, the scan " + std::to_string(scan.vertices.size()) + " and " +
                            std::to_string(scan.corners.size()));
  std::size_t k = 0;
  for (const auto& sh : shapes)
    for (const auto& ix : sh.mesh.indices) {
      if (ix.vertex_index != scan.corners[k])
        throw IoError(path, "internal: tinyobjloader and the scan disagree on face corner " + std::to_string(k));
      ++k;
    }
}

}  // namespace bmd::io
