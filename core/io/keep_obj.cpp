// What an OBJ carries beyond positions and faces of position indices: named
// in FileAttributes::carried, colours parsed for display, and the text kept
// (minus the coordinates) so write_obj_verbatim can put it back as it was.
// Runs after scan_obj has validated the file, so it need not check numbers.
#include "core/io/text_scan.h"
#include "core/io/verbatim.h"

#include <algorithm>
#include <memory>

namespace bmd::io {

namespace {

// Calls f(logical line, its line end, where it starts in `data`, whether it
// was joined) for every line, blank and comment lines included; continued
// lines (a trailing backslash, not on a comment) are joined with one space,
// as the reader joins them: such a line is a copy, the others point into
// `data`.
template <class F>
void each_line(const std::string& data, F&& f) {
  const char* p = data.data();
  const char* end = p + data.size();
  std::string joined;
  auto physical = [&](std::string_view& line, std::string_view& eol) {
    const char* b = p;
    while (p < end && *p != '\n' && *p != '\r') ++p;
    line = std::string_view(b, static_cast<std::size_t>(p - b));
    const char* e = p;
    if (p < end) {
      if (*p == '\r' && p + 1 < end && p[1] == '\n') ++p;
      ++p;
    }
    eol = std::string_view(e, static_cast<std::size_t>(p - e));
  };
  auto continues = [](std::string_view s) {
    std::size_t i = s.find_last_not_of(" \t");
    return i != std::string_view::npos && s[i] == '\\' && s[s.find_first_not_of(" \t")] != '#';
  };
  while (p < end) {
    std::string_view s, eol;
    const char* begin = p;
    physical(s, eol);
    const bool joined_line = continues(s);
    if (joined_line) {
      joined.clear();
      while (continues(s) && p < end) {
        joined.append(s.substr(0, s.find_last_not_of(" \t")));
        joined += ' ';
        physical(s, eol);
      }
      joined.append(s);
      s = joined;
    }
    f(s, eol, static_cast<std::size_t>(begin - data.data()), joined_line);
  }
}

std::string_view keyword(std::string_view s) {
  std::size_t b = 0;
  while (b < s.size() && is_space_or_tab(s[b])) ++b;
  std::size_t e = b;
  while (e < s.size() && !is_space_or_tab(s[e])) ++e;
  return s.substr(b, e - b);
}

// What `kw` adds to the file, for FileAttributes::carried; empty for v
// and f (whose extras are judged apart) and comments.
std::string content_of(std::string_view kw) {
  if (kw == "vt") return "texture coordinates";
  if (kw == "vn") return "vertex normals";
  if (kw == "g") return "groups";
  if (kw == "o") return "object names";
  if (kw == "s") return "smoothing groups";
  if (kw == "mtllib" || kw == "usemtl") return "materials";
  if (kw == "l") return "line elements";
  if (kw == "p") return "point elements";
  return "OBJ '" + std::string(kw) + "' statements";
}

// Where the three numbers after a `v` or `vn` keyword start and end in the
// line (what follows is kept), and its number of words (the keyword included).
std::size_t after_coordinates(std::string_view s, int& words, std::size_t* first = nullptr) {
  std::size_t i = s.find('v') + 1, at = s.size();
  while (i < s.size() && !is_space_or_tab(s[i])) ++i;  // the rest of the keyword
  words = 1;
  while (i < s.size()) {
    while (i < s.size() && is_space_or_tab(s[i])) ++i;
    const std::size_t b = i;
    while (i < s.size() && !is_space_or_tab(s[i])) ++i;
    if (i == b) break;
    if (++words == 2 && first) *first = b;
    if (words == 4) at = i;
  }
  return words >= 4 ? at : s.size();
}

void add_carried(FileAttributes& a, const std::string& what) {
  if (std::find(a.carried.begin(), a.carried.end(), what) == a.carried.end()) a.carried.push_back(what);
}

}  // namespace

void keep_obj(std::string data, FileAttributes& a) {
  // First pass: what is there. Only a file with more than the plain
  // statements keeps its text.
  bool plain = true;
  std::size_t with_colour = 0, vertices = 0, normals = 0;
  each_line(data, [&](std::string_view s, std::string_view, std::size_t, bool) {
    std::string_view kw = keyword(s);
    if (kw.empty()) return;
    if (kw[0] == '#') {
      std::string_view c = s.substr(s.find('#') + 1);
      if (!c.empty() && c[0] == ' ') c.remove_prefix(1);
      a.comments.emplace_back(c);
      return;
    }
    if (kw == "v") {
      ++vertices;
      int n = 0;
      after_coordinates(s, n);
      if (n == 7) ++with_colour;
      if (n != 4) plain = false;  // w, or colours
      return;
    }
    if (kw == "f") {
      if (s.find('/') != std::string_view::npos) plain = false;  // texture or normal indices
      return;
    }
    normals += kw == "vn";
    plain = false;
    add_carried(a, content_of(kw));
  });
  if (with_colour) add_carried(a, "vertex colours");
  if (plain) return;

  // Second pass: where the coordinates and normals stand. The file's own
  // bytes are kept (moved, not copied) and only those spans are written anew.
  auto v = std::make_shared<Verbatim>();
  ObjVerbatim& o = v->obj;
  o.v_spans.reserve(2 * vertices);
  o.vn_spans.reserve(2 * normals);
  if (with_colour == vertices) a.colors.reserve(3 * vertices);
  each_line(data, [&](std::string_view s, std::string_view eol, std::size_t begin, bool joined) {
    std::string_view kw = keyword(s);
    if (kw != "v" && kw != "vn") return;
    int n = 0;
    std::size_t first = s.size();
    const std::size_t at = after_coordinates(s, n, &first);
    if (kw == "v" && with_colour == vertices) {
      float rgb[3] = {0, 0, 0};
      int k = 0;
      for_each_word(s.substr(at), [&](std::string_view w) {
        if (k < 3) parse_float(w, rgb[k++]);
      });
      a.colors.insert(a.colors.end(), rgb, rgb + 3);
    }
    auto& spans = kw == "v" ? o.v_spans : o.vn_spans;
    if (!joined) {
      spans.push_back(begin + first);
      spans.push_back(begin + at);
      return;
    }
    // A continued line: all of it is written anew, on one line, with what
    // followed its numbers.
    const std::size_t end = static_cast<std::size_t>(eol.data() - data.data());
    o.rewritten.emplace_back(begin, std::string(s.substr(at)));
    spans.push_back(begin);
    spans.push_back(end);
  });
  o.normals = normals;
  o.text = std::move(data);
  // Colours written as 0..255 (some exporters do) are shown as 0..1.
  if (std::any_of(a.colors.begin(), a.colors.end(), [](float c) { return c > 1; }))
    for (float& c : a.colors) c /= 255;
  a.verbatim = std::move(v);
}

}  // namespace bmd::io
