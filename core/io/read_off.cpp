// OFF reader: [ST][C][N]OFF header, counts (also glued to the keyword, as in
// "OFF8 6 12"), vertices, then faces of any arity (fanned into triangles).
// Per-vertex normals, colours and texture coordinates and face colours are
// kept as text for writing back (OffVerbatim); lines after the declared faces
// are ignored with a note.
#include "core/io/readers.h"
#include "core/io/text_scan.h"
#include "core/io/verbatim.h"

#include <algorithm>
#include <cctype>
#include <memory>
#include <cmath>
#include <vector>

namespace bmd::io {

namespace fs = std::filesystem;

Soup read_off(const fs::path& path, const std::string& data, LoadReport& rep, Progress& progress) {
  Text t{data.data(), data.data() + data.size(), true};
  std::size_t ln = 1;
  std::string_view head = t.next(&ln);
  // [ST][C][N][4][n]OFF; the optional parts add per-vertex values we skip.
  std::string h(head);
  // A first count written against the keyword ("OFF8 6 12"), which other
  // readers accept.
  std::string glued;
  if (auto k = h.find("OFF"); k != std::string::npos && k + 3 < h.size() &&
                              std::isdigit(static_cast<unsigned char>(h[k + 3]))) {
    glued = h.substr(k + 3);
    h.resize(k + 3);
  }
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
    std::string_view c = i == 0 && !glued.empty() ? std::string_view(glued) : t.next(&ln);
    if (c.empty()) throw IoError(path, line_prefix(ln) + "unexpected end of file in the header");
    if (!parse_count(c, counts[i]))
      throw IoError(path, line_prefix(ln) + "bad " + names[i] + " count '" + std::string(c) + "'");
  }
  if (t.more_on_line()) t.next();  // the edge count, unused
  t.skip_line();
  auto kept = std::make_shared<Verbatim>();
  OffVerbatim& keep = kept->off;
  keep.head.assign(data.data(), t.p);
  keep.normals = prefix.find('N') != std::string::npos;
  bool plain = prefix.empty();
  const bool colours = prefix.find('C') != std::string::npos;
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
    // Normals, colours, texture coordinates: kept as they stand.
    const char* b = t.p;
    t.skip_comment();
    std::string_view rest(b, static_cast<std::size_t>(t.p - b));
    if (rest.find_first_not_of(" \t\f\v") != std::string_view::npos) plain = false;
    keep.extras.append(rest);
    keep.extra_end.push_back(static_cast<std::uint32_t>(keep.extras.size()));
    if (colours) {
      // The colour follows the normal, if any: 3 or 4 values, 0..255 or 0..1.
      float c[7] = {0, 0, 0, 0, 0, 0, 0};
      int n = 0;
      for_each_word(rest, [&](std::string_view w) {
        if (n < 7) parse_float(w, c[n]);
        ++n;
      });
      const int at = keep.normals ? 3 : 0;
      for (int k = 0; k < 3; ++k) s.attrs.colors.push_back(c[at + k]);
    }
    if (t.p < t.end) t.newline();
    progress.parsed(data.size() - t.remaining(), data.size());
  }
  s.triangles.reserve(nf);
  keep.tail_at = static_cast<std::size_t>(t.p - data.data());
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
    if (t.more_on_line()) {
      plain = false;  // a face colour
      if (std::find(s.attrs.carried.begin(), s.attrs.carried.end(), "face colours") == s.attrs.carried.end())
        s.attrs.carried.push_back("face colours");
    }
    t.skip_line();
    progress.parsed(data.size() - t.remaining(), data.size());
  }
  // Data past the declared counts: kept out, but not silently.
  std::size_t extra = 0, first = 0, last = 0, at = 0;
  for (std::string_view x = t.next(&at); !x.empty(); x = t.next(&at))
    if (at != last) {
      if (!extra++) first = at;
      last = at;
    }
  if (extra)
    rep.notes.push_back(std::to_string(extra) + (extra == 1 ? " line" : " lines") + " after the " +
                        std::to_string(nf) + (nf == 1 ? " face" : " faces") + " the header declares ignored (from line " +
                        std::to_string(first) + ")");
  rep.format = "off";
  s.attrs.format = "off";
  if (prefix.rfind("ST", 0) == 0) s.attrs.carried.insert(s.attrs.carried.begin(), "texture coordinates");
  if (keep.normals) s.attrs.carried.insert(s.attrs.carried.begin(), "vertex normals");
  if (colours) {
    s.attrs.carried.insert(s.attrs.carried.begin(), "vertex colours");
    if (std::any_of(s.attrs.colors.begin(), s.attrs.colors.end(), [](float x) { return x > 1; }))
      for (float& x : s.attrs.colors) x /= 255;
  }
  if (!plain) {
    keep.tail.assign(data, keep.tail_at);
    s.attrs.verbatim = std::move(kept);
  }
  rep.file_vertices = nv;
  rep.file_faces = nf;
  return s;
}

}  // namespace bmd::io
