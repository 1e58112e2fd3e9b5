// OBJ reader: `v` and `f` (any arity, v, v/vt, v//vn or v/vt/vn corners,
// also with an empty trailing field as in "1//", negative indices), lines
// continued with a trailing backslash; everything else the file carries
// (texture coordinates, normals, groups, materials, lines, points) is kept
// by keep_obj.cpp for writing back.
//
// The scan below is the parse of record: every byte of the mesh comes from
// it. tinyobjloader parses the same bytes again on a second thread only to
// cross-check it (TinyObjCheck). Measured on a 2-core AMD EPYC VM shared
// with other builds, `/usr/bin/time bmd info FILE`, five alternating runs,
// medians of wall time, user CPU and peak RSS:
//   stanford-bunny.obj (2.4 MB): with check 0.38 s, 0.09 s, 35 MiB;
//                                scan only  0.21 s, 0.07 s, 22 MiB
//   557K-vertex OBJ (61 MB):     with check 4.09 s, 1.34 s, 430 MiB;
//                                scan only  1.59 s, 0.63 s, 242 MiB
// and tinyobjloader's own parse of the 61 MB file takes 2.3 s (one run). Its
// numbers cannot replace the scan's: on that file 66% of the coordinates it
// reads differ in the last bits from the correctly rounded value (46% on the
// bundled bunny), so it cannot be the parse of record without changing every
// output. These figures do not defend the check (double the CPU, 1.8x the
// peak memory); removing it takes tinyobjloader out of the load path, which
// is a decision about a dependency the user chose, left open here.
#include "core/io/readers.h"
#include "core/io/text_scan.h"
#include "core/io/verbatim.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <atomic>
#include <climits>
#include <cmath>
#include <exception>
#include <istream>
#include <streambuf>
#include <thread>
#include <vector>

namespace bmd::io {

namespace fs = std::filesystem;

namespace {

// OBJ: tinyobjloader for the structure, plus a line scan of our own because
// tinyobjloader silently reads nan/inf/garbage as 0, keeps out-of-range
// indices (only a warning), drops faces with < 3 corners, and its number
// parser is not correctly rounded (so it would break bit-exact round trips).

struct ObjScan {
  std::vector<Vec3> vertices;
  std::vector<int> corners;             // resolved 0-based, flattened
  std::vector<std::uint32_t> arity;     // corners per face
  std::size_t lines = 0, points = 0;
  bool mtllib = false;
};

// Where a physical line ends: at \n, \r\n or \r, as tinyobjloader's
// safeGetline sees them. Returns the start of the next line.
inline const char* line_end(const char* p, const char* end, std::string_view& line) {
  const char* b = p;
  while (p < end && *p != '\n' && *p != '\r') ++p;
  line = std::string_view(b, static_cast<std::size_t>(p - b));
  if (p < end) {
    if (*p == '\r' && p + 1 < end && p[1] == '\n') ++p;
    ++p;
  }
  return p;
}

// A line continued on the next one: its last non-blank byte is a backslash
// (the OBJ format allows it). Comments are not continued: a path in a
// comment may well end in one.
inline bool continues(std::string_view s) {
  std::size_t i = s.find_last_not_of(" \t");
  return i != std::string_view::npos && s[i] == '\\' && s.substr(s.find_first_not_of(" \t"), 1) != "#";
}

// Calls f(logical line without leading blanks, number of its first physical
// line, bytes consumed) for every non-blank, non-comment line. A logical line
// is a physical one, or several joined at a trailing backslash (which, with
// the line end, becomes one space).
template <class F>
void obj_lines(const std::string& data, F&& f) {
  const char* p = data.data();
  const char* end = p + data.size();
  std::size_t line = 0;
  std::string joined;
  while (p < end) {
    std::string_view s;
    p = line_end(p, end, s);
    const std::size_t first = ++line;
    if (continues(s)) {
      joined.clear();
      do {
        joined.append(s.substr(0, s.find_last_not_of(" \t")));
        joined += ' ';
        if (p >= end) break;
        p = line_end(p, end, s);
        ++line;
        if (!continues(s)) joined.append(s);
      } while (continues(s));
      s = joined;
    }
    std::size_t i = 0;
    while (i < s.size() && is_space_or_tab(s[i])) ++i;
    s.remove_prefix(i);
    if (s.empty() || s[0] == '#') continue;
    f(s, first, static_cast<std::size_t>(p - data.data()));
  }
}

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

// tinyobjloader's reading of the file, run on a thread of its own while the
// scan and the mesh build run on the caller's: the two parses are
// independent, so the overlap hides part of the second parse's time on an
// idle multi-core machine (not on a busy one; figures at the top).
// Destruction cancels and joins, so an error in the scan never waits for the
// whole file to be parsed twice. The price of the overlap, accepted: both
// readings are held while the mesh is built (about 40 more bytes per face
// corner at the peak), and the rare disagreement (an internal error) is
// reported after the build rather than before it.
class TinyObjCheck {
 public:
  explicit TinyObjCheck(const std::string& data) : buf_(data, cancel_) {
    thread_ = std::thread([this, &data] {
      try {
        // On this thread too: the rewrite is needed rarely, the test for it
        // is a pass over the bytes.
        if (needs_rewrite_for_tinyobj(data)) {
          rewritten_ = rewritten_for_tinyobj(data);
          buf_.data = &rewritten_;
        }
        std::istream in(&buf_);
        // No MaterialReader: `mtllib` must never make us open another file.
        ok_ = tinyobj::LoadObj(&attrib_, &shapes_, &materials_, &warn_, &err_, &in, nullptr,
                               /*triangulate=*/false);
      } catch (...) {
        error_ = std::current_exception();
      }
    });
  }
  ~TinyObjCheck() {
    cancel_ = true;
    if (thread_.joinable()) thread_.join();
  }
  TinyObjCheck(const TinyObjCheck&) = delete;
  TinyObjCheck& operator=(const TinyObjCheck&) = delete;

  // Frees tinyobjloader's reading (after verify).
  void release() {
    attrib_ = {};
    std::vector<tinyobj::shape_t>().swap(shapes_);
    std::vector<tinyobj::material_t>().swap(materials_);
    std::string().swap(rewritten_);
  }

  // Waits for the parse; throws unless it read what the scan read.
  void verify(const fs::path& path, std::size_t vertices, const std::vector<int>& corners) {
    thread_.join();
    if (error_) std::rethrow_exception(error_);
    if (!ok_) {
      std::string e = err_.substr(0, err_.find('\n'));
      throw IoError(path, "parse error: " + (e.empty() ? std::string("tinyobjloader failed") : e));
    }
    std::size_t tv = attrib_.vertices.size() / 3;
    std::size_t tc = 0;
    for (const auto& sh : shapes_) tc += sh.mesh.indices.size();
    if (tv != vertices || tc != corners.size())
      throw IoError(path, "internal: tinyobjloader read " + std::to_string(tv) + " vertices and " +
                              std::to_string(tc) + " face corners, the validation scan " +
                              std::to_string(vertices) + " and " + std::to_string(corners.size()));
    std::size_t k = 0;
    for (const auto& sh : shapes_)
      for (const auto& ix : sh.mesh.indices) {
        if (ix.vertex_index != corners[k])
          throw IoError(path, "internal: tinyobjloader and the validation scan disagree on face corner " +
                                  std::to_string(k));
        ++k;
      }
  }

 private:
  // The file's bytes in 1 MiB windows; reads as end of file once cancelled.
  struct Window : std::streambuf {
    Window(const std::string& d, const std::atomic<bool>& c) : data(&d), cancel(c) {}
    int_type underflow() override {
      if (cancel.load(std::memory_order_relaxed) || at >= data->size()) return traits_type::eof();
      char* b = const_cast<char*>(data->data()) + at;  // never written: the stream is input only
      std::size_t n = std::min<std::size_t>(data->size() - at, std::size_t{1} << 20);
      at += n;
      setg(b, b, b + n);
      return traits_type::to_int_type(*b);
    }
    const std::string* data;
    const std::atomic<bool>& cancel;
    std::size_t at = 0;
  };

  std::atomic<bool> cancel_{false};
  std::string rewritten_;  // what tinyobjloader reads, when the file needs it
  Window buf_;
  tinyobj::attrib_t attrib_;
  std::vector<tinyobj::shape_t> shapes_;
  std::vector<tinyobj::material_t> materials_;
  std::string warn_, err_;
  bool ok_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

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
  TinyObjCheck check(data);
  ObjScan scan = scan_obj(path, data, progress);
  Soup s = soup_of_scan(scan, rep);
  weld_exact(s, rep);
  const std::size_t vertices = s.vertices.size();
  Mesh m = build_mesh(path, std::move(s), rep, progress, attrs);
  check.verify(path, vertices, scan.corners);
  // What else the file carries, once tinyobjloader's reading and the scan
  // are gone (the kept text is the file's size less the coordinates), and
  // only for a caller who asked.
  check.release();
  std::vector<int>().swap(scan.corners);
  if (attrs) keep_obj(std::move(data), *attrs);  // the file's bytes are kept, not copied
  return m;
}

Soup read_obj(const fs::path& path, const std::string& data, LoadReport& rep, Progress& progress) {
  TinyObjCheck check(data);
  ObjScan scan = scan_obj(path, data, progress);
  Soup s = soup_of_scan(scan, rep);
  keep_obj(data, s.attrs);
  check.verify(path, s.vertices.size(), scan.corners);
  return s;
}

}  // namespace bmd::io
