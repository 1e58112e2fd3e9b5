// OBJ reader: `v` and `f` (any arity, v, v/vt, v//vn or v/vt/vn corners,
// also with an empty trailing field as in "1//", negative indices), lines
// continued with a trailing backslash; everything else the file carries
// (texture coordinates, normals, groups, materials, lines, points) is kept
// by keep_obj.cpp for writing back.
//
// The scan (obj_scan.h) is the parse of record and the only parse of a load:
// every byte of the mesh comes from it. tinyobjloader reads the same bytes
// only in the agreement check (obj_agreement.cpp), which the tests and the
// fuzzer run.
#include "core/io/obj_scan.h"
#include "core/io/readers.h"
#include "core/io/text_scan.h"
#include "core/io/verbatim.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <vector>

namespace bmd::io {

namespace fs = std::filesystem;

ObjScan scan_obj(const fs::path& path, const std::string& data, Progress& progress) {
  ObjScan r;
  // Positive indices may refer forward, so count all vertices first; then the
  // first problem in file order is the one reported.
  std::int64_t total = 0;
  std::size_t faces = 0;
  obj_lines(data, [&](std::string_view s, std::size_t, std::size_t) {
    if (s.size() == 1 || is_space_or_tab(s[1])) {
      total += s[0] == 'v';
      faces += s[0] == 'f';
    }
  });
  // Reserved up front: growing these by doubling copies and faults in pages
  // that a load of millions of vertices feels.
  r.vertices.reserve(static_cast<std::size_t>(total));
  r.arity.reserve(faces);
  r.corners.reserve(3 * faces);
  obj_lines(data, [&](std::string_view s, std::size_t line, std::size_t done) {
    progress.parsed(done, data.size());
    char c0 = s[0];
    bool word_end = s.size() == 1 || is_space_or_tab(s[1]);
    if (c0 == 'v' && word_end) {
      std::size_t vi = r.vertices.size();
      // Built only on error: this runs once per vertex/face.
      auto pre = [&] { return line_prefix(line) + "vertex " + std::to_string(vi) + ": "; };
      double xyz[3];
      int n = 0;
      for_each_word(s.substr(1), [&](std::string_view t) {
        if (n >= 3) return;  // w or vertex colours: not geometry
        double v;
        if (!parse_float(t, v)) throw IoError(path, pre() + "bad coordinate '" + std::string(t) + "'");
        if (!std::isfinite(v)) throw IoError(path, pre() + "coordinate is not finite (" + std::string(t) + ")");
        xyz[n++] = v;
      });
      if (n < 3) throw IoError(path, pre() + "needs 3 coordinates, found " + std::to_string(n));
      r.vertices.emplace_back(xyz[0], xyz[1], xyz[2]);
      return;
    }
    if (c0 == 'f' && word_end) {
      std::size_t fi = r.arity.size();
      // Built only on error: this runs once per vertex/face.
      auto pre = [&] { return line_prefix(line) + "face " + std::to_string(fi) + ": "; };
      std::uint32_t n = 0;
      for_each_word(s.substr(1), [&](std::string_view t) {
        // v, v/vt, v//vn or v/vt/vn, or any of them with empty trailing
        // fields; every present index must be a non-zero integer.
        auto bad = [&](const char* why) { throw IoError(path, pre() + "bad corner '" + std::string(t) + "'" + why); };
        std::string_view parts[3];
        int np = 0;
        for (std::size_t pos = 0;;) {
          if (np == 3) bad("");
          std::size_t slash = t.find('/', pos);
          parts[np++] = t.substr(pos, slash == std::string_view::npos ? std::string_view::npos : slash - pos);
          if (slash == std::string_view::npos) break;
          pos = slash + 1;
        }
        std::int64_t idx[3] = {0, 0, 0};
        for (int k = 0; k < np; ++k) {
          // v//vn, and empty trailing fields ("1//", "2/2/"): the position
          // index is unambiguous.
          if (parts[k].empty() && k > 0) continue;
          if (!parse_int(parts[k], idx[k]) || idx[k] < INT_MIN || idx[k] > INT_MAX) bad("");
          if (idx[k] == 0) bad(" (OBJ indices start at 1)");
        }
        std::int64_t v = idx[0];
        std::int64_t nv = static_cast<std::int64_t>(r.vertices.size());
        if (v < 0) {
          if (-v > nv)
            throw IoError(path, pre() + "vertex index " + std::to_string(v) + " is out of range (" +
                                    std::to_string(nv) + " vertices defined so far)");
          r.corners.push_back(static_cast<int>(nv + v));
        } else {
          if (v > total)
            throw IoError(path, pre() + "vertex index " + std::to_string(v) + " is out of range (the file has " +
                                    std::to_string(total) + " vertices)");
          r.corners.push_back(static_cast<int>(v - 1));
        }
        ++n;
      });
      if (n < 3) throw IoError(path, pre() + "has " + std::to_string(n) + " corners (at least 3 needed)");
      r.arity.push_back(n);
    } else if (c0 == 'l' && word_end) {
      ++r.lines;
    } else if (c0 == 'p' && word_end) {
      ++r.points;
    } else if (s.size() > 6 && s.substr(0, 6) == "mtllib" && is_space_or_tab(s[6])) {
      r.mtllib = true;
    }
  });
  return r;
}

namespace {

Soup soup_of_scan(ObjScan& scan, LoadReport& rep) {
  Soup s;
  // Coordinates from the scan: correctly rounded (see above).
  s.vertices = std::move(scan.vertices);
  s.triangles.reserve(scan.corners.size());
  // Arity from the scan too: tinyobjloader stores it in an unsigned char.
  std::size_t off = 0;
  for (std::uint32_t n : scan.arity) {
    fan(s, &scan.corners[off], n, rep);
    off += n;
  }
  rep.format = "obj";
  s.attrs.format = "obj";
  rep.file_vertices = s.vertices.size();
  rep.file_faces = scan.arity.size();
  if (scan.mtllib) rep.notes.push_back("materials kept as named (the material library is not opened)");
  if (scan.lines) rep.notes.push_back(std::to_string(scan.lines) + " line elements kept, not filtered");
  if (scan.points) rep.notes.push_back(std::to_string(scan.points) + " point elements kept, not filtered");
  return s;
}

}  // namespace

Mesh load_obj(const fs::path& path, std::string& data, LoadReport& rep, Progress& progress,
              FileAttributes* attrs) {
  ObjScan scan = scan_obj(path, data, progress);
  Soup s = soup_of_scan(scan, rep);
  std::vector<int>().swap(scan.corners);
  weld_exact(s, rep);
  Mesh m = build_mesh(path, std::move(s), rep, progress, attrs);
  // What else the file carries, once the scan is gone (the kept text is the
  // file's size less the coordinates), and only for a caller who asked.
  if (attrs) keep_obj(std::move(data), *attrs);  // the file's bytes are kept, not copied
  return m;
}

Soup read_obj(const fs::path& path, const std::string& data, LoadReport& rep, Progress& progress) {
  ObjScan scan = scan_obj(path, data, progress);
  Soup s = soup_of_scan(scan, rep);
  keep_obj(data, s.attrs);
  return s;
}

}  // namespace bmd::io
