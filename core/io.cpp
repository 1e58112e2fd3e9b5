// Mesh file IO. Readers validate everything a later stage would trip over
// (non-finite coordinates, bad indices, absurd header counts) and turn it into
// an IoError naming the line or element; writers go through a temporary file.
#include "io.h"

#include "errors.h"

#include <tiny_obj_loader.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <istream>
#include <limits>
#include <optional>
#include <streambuf>
#include <string_view>
#include <system_error>
#include <thread>
#include <unordered_map>

namespace bmd {

namespace fs = std::filesystem;

namespace {

constexpr const char* kExpected = "(expected .obj, .ply, .off or .stl)";

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

std::string errno_text(int e) { return std::generic_category().message(e); }

std::string line_prefix(std::size_t line) { return "line " + std::to_string(line) + ": "; }

std::string value_name(double v) {
  if (std::isnan(v)) return "nan";
  return v > 0 ? "inf" : "-inf";
}

// ---------------------------------------------------------------------------
// Numbers. std::from_chars is correctly rounded, which is what makes written
// doubles come back bit-exact; it also recognises nan/inf so they can be
// reported instead of being mistaken for garbage.

template <class F>
bool parse_float(std::string_view tok, F& out) {
  if (!tok.empty() && tok[0] == '+') {
    tok.remove_prefix(1);
    if (!tok.empty() && tok[0] == '-') return false;
  }
  if (tok.empty()) return false;
  const char* end = tok.data() + tok.size();
  auto [p, ec] = std::from_chars(tok.data(), end, out);
  if (p != end) return false;
  if (ec == std::errc::result_out_of_range) {
    // Overflow or underflow: strtod says which (inf or a tiny value / zero).
    std::string s(tok);
    out = static_cast<F>(std::strtod(s.c_str(), nullptr));
    return true;
  }
  return ec == std::errc();
}

bool parse_int(std::string_view tok, std::int64_t& out) {
  if (!tok.empty() && tok[0] == '+') {
    tok.remove_prefix(1);
    if (!tok.empty() && tok[0] == '-') return false;
  }
  if (tok.empty()) return false;
  const char* end = tok.data() + tok.size();
  auto [p, ec] = std::from_chars(tok.data(), end, out);
  return ec == std::errc() && p == end;
}

bool parse_count(std::string_view tok, std::uint64_t& out) {
  if (tok.empty() || tok[0] == '-') return false;
  const char* end = tok.data() + tok.size();
  auto [p, ec] = std::from_chars(tok.data(), end, out);
  return ec == std::errc() && p == end;
}

// ---------------------------------------------------------------------------
// Progress and cancellation.

class Progress {
 public:
  Progress(const LoadOptions& o, const fs::path& path) : fn_(o.progress), path_(path) {}
  void report(double f) {
    if (fn_ && !fn_(static_cast<float>(std::clamp(f, 0.0, 1.0)))) throw Cancelled();
  }
  // Parsing covers 0..0.8; called often, reports about once per MiB.
  void parsed(std::size_t done, std::size_t total) {
    if (!fn_ || done < next_) return;
    next_ = done + (std::size_t{1} << 20);
    report(total ? 0.8 * static_cast<double>(done) / static_cast<double>(total) : 0.8);
  }

 private:
  const ProgressFn& fn_;
  const fs::path& path_;
  std::size_t next_ = 0;
};

// ---------------------------------------------------------------------------
// What every reader produces: positions in file order and triangles.

struct Soup {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
};

void fan(Soup& s, const int* c, std::size_t n, LoadReport& rep) {
  if (n > 3) ++rep.polygons_triangulated;
  for (std::size_t i = 1; i + 1 < n; ++i) s.triangles.push_back({c[0], c[i], c[i + 1]});
}

// Mirrors the checks OpenMesh's add_face makes before changing anything, so
// non-manifold faces go straight to the split path without OpenMesh printing
// "complex vertex/edge" or "patch re-linking failed" for each of them.
bool can_add(const Mesh& m, const std::array<Mesh::VertexHandle, 3>& v) {
  if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) return false;
  Mesh::HalfedgeHandle h[3];
  for (int i = 0; i < 3; ++i) {
    if (!m.is_boundary(v[i])) return false;
    h[i] = m.find_halfedge(v[i], v[(i + 1) % 3]);
    if (h[i].is_valid() && !m.is_boundary(h[i])) return false;
  }
  // Two existing edges meeting at a corner whose boundary does not already
  // run from one to the other: OpenMesh moves the fan in between to another
  // boundary gap at that corner, and fails if there is none. The walk only
  // follows halfedges into that corner, which relinking at the other corners
  // does not touch, so checking each corner on its own is exact.
  for (int i = 0; i < 3; ++i) {
    auto inner_prev = h[i], inner_next = h[(i + 1) % 3];
    if (!inner_prev.is_valid() || !inner_next.is_valid() || m.next_halfedge_handle(inner_prev) == inner_next)
      continue;
    auto b = m.opposite_halfedge_handle(inner_next);
    const std::size_t limit = m.n_halfedges() + 1;  // only a corrupt mesh loops
    std::size_t steps = 0;
    do {
      b = m.opposite_halfedge_handle(m.next_halfedge_handle(b));
    } while (!m.is_boundary(b) && ++steps < limit);
    if (b == inner_prev || !m.is_boundary(b)) return false;
  }
  return true;
}

Mesh build_mesh(const Soup& s, LoadReport& rep, Progress& progress) {
  Mesh m;
  m.reserve(s.vertices.size(), s.triangles.size() * 3 / 2 + 3, s.triangles.size());
  for (const auto& p : s.vertices) m.add_vertex(p);
  std::size_t k = 0;
  for (const auto& t : s.triangles) {
    if ((++k & 0xffff) == 0)
      progress.report(0.8 + 0.2 * static_cast<double>(k) / static_cast<double>(s.triangles.size()));
    std::array<Mesh::VertexHandle, 3> v{Mesh::VertexHandle(t[0]), Mesh::VertexHandle(t[1]),
                                        Mesh::VertexHandle(t[2])};
    if (can_add(m, v) && m.add_face(v[0], v[1], v[2]).is_valid()) continue;
    // Keep the face anyway, on its own copies of the corners.
    std::array<Mesh::VertexHandle, 3> c;
    for (int i = 0; i < 3; ++i) {
      const Vec3 p = m.point(v[i]);  // a copy: add_vertex may reallocate the points
      c[i] = m.add_vertex(p);
    }
    m.add_face(c[0], c[1], c[2]);
    ++rep.faces_on_split_vertices;
    rep.vertices_added_by_split += 3;
  }
  rep.unreferenced_vertices = 0;
  for (auto vh : m.vertices())
    if (!m.halfedge_handle(vh).is_valid()) ++rep.unreferenced_vertices;
  if (rep.faces_on_split_vertices)
    rep.notes.push_back(std::to_string(rep.faces_on_split_vertices) +
                        " faces added on copied vertices (non-manifold edges or vertices, or repeated corners)");
  return m;
}

// ---------------------------------------------------------------------------
// Whole-file input.

std::string read_whole_file(const fs::path& path) {
  std::error_code ec;
  auto st = fs::status(path, ec);
  if (ec || !fs::exists(st)) {
    if (ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory)
      throw IoError(path, "cannot open: " + ec.message());
    throw IoError(path, "no such file");
  }
  if (fs::is_directory(st)) throw IoError(path, "is a directory");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw IoError(path, "cannot open: " + errno_text(errno));
  std::string data;
  struct stat sb;
  // One allocation for regular files; the loop below still copes with a file
  // that changes size while it is read.
  if (::fstat(::fileno(f), &sb) == 0 && S_ISREG(sb.st_mode) && sb.st_size > 0)
    data.reserve(static_cast<std::size_t>(sb.st_size) + 1);
  char buf[1 << 16];
  for (;;) {
    std::size_t n = std::fread(buf, 1, sizeof buf, f);
    data.append(buf, n);
    if (n < sizeof buf) break;
  }
  bool bad = std::ferror(f);
  int e = errno;
  std::fclose(f);
  if (bad) throw IoError(path, "read failed: " + errno_text(e));
  if (data.empty()) throw IoError(path, "file is empty");
  return data;
}

// ---------------------------------------------------------------------------
// Whitespace-separated tokens with line numbers (OFF, ASCII PLY, ASCII STL).

struct Text {
  const char* p;
  const char* end;
  bool hash_comments = false;
  std::size_t line = 1;

  static bool blank(char c) { return c == ' ' || c == '\t' || c == '\f' || c == '\v'; }

  void newline() {
    if (*p == '\r' && p + 1 < end && p[1] == '\n') ++p;
    ++p;
    ++line;
  }
  void skip_comment() {
    while (p < end && *p != '\n' && *p != '\r') ++p;
  }
  // Next token and the line it is on; empty at end of file.
  std::string_view next(std::size_t* at = nullptr) {
    for (;;) {
      while (p < end && blank(*p)) ++p;
      if (p >= end) return {};
      if (*p == '\n' || *p == '\r') {
        newline();
        continue;
      }
      if (hash_comments && *p == '#') {
        skip_comment();
        continue;
      }
      break;
    }
    const char* b = p;
    while (p < end && !blank(*p) && *p != '\n' && *p != '\r' && !(hash_comments && *p == '#')) ++p;
    if (at) *at = line;
    return {b, static_cast<std::size_t>(p - b)};
  }
  // True if another token follows on the current line.
  bool more_on_line() {
    while (p < end && blank(*p)) ++p;
    return p < end && *p != '\n' && *p != '\r' && !(hash_comments && *p == '#');
  }
  void skip_line() {
    skip_comment();
    if (p < end) newline();
  }
  std::size_t remaining() const { return static_cast<std::size_t>(end - p); }
};

// "header declares N vertices but ..." unless N elements of at least
// `min_bytes` each fit into what is left; keeps reserve() honest.
void check_fits(const fs::path& path, std::uint64_t count, std::uint64_t min_bytes, const std::string& what,
                std::uint64_t& budget, std::size_t data_bytes) {
  if (min_bytes && count > budget / min_bytes)
    throw IoError(path, "header declares " + std::to_string(count) + " " + what + " but the file has only " +
                            std::to_string(data_bytes) + " bytes of data");
  budget -= count * min_bytes;
}

void check_int_range(const fs::path& path, std::uint64_t count, const std::string& what) {
  if (count > static_cast<std::uint64_t>(INT_MAX))
    throw IoError(path, "header declares " + std::to_string(count) + " " + what + ", more than the " +
                            std::to_string(INT_MAX) + " supported");
}

// ---------------------------------------------------------------------------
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

bool obj_space(char c) { return c == ' ' || c == '\t'; }

// Splits at spaces/tabs like tinyobjloader does.
template <class F>
void obj_tokens(std::string_view s, F&& f) {
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && obj_space(s[i])) ++i;
    std::size_t b = i;
    while (i < s.size() && !obj_space(s[i])) ++i;
    if (i > b) f(s.substr(b, i - b));
  }
}

// Calls f(line text without leading blanks, line number, bytes consumed) for
// every non-blank, non-comment line; line ends exactly as tinyobjloader's
// safeGetline sees them: \n, \r\n or \r.
template <class F>
void obj_lines(const std::string& data, F&& f) {
  const char* p = data.data();
  const char* end = p + data.size();
  std::size_t line = 0;
  while (p < end) {
    const char* b = p;
    while (p < end && *p != '\n' && *p != '\r') ++p;
    std::string_view s(b, static_cast<std::size_t>(p - b));
    if (p < end) {
      if (*p == '\r' && p + 1 < end && p[1] == '\n') ++p;
      ++p;
    }
    ++line;
    std::size_t i = 0;
    while (i < s.size() && obj_space(s[i])) ++i;
    s.remove_prefix(i);
    if (s.empty() || s[0] == '#') continue;
    f(s, line, static_cast<std::size_t>(p - data.data()));
  }
}

ObjScan scan_obj(const fs::path& path, const std::string& data, Progress& progress) {
  ObjScan r;
  // Positive indices may refer forward, so count all vertices first; then the
  // first problem in file order is the one reported.
  std::int64_t total = 0;
  std::size_t faces = 0;
  obj_lines(data, [&](std::string_view s, std::size_t, std::size_t) {
    if (s.size() == 1 || obj_space(s[1])) {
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
    bool word_end = s.size() == 1 || obj_space(s[1]);
    if (c0 == 'v' && word_end) {
      std::size_t vi = r.vertices.size();
      // Built only on error: this runs once per vertex/face.
      auto pre = [&] { return line_prefix(line) + "vertex " + std::to_string(vi) + ": "; };
      double xyz[3];
      int n = 0;
      obj_tokens(s.substr(1), [&](std::string_view t) {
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
      obj_tokens(s.substr(1), [&](std::string_view t) {
        // v, v/vt, v//vn or v/vt/vn, as tinyobjloader accepts them; every
        // present index must be a non-zero integer.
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
          if (parts[k].empty() && k == 1 && np == 3) continue;  // v//vn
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
    } else if (s.size() > 6 && s.substr(0, 6) == "mtllib" && obj_space(s[6])) {
      r.mtllib = true;
    }
  });
  return r;
}

// tinyobjloader's reading of the file, run on a thread of its own while the
// scan and the mesh build run on the caller's: the two parses are
// independent, and the overlap keeps loading near tinyobjloader's own time.
// Destruction cancels and joins, so an error in the scan never waits for the
// whole file to be parsed twice. The price of the overlap, accepted: both
// readings are held while the mesh is built (about 40 more bytes per face
// corner at the peak), and the rare disagreement (an internal error) is
// reported after the build rather than before it.
class TinyObjCheck {
 public:
  explicit TinyObjCheck(const std::string& data) : buf_(data, cancel_) {
    thread_ = std::thread([this] {
      try {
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
    Window(const std::string& d, const std::atomic<bool>& c) : data(d), cancel(c) {}
    int_type underflow() override {
      if (cancel.load(std::memory_order_relaxed) || at >= data.size()) return traits_type::eof();
      char* b = const_cast<char*>(data.data()) + at;  // never written: the stream is input only
      std::size_t n = std::min<std::size_t>(data.size() - at, std::size_t{1} << 20);
      at += n;
      setg(b, b, b + n);
      return traits_type::to_int_type(*b);
    }
    const std::string& data;
    const std::atomic<bool>& cancel;
    std::size_t at = 0;
  };

  std::atomic<bool> cancel_{false};
  Window buf_;
  tinyobj::attrib_t attrib_;
  std::vector<tinyobj::shape_t> shapes_;
  std::vector<tinyobj::material_t> materials_;
  std::string warn_, err_;
  bool ok_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

Soup read_obj(const fs::path& path, const std::string& data, LoadReport& rep, Progress& progress,
              ObjScan& scan) {
  scan = scan_obj(path, data, progress);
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
  rep.file_vertices = s.vertices.size();
  rep.file_faces = scan.arity.size();
  if (scan.mtllib) rep.notes.push_back("mtllib ignored: materials are not needed for geometry");
  if (scan.lines) rep.notes.push_back(std::to_string(scan.lines) + " line elements ignored");
  if (scan.points) rep.notes.push_back(std::to_string(scan.points) + " point elements ignored");
  return s;
}

// ---------------------------------------------------------------------------
// OFF

Soup read_off(const fs::path& path, const std::string& data, LoadReport& rep, Progress& progress) {
  Text t{data.data(), data.data() + data.size(), true};
  std::size_t ln = 1;
  std::string_view head = t.next(&ln);
  // [ST][C][N][4][n]OFF; the optional parts add per-vertex values we skip.
  std::string h(head);
  bool ok = h.size() >= 3 && h.compare(h.size() - 3, 3, "OFF") == 0;
  std::string prefix = ok ? h.substr(0, h.size() - 3) : "";
  if (ok) {
    std::string rest = prefix;
    if (rest.rfind("ST", 0) == 0) rest.erase(0, 2);
    if (!rest.empty() && rest[0] == 'C') rest.erase(0, 1);
    if (!rest.empty() && rest[0] == 'N') rest.erase(0, 1);
    if (rest.find('4') != std::string::npos || rest.find('n') != std::string::npos)
      throw IoError(path, line_prefix(ln) + "'" + h + "' (4D or n-dimensional OFF) is not supported");
    ok = rest.empty();
  }
  if (!ok) throw IoError(path, line_prefix(ln) + "not an OFF file (expected 'OFF', found '" + h + "')");

  std::uint64_t counts[2];
  const char* names[2] = {"vertex", "face"};
  for (int i = 0; i < 2; ++i) {
    std::string_view c = t.next(&ln);
    if (c.empty()) throw IoError(path, line_prefix(ln) + "unexpected end of file in the header");
    if (!parse_count(c, counts[i]))
      throw IoError(path, line_prefix(ln) + "bad " + names[i] + " count '" + std::string(c) + "'");
  }
  if (t.more_on_line()) t.next();  // the edge count, unused
  t.skip_line();
  const std::uint64_t nv = counts[0], nf = counts[1];
  // ASCII: every value takes at least 2 bytes (digit + separator), a
  // vertex 3 values, a face at least 4; the last value may lack its separator.
  std::size_t data_bytes = t.remaining();
  std::uint64_t budget = data_bytes + 1;
  check_fits(path, nv, 6, "vertices", budget, data_bytes);
  check_fits(path, nf, 8, "faces", budget, data_bytes);
  check_int_range(path, nv, "vertices");
  check_int_range(path, nf, "faces");

  Soup s;
  s.vertices.reserve(nv);
  for (std::uint64_t i = 0; i < nv; ++i) {
    double xyz[3];
    for (int k = 0; k < 3; ++k) {
      std::string_view tok = t.next(&ln);
      // Built only on error: this runs once per vertex/face.
      auto pre = [&] { return line_prefix(tok.empty() ? t.line : ln) + "vertex " + std::to_string(i) + ": "; };
      if (tok.empty()) throw IoError(path, pre() + "unexpected end of file");
      if (!parse_float(tok, xyz[k])) throw IoError(path, pre() + "bad coordinate '" + std::string(tok) + "'");
      if (!std::isfinite(xyz[k]))
        throw IoError(path, pre() + "coordinate is not finite (" + std::string(tok) + ")");
    }
    s.vertices.emplace_back(xyz[0], xyz[1], xyz[2]);
    t.skip_line();  // normals, colours, texture coordinates
    progress.parsed(data.size() - t.remaining(), data.size());
  }
  s.triangles.reserve(nf);
  std::vector<int> c;
  for (std::uint64_t f = 0; f < nf; ++f) {
    std::string_view tok = t.next(&ln);
    // Built only on error: this runs once per vertex/face.
    auto pre = [&] { return line_prefix(tok.empty() ? t.line : ln) + "face " + std::to_string(f) + ": "; };
    if (tok.empty()) throw IoError(path, pre() + "unexpected end of file");
    std::int64_t n;
    if (!parse_int(tok, n)) throw IoError(path, pre() + "bad corner count '" + std::string(tok) + "'");
    if (n < 3) throw IoError(path, pre() + "has " + std::to_string(n) + " corners (at least 3 needed)");
    c.clear();
    for (std::int64_t k = 0; k < n; ++k) {
      std::string_view it = t.next(&ln);
      if (it.empty()) throw IoError(path, line_prefix(t.line) + "face " + std::to_string(f) + ": unexpected end of file");
      std::int64_t v;
      if (!parse_int(it, v))
        throw IoError(path, line_prefix(ln) + "face " + std::to_string(f) + ": bad vertex index '" +
                                std::string(it) + "'");
      if (v < 0 || static_cast<std::uint64_t>(v) >= nv)
        throw IoError(path, line_prefix(ln) + "face " + std::to_string(f) + ": vertex index " +
                                std::to_string(v) + " is out of range (the file has " + std::to_string(nv) +
                                " vertices)");
      c.push_back(static_cast<int>(v));
    }
    fan(s, c.data(), c.size(), rep);
    t.skip_line();  // optional face colour
    progress.parsed(data.size() - t.remaining(), data.size());
  }
  rep.format = "off";
  rep.file_vertices = nv;
  rep.file_faces = nf;
  return s;
}

// ---------------------------------------------------------------------------
// PLY

enum class Scalar { I8, U8, I16, U16, I32, U32, F32, F64 };

bool scalar_of(std::string_view n, Scalar& s) {
  static const std::pair<std::string_view, Scalar> table[] = {
      {"char", Scalar::I8},     {"int8", Scalar::I8},     {"uchar", Scalar::U8},   {"uint8", Scalar::U8},
      {"short", Scalar::I16},   {"int16", Scalar::I16},   {"ushort", Scalar::U16}, {"uint16", Scalar::U16},
      {"int", Scalar::I32},     {"int32", Scalar::I32},   {"uint", Scalar::U32},   {"uint32", Scalar::U32},
      {"float", Scalar::F32},   {"float32", Scalar::F32}, {"double", Scalar::F64}, {"float64", Scalar::F64}};
  for (auto& [name, t] : table)
    if (n == name) {
      s = t;
      return true;
    }
  return false;
}

std::size_t scalar_size(Scalar s) {
  switch (s) {
    case Scalar::I8: case Scalar::U8: return 1;
    case Scalar::I16: case Scalar::U16: return 2;
    case Scalar::I32: case Scalar::U32: case Scalar::F32: return 4;
    case Scalar::F64: return 8;
  }
  return 1;
}

struct PlyProp {
  std::string name;
  bool list = false;
  Scalar count_type = Scalar::U8, type = Scalar::F32;
};

enum class Kind { Vertex, Face, Strips, Other };

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProp> props;
  std::size_t line = 0;
  Kind kind = Kind::Other;
  int xyz[3] = {-1, -1, -1};  // property positions (vertex)
  int indices = -1;           // property position of the index list (face, tristrips)
};

enum class ReadStatus { Ok, Eof, Bad };

struct BinReader {
  const unsigned char* p;
  const unsigned char* end;
  bool big;

  template <class T>
  T get() {
    T v;
    unsigned char b[sizeof(T)];
    std::memcpy(b, p, sizeof(T));
    if (big != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
    std::memcpy(&v, b, sizeof(T));
    p += sizeof(T);
    return v;
  }
  ReadStatus read(Scalar s, double& out) {
    if (static_cast<std::size_t>(end - p) < scalar_size(s)) return ReadStatus::Eof;
    switch (s) {
      case Scalar::I8: out = get<std::int8_t>(); break;
      case Scalar::U8: out = get<std::uint8_t>(); break;
      case Scalar::I16: out = get<std::int16_t>(); break;
      case Scalar::U16: out = get<std::uint16_t>(); break;
      case Scalar::I32: out = get<std::int32_t>(); break;
      case Scalar::U32: out = get<std::uint32_t>(); break;
      case Scalar::F32: out = get<float>(); break;
      case Scalar::F64: out = get<double>(); break;
    }
    return ReadStatus::Ok;
  }
  // Skips n values without reading them one by one.
  ReadStatus skip(Scalar s, std::uint64_t n) {
    if (n > static_cast<std::uint64_t>(end - p) / scalar_size(s)) return ReadStatus::Eof;
    p += n * scalar_size(s);
    return ReadStatus::Ok;
  }
  // Whether n values could still follow (keeps a bogus list length from
  // growing a vector until the end of the file).
  bool may_hold(Scalar s, std::uint64_t n) const {
    return n <= static_cast<std::uint64_t>(end - p) / scalar_size(s);
  }
  std::string where() const { return {}; }
  std::string last_token() const { return {}; }
  std::string value_text(double v) const {
    if (!std::isfinite(v)) return value_name(v);
    char b[32];
    auto r = std::to_chars(b, b + sizeof b, v);
    return std::string(b, r.ptr);
  }
  std::size_t offset(const char* base) const { return static_cast<std::size_t>(reinterpret_cast<const char*>(p) - base); }
};

struct AsciiReader {
  Text t;
  std::string_view last{};
  std::size_t last_line = 0;

  ReadStatus read(Scalar, double& out) {
    last = t.next(&last_line);
    if (last.empty()) {
      last_line = t.line;
      return ReadStatus::Eof;
    }
    return parse_float(last, out) ? ReadStatus::Ok : ReadStatus::Bad;
  }
  ReadStatus skip(Scalar s, std::uint64_t n) {
    double d;
    for (std::uint64_t i = 0; i < n; ++i) {
      ReadStatus r = read(s, d);
      if (r != ReadStatus::Ok) return r;
    }
    return ReadStatus::Ok;
  }
  bool may_hold(Scalar, std::uint64_t n) const { return n <= t.remaining() / 2 + 1; }
  std::string where() const { return line_prefix(last_line ? last_line : t.line); }
  std::string last_token() const { return std::string(last); }
  std::string value_text(double) const { return std::string(last); }
  std::size_t offset(const char* base) const { return static_cast<std::size_t>(t.p - base); }
};

std::string element_label(const PlyElement& e, std::uint64_t i) {
  const char* n = e.kind == Kind::Vertex ? "vertex" : e.kind == Kind::Face ? "face"
                  : e.kind == Kind::Strips ? "tristrip" : nullptr;
  return (n ? std::string(n) : e.name) + " " + std::to_string(i);
}

template <class R>
void read_ply_body(const fs::path& path, const std::string& data, R& r, std::vector<PlyElement>& elements,
                   std::uint64_t nv, Soup& s, LoadReport& rep, std::size_t& degenerate, Progress& progress) {
  std::vector<std::int64_t> list;
  std::vector<int> corners;
  for (auto& e : elements) {
    if (e.props.empty()) continue;  // nothing stored, however large the count
    for (std::uint64_t i = 0; i < e.count; ++i) {
      progress.parsed(r.offset(data.data()), data.size());
      double xyz[3] = {0, 0, 0};
      std::string coord_text[3];
      std::string coord_where;
      auto fail = [&](ReadStatus st, const std::string& what) {
        // Built only on error: this runs once per vertex/face.
        auto pre = [&] { return r.where() + element_label(e, i) + ": "; };
        if (st == ReadStatus::Eof) throw IoError(path, pre() + "unexpected end of file");
        throw IoError(path, pre() + "bad " + what + " '" + r.last_token() + "'");
      };
      for (std::size_t k = 0; k < e.props.size(); ++k) {
        const PlyProp& pr = e.props[k];
        double v = 0;
        ReadStatus st;
        if (!pr.list) {
          if ((st = r.read(pr.type, v)) != ReadStatus::Ok) fail(st, "number");
          for (int a = 0; a < 3; ++a)
            if (e.xyz[a] == static_cast<int>(k)) {
              xyz[a] = v;
              if (!std::isfinite(v)) {
                coord_text[a] = r.value_text(v);
                if (coord_where.empty()) coord_where = r.where();
              }
            }
          continue;
        }
        double cnt = 0;
        if ((st = r.read(pr.count_type, cnt)) != ReadStatus::Ok) fail(st, "list length");
        if (!(cnt >= 0) || cnt != std::floor(cnt) || cnt > 4294967295.0)
          throw IoError(path, r.where() + element_label(e, i) + ": bad list length '" +
                                  r.value_text(cnt) + "'");
        auto n = static_cast<std::uint64_t>(cnt);
        if (e.indices != static_cast<int>(k)) {
          if ((st = r.skip(pr.type, n)) != ReadStatus::Ok) fail(st, "number");
          continue;
        }
        list.clear();
        if (!r.may_hold(pr.type, n)) fail(ReadStatus::Eof, "");
        for (std::uint64_t j = 0; j < n; ++j) {
          if ((st = r.read(pr.type, v)) != ReadStatus::Ok) fail(st, "vertex index");
          if (v != std::floor(v) || std::fabs(v) > 9.0e15)
            throw IoError(path, r.where() + element_label(e, i) + ": bad vertex index '" + r.value_text(v) + "'");
          list.push_back(static_cast<std::int64_t>(v));
        }
      }
      // Built only on error: this runs once per vertex/face.
      auto pre = [&] { return r.where() + element_label(e, i) + ": "; };
      auto out_of_range = [&](std::int64_t v) {
        throw IoError(path, pre() + "vertex index " + std::to_string(v) + " is out of range (the file has " +
                                std::to_string(nv) + " vertices)");
      };
      if (e.kind == Kind::Vertex) {
        for (int a = 0; a < 3; ++a)
          if (!std::isfinite(xyz[a]))
            throw IoError(path, coord_where + element_label(e, i) + ": coordinate is not finite (" + coord_text[a] + ")");
        s.vertices.emplace_back(xyz[0], xyz[1], xyz[2]);
      } else if (e.kind == Kind::Face) {
        if (list.size() < 3)
          throw IoError(path, pre() + "has " + std::to_string(list.size()) + " corners (at least 3 needed)");
        corners.clear();
        for (auto v : list) {
          if (v < 0 || static_cast<std::uint64_t>(v) >= nv) out_of_range(v);
          corners.push_back(static_cast<int>(v));
        }
        fan(s, corners.data(), corners.size(), rep);
      } else if (e.kind == Kind::Strips) {
        // -1 restarts; triangle t of a strip is (a, b, c) for even t and
        // (b, a, c) for odd t; triangles with a repeated corner are the joints.
        std::size_t in_strip = 0;
        int a = -1, b = -1;
        for (auto v : list) {
          if (v == -1) {
            in_strip = 0;
            continue;
          }
          if (v < 0 || static_cast<std::uint64_t>(v) >= nv) out_of_range(v);
          int c = static_cast<int>(v);
          if (in_strip >= 2) {
            if (a == b || b == c || a == c)
              ++degenerate;
            else if ((in_strip - 2) % 2 == 0)
              s.triangles.push_back({a, b, c});
            else
              s.triangles.push_back({b, a, c});
          }
          a = b;
          b = c;
          ++in_strip;
        }
      }
    }
  }
}

Soup read_ply(const fs::path& path, const std::string& data, LoadReport& rep, Progress& progress) {
  // Header: text lines up to and including "end_header".
  std::vector<PlyElement> elements;
  std::string format;
  std::size_t pos = 0, line = 0;
  bool ended = false;
  while (pos < data.size() && !ended) {
    std::size_t nl = data.find('\n', pos);
    if (nl == std::string::npos) break;
    std::string_view l(data.data() + pos, nl - pos);
    pos = nl + 1;
    ++line;
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    std::vector<std::string_view> w;
    obj_tokens(l, [&](std::string_view t) { w.push_back(t); });
    std::string lp = line_prefix(line);
    if (line == 1) {
      if (w.size() != 1 || w[0] != "ply") throw IoError(path, lp + "not a PLY file (first line is not 'ply')");
      continue;
    }
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      if (w.size() < 2) throw IoError(path, lp + "incomplete format line");
      format = std::string(w[1]);
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
        throw IoError(path, lp + "unknown PLY format '" + format + "'");
    } else if (w[0] == "element") {
      if (w.size() != 3) throw IoError(path, lp + "expected 'element <name> <count>'");
      PlyElement e;
      e.name = std::string(w[1]);
      e.line = line;
      if (!parse_count(w[2], e.count)) throw IoError(path, lp + "bad element count '" + std::string(w[2]) + "'");
      elements.push_back(std::move(e));
    } else if (w[0] == "property") {
      if (elements.empty()) throw IoError(path, lp + "property before any element");
      PlyProp p;
      bool ok;
      if (w.size() >= 2 && w[1] == "list") {
        if (w.size() != 5) throw IoError(path, lp + "expected 'property list <count type> <type> <name>'");
        p.list = true;
        ok = scalar_of(w[2], p.count_type) && scalar_of(w[3], p.type);
        if (ok && (p.count_type == Scalar::F32 || p.count_type == Scalar::F64))
          throw IoError(path, lp + "list length type must be an integer type");
        p.name = std::string(w[4]);
      } else {
        if (w.size() != 3) throw IoError(path, lp + "expected 'property <type> <name>'");
        ok = scalar_of(w[1], p.type);
        p.name = std::string(w[2]);
      }
      if (!ok) throw IoError(path, lp + "unknown property type in '" + std::string(l) + "'");
      elements.back().props.push_back(std::move(p));
    } else if (w[0] == "end_header") {
      ended = true;
    } else {
      // Some exporters write free text into the header; it carries no structure.
      std::string text(l.substr(0, 60));
      rep.notes.push_back("PLY header line " + std::to_string(line) + " ignored: '" + text + "'");
    }
  }
  if (!ended) throw IoError(path, line == 0 || data.compare(0, 3, "ply") != 0
                                      ? "not a PLY file (first line is not 'ply')"
                                      : "no 'end_header' line in the PLY header");
  if (format.empty()) throw IoError(path, "no 'format' line in the PLY header");
  const bool ascii = format == "ascii";

  // Roles of the elements we understand.
  PlyElement* vertex = nullptr;
  for (auto& e : elements) {
    std::string lp = line_prefix(e.line);
    if (e.name == "vertex") {
      if (vertex) throw IoError(path, lp + "second 'vertex' element");
      vertex = &e;
      e.kind = Kind::Vertex;
      const char* axes[3] = {"x", "y", "z"};
      for (int a = 0; a < 3; ++a) {
        for (std::size_t k = 0; k < e.props.size(); ++k)
          if (e.props[k].name == axes[a]) e.xyz[a] = static_cast<int>(k);
        if (e.xyz[a] < 0) throw IoError(path, lp + "vertex element has no '" + axes[a] + "' property");
        if (e.props[e.xyz[a]].list) throw IoError(path, lp + "vertex property '" + axes[a] + "' is a list");
      }
    } else if (e.name == "face" || e.name == "tristrips") {
      e.kind = e.name == "face" ? Kind::Face : Kind::Strips;
      for (std::size_t k = 0; k < e.props.size(); ++k)
        if (e.props[k].list && (e.props[k].name == "vertex_indices" || e.props[k].name == "vertex_index"))
          e.indices = static_cast<int>(k);
      if (e.indices < 0) throw IoError(path, lp + e.name + " element has no 'vertex_indices' list");
    }
  }
  if (!vertex) throw IoError(path, "no 'vertex' element in the PLY header");

  // Sizes first: binary elements have exact minimum sizes, ASCII values need
  // at least 2 bytes each (the last one may lack its separator).
  const std::size_t data_bytes = data.size() - pos;
  std::uint64_t budget = data_bytes + (ascii ? 1 : 0);
  for (auto& e : elements) {
    std::uint64_t min = 0;
    for (auto& p : e.props) min += ascii ? 2 : scalar_size(p.list ? p.count_type : p.type);
    std::string what = e.kind == Kind::Vertex ? "vertices" : e.kind == Kind::Face ? "faces"
                       : "'" + e.name + "' elements";
    check_fits(path, e.count, min, what, budget, data_bytes);
  }
  check_int_range(path, vertex->count, "vertices");

  Soup s;
  s.vertices.reserve(vertex->count);
  std::size_t degenerate = 0;
  const std::uint64_t nv = vertex->count;
  if (ascii) {
    AsciiReader r{Text{data.data() + pos, data.data() + data.size()}};
    r.t.line = line + 1;
    read_ply_body(path, data, r, elements, nv, s, rep, degenerate, progress);
    rep.format = "ply-ascii";
  } else {
    auto* b = reinterpret_cast<const unsigned char*>(data.data());
    BinReader r{b + pos, b + data.size(), format == "binary_big_endian"};
    read_ply_body(path, data, r, elements, nv, s, rep, degenerate, progress);
    rep.format = r.big ? "ply-binary-be" : "ply-binary-le";
  }
  rep.file_vertices = nv;
  bool has_faces = false;
  for (auto& e : elements)
    if (e.kind == Kind::Face || e.kind == Kind::Strips) {
      rep.file_faces += e.count;
      has_faces = true;
    }
  if (degenerate)
    rep.notes.push_back("tristrips: " + std::to_string(degenerate) +
                        " degenerate joint triangles skipped (strip convention)");
  if (!has_faces) rep.notes.push_back("no face element: the file holds points only");
  return s;
}

// ---------------------------------------------------------------------------
// STL: a triangle soup; corners with bit-identical coordinates become one vertex.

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
  rep.file_vertices = s.vertices.size();
  rep.file_faces = n;
  stl_note(rep, std::size_t{n} * 3, s.vertices.size());
  return s;
}

Soup read_stl_ascii(const fs::path& path, const std::string& data, LoadReport& rep, Progress& progress) {
  Text t{data.data(), data.data() + data.size()};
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
  rep.file_vertices = s.vertices.size();
  rep.file_faces = facets;
  stl_note(rep, corners, s.vertices.size());
  return s;
}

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
  std::size_t i = 0;
  while (i < size && std::isspace(static_cast<unsigned char>(data[i]))) ++i;
  if (!(size - i >= 5 && iequals(std::string_view(data).substr(i, 5), "solid"))) throw IoError(path, mismatch);
  // Binary files often start with "solid" too; control bytes mean it is one.
  bool text = std::none_of(data.begin(), data.end(), [](char ch) {
    auto u = static_cast<unsigned char>(ch);
    return u < 0x20 && u != '\n' && u != '\r' && u != '\t' && u != '\f' && u != '\v';
  });
  if (!text) throw IoError(path, mismatch);
  return read_stl_ascii(path, data, rep, progress);
}

// ---------------------------------------------------------------------------
// Writing: a buffered temporary file, renamed over the target on success.

std::atomic<unsigned> g_tmp_counter{0};

class AtomicFile {
 public:
  AtomicFile(const fs::path& target, bool overwrite) : target_(target), overwrite_(overwrite) {
    std::error_code ec;
    auto st = fs::status(target, ec);
    if (!ec && fs::exists(st)) {
      if (fs::is_directory(st)) throw IoError(target, "is a directory");
      if (!overwrite) throw IoError(target, "file exists (use --overwrite to replace it)");
    }
    fs::path dir = target.parent_path();
    tmp_ = (dir.empty() ? fs::path(".") : dir) /
           ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
            std::to_string(g_tmp_counter++));
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd_ < 0) throw IoError(target, "cannot create file in directory: " + errno_text(errno));
    buf_.reserve(kBuf);
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!committed_) ::unlink(tmp_.c_str());
  }

  void put(std::string_view s) {
    buf_.append(s);
    if (buf_.size() >= kBuf) flush();
  }
  void put(const void* p, std::size_t n) { put(std::string_view(static_cast<const char*>(p), n)); }
  template <class T>
  void put_le(T v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
    put(b, sizeof(T));
  }
  void number(double v) {
    char b[32];
    auto r = std::to_chars(b, b + sizeof b, v);  // shortest form that reads back exactly
    put(std::string_view(b, static_cast<std::size_t>(r.ptr - b)));
  }
  void integer(long long v) {
    char b[24];
    auto r = std::to_chars(b, b + sizeof b, v);
    put(std::string_view(b, static_cast<std::size_t>(r.ptr - b)));
  }

  void commit() {
    flush();
    if (::fsync(fd_) != 0) fail("write failed: ");
    int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail("write failed: ");
    if (overwrite_) {
      std::error_code ec;
      fs::rename(tmp_, target_, ec);
      if (ec) throw IoError(target_, "cannot replace file: " + ec.message());
    } else {
      // No-replace rename closes the race with a file created meanwhile.
      if (::renameat2(AT_FDCWD, tmp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_NOREPLACE) != 0) {
        int e = errno;
        if (e == EEXIST) throw IoError(target_, "file exists (use --overwrite to replace it)");
        if (e != EINVAL && e != ENOSYS) throw IoError(target_, "cannot create file: " + errno_text(e));
        std::error_code ec;
        if (fs::exists(target_, ec)) throw IoError(target_, "file exists (use --overwrite to replace it)");
        fs::rename(tmp_, target_, ec);
        if (ec) throw IoError(target_, "cannot create file: " + ec.message());
      }
    }
    committed_ = true;
    // Make the rename itself durable; failure here loses nothing already written.
    fs::path dir = target_.parent_path();
    int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
      ::fsync(dfd);
      ::close(dfd);
    }
  }

 private:
  static constexpr std::size_t kBuf = std::size_t{1} << 20;

  [[noreturn]] void fail(const char* what) { throw IoError(target_, what + errno_text(errno)); }

  void flush() {
    const char* p = buf_.data();
    std::size_t n = buf_.size();
    while (n) {
      ssize_t w = ::write(fd_, p, n);
      if (w < 0) {
        if (errno == EINTR) continue;
        fail("write failed: ");
      }
      p += w;
      n -= static_cast<std::size_t>(w);
    }
    buf_.clear();
  }

  fs::path target_, tmp_;
  bool overwrite_;
  int fd_ = -1;
  bool committed_ = false;
  std::string buf_;
};

// Vertices (non-deleted, in index order) and triangles as indices into them.
struct Indexed {
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> f;
};

Indexed indexed(const Mesh& m, const fs::path& path) {
  Indexed r;
  std::vector<int> map(m.n_vertices(), -1);
  for (auto vh : m.all_vertices()) {
    if (m.has_vertex_status() && m.status(vh).deleted()) continue;
    const Vec3& p = m.point(vh);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw IoError(path, "vertex " + std::to_string(vh.idx()) + ": coordinate is not finite");
    map[vh.idx()] = static_cast<int>(r.v.size());
    r.v.push_back(p);
  }
  for (auto fh : m.all_faces()) {
    if (m.has_face_status() && m.status(fh).deleted()) continue;
    std::array<int, 3> t{};
    int k = 0;
    for (auto vh : m.fv_range(fh)) {
      if (k < 3) t[k] = map[vh.idx()];
      ++k;
    }
    if (k != 3) throw IoError(path, "face " + std::to_string(fh.idx()) + " is not a triangle");
    r.f.push_back(t);
  }
  return r;
}

void write_obj(AtomicFile& out, const Indexed& m) {
  out.put("# BMD Studio\n");
  for (const auto& p : m.v) {
    out.put("v ");
    out.number(p[0]);
    out.put(" ");
    out.number(p[1]);
    out.put(" ");
    out.number(p[2]);
    out.put("\n");
  }
  for (const auto& t : m.f) {
    out.put("f ");
    out.integer(t[0] + 1);
    out.put(" ");
    out.integer(t[1] + 1);
    out.put(" ");
    out.integer(t[2] + 1);
    out.put("\n");
  }
}

void write_ply(AtomicFile& out, const Indexed& m, bool ascii) {
  out.put(std::string("ply\nformat ") + (ascii ? "ascii" : "binary_little_endian") +
          " 1.0\ncomment BMD Studio\nelement vertex " + std::to_string(m.v.size()) +
          "\nproperty double x\nproperty double y\nproperty double z\nelement face " + std::to_string(m.f.size()) +
          "\nproperty list uchar int vertex_indices\nend_header\n");
  for (const auto& p : m.v) {
    for (int a = 0; a < 3; ++a) {
      if (ascii) {
        if (a) out.put(" ");
        out.number(p[a]);
      } else {
        out.put_le(p[a]);
      }
    }
    if (ascii) out.put("\n");
  }
  for (const auto& t : m.f) {
    if (ascii) {
      out.put("3");
      for (int c : t) {
        out.put(" ");
        out.integer(c);
      }
      out.put("\n");
    } else {
      out.put_le(std::uint8_t{3});
      for (int c : t) out.put_le(static_cast<std::int32_t>(c));
    }
  }
}

void write_off(AtomicFile& out, const Indexed& m) {
  out.put("OFF\n" + std::to_string(m.v.size()) + " " + std::to_string(m.f.size()) + " 0\n");
  for (const auto& p : m.v) {
    out.number(p[0]);
    out.put(" ");
    out.number(p[1]);
    out.put(" ");
    out.number(p[2]);
    out.put("\n");
  }
  for (const auto& t : m.f) {
    out.put("3 ");
    out.integer(t[0]);
    out.put(" ");
    out.integer(t[1]);
    out.put(" ");
    out.integer(t[2]);
    out.put("\n");
  }
}

void write_stl(AtomicFile& out, const Indexed& m, bool ascii, const fs::path& path) {
  if (m.f.size() > 0xffffffffull) throw IoError(path, "too many faces for STL");
  auto normal = [&](const std::array<int, 3>& t) {
    Vec3 n = OpenMesh::cross(m.v[t[1]] - m.v[t[0]], m.v[t[2]] - m.v[t[0]]);
    double l = n.norm();
    return l > 0 ? Vec3(n / l) : Vec3(0, 0, 0);
  };
  if (ascii) {
    out.put("solid bmd\n");
    for (const auto& t : m.f) {
      Vec3 n = normal(t);
      out.put("facet normal ");
      for (int a = 0; a < 3; ++a) {
        if (a) out.put(" ");
        out.number(static_cast<float>(n[a]));
      }
      out.put("\nouter loop\n");
      for (int c : t) {
        out.put("vertex ");
        for (int a = 0; a < 3; ++a) {
          if (a) out.put(" ");
          // The float's exact value in double digits: every reader, float or
          // double, gets the stored float back.
          out.number(static_cast<double>(static_cast<float>(m.v[c][a])));
        }
        out.put("\n");
      }
      out.put("endloop\nendfacet\n");
    }
    out.put("endsolid bmd\n");
    return;
  }
  // The header must not start with "solid", or readers may take it for ASCII.
  char header[80];
  std::memset(header, ' ', sizeof header);
  const char id[] = "BMD Studio binary STL";
  std::memcpy(header, id, sizeof id - 1);
  out.put(header, sizeof header);
  out.put_le(static_cast<std::uint32_t>(m.f.size()));
  for (const auto& t : m.f) {
    Vec3 n = normal(t);
    for (int a = 0; a < 3; ++a) out.put_le(static_cast<float>(n[a]));
    for (int c : t)
      for (int a = 0; a < 3; ++a) out.put_le(static_cast<float>(m.v[c][a]));
    out.put_le(std::uint16_t{0});
  }
}

}  // namespace

std::string mesh_format_of(const fs::path& path) {
  std::string ext = path.extension().string();
  std::string l = lower(ext);
  if (l == ".obj" || l == ".ply" || l == ".off" || l == ".stl") return l.substr(1);
  if (ext.empty()) throw IoError(path, std::string("no file extension ") + kExpected);
  throw IoError(path, "unknown mesh format '" + ext + "' " + kExpected);
}

namespace {

Mesh load_data(const fs::path& path, const std::string& fmt, std::string data, LoadReport& rep,
               Progress& progress) {
  if (fmt == "obj" || fmt == "off") {
    const auto u = [&](std::size_t i) { return static_cast<unsigned char>(data[i]); };
    if (data.size() >= 2 && ((u(0) == 0xFE && u(1) == 0xFF) || (u(0) == 0xFF && u(1) == 0xFE)))
      throw IoError(path, "file is UTF-16 text (only ASCII / UTF-8 is supported)");
    // A UTF-8 byte order mark would otherwise hide the first line.
    if (data.size() >= 3 && u(0) == 0xEF && u(1) == 0xBB && u(2) == 0xBF) data.erase(0, 3);
  }
  Soup s;
  std::optional<TinyObjCheck> obj_check;
  ObjScan obj_scan;
  if (fmt == "obj") {
    obj_check.emplace(data);
    s = read_obj(path, data, rep, progress, obj_scan);
  } else if (fmt == "ply")
    s = read_ply(path, data, rep, progress);
  else if (fmt == "off")
    s = read_off(path, data, rep, progress);
  else
    s = read_stl(path, data, rep, progress);
  if (s.vertices.empty()) throw IoError(path, "file contains no vertices");
  if (s.vertices.size() + 3 * s.triangles.size() > static_cast<std::size_t>(INT_MAX))
    throw IoError(path, "mesh too large (more than " + std::to_string(INT_MAX) + " vertices)");
  progress.report(0.8);
  Mesh m = build_mesh(s, rep, progress);
  if (obj_check) obj_check->verify(path, s.vertices.size(), obj_scan.corners);
  progress.report(1.0);
  return m;
}

}  // namespace

Mesh load_mesh(const fs::path& path, LoadReport* report, const LoadOptions& options) {
  const std::string fmt = mesh_format_of(path);
  LoadReport local;
  LoadReport& rep = report ? *report : local;
  rep = LoadReport{};
  Progress progress(options, path);
  progress.report(0);
  return load_data(path, fmt, read_whole_file(path), rep, progress);
}

Mesh load_mesh_from_memory(std::string_view bytes, std::string_view format, const fs::path& name_for_errors,
                           LoadReport* report, const LoadOptions& options) {
  const std::string fmt(format);
  if (fmt != "obj" && fmt != "ply" && fmt != "off" && fmt != "stl")
    throw IoError(name_for_errors, "unknown mesh format '" + fmt + "' " + kExpected);
  LoadReport local;
  LoadReport& rep = report ? *report : local;
  rep = LoadReport{};
  Progress progress(options, name_for_errors);
  progress.report(0);
  if (bytes.empty()) throw IoError(name_for_errors, "file is empty");
  return load_data(name_for_errors, fmt, std::string(bytes), rep, progress);
}

void save_mesh(const Mesh& mesh, const fs::path& path, const SaveOptions& options) {
  const std::string fmt = mesh_format_of(path);
  Indexed m = indexed(mesh, path);  // validates before anything touches the disk
  AtomicFile out(path, options.overwrite);
  if (fmt == "obj")
    write_obj(out, m);
  else if (fmt == "ply")
    write_ply(out, m, options.ply == PlyEncoding::Ascii);
  else if (fmt == "off")
    write_off(out, m);
  else
    write_stl(out, m, options.stl_ascii, path);
  out.commit();
}

}  // namespace bmd
