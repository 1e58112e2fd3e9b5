// Internal to core/io: number parsing and the whitespace tokenizer the text
// readers share, plus the small string helpers of their error messages.
#pragma once

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <system_error>

namespace bmd::io {

inline std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

inline bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

inline std::string errno_text(int e) { return std::generic_category().message(e); }

// Byte order marks at the start of a file: UTF-8 (its length, or 0) and UTF-16.
inline std::size_t utf8_bom_size(std::string_view d) {
  return d.size() >= 3 && d[0] == '\xEF' && d[1] == '\xBB' && d[2] == '\xBF' ? 3 : 0;
}
inline bool utf16_bom(std::string_view d) {
  return d.size() >= 2 && ((d[0] == '\xFE' && d[1] == '\xFF') || (d[0] == '\xFF' && d[1] == '\xFE'));
}

inline std::string line_prefix(std::size_t line) { return "line " + std::to_string(line) + ": "; }

// How a non-finite value is shown in a message.
inline std::string value_name(double v) {
  if (std::isnan(v)) return "nan";
  return v > 0 ? "inf" : "-inf";
}

// ---------------------------------------------------------------------------
// Numbers. std::from_chars is correctly rounded, which is what makes written
// doubles come back bit-exact; it also recognises nan/inf so they can be
// reported instead of being mistaken for garbage.

// from_chars takes no leading '+', which files do write: drop one, and
// refuse "+-" (false) and an empty token.
inline bool drop_plus_sign(std::string_view& tok) {
  if (!tok.empty() && tok[0] == '+') {
    tok.remove_prefix(1);
    if (!tok.empty() && tok[0] == '-') return false;
  }
  return !tok.empty();
}

template <class F>
bool parse_float(std::string_view tok, F& out) {
  if (!drop_plus_sign(tok)) return false;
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

inline bool parse_int(std::string_view tok, std::int64_t& out) {
  if (!drop_plus_sign(tok)) return false;
  const char* end = tok.data() + tok.size();
  auto [p, ec] = std::from_chars(tok.data(), end, out);
  return ec == std::errc() && p == end;
}

inline bool parse_count(std::string_view tok, std::uint64_t& out) {
  if (tok.empty() || tok[0] == '-') return false;
  const char* end = tok.data() + tok.size();
  auto [p, ec] = std::from_chars(tok.data(), end, out);
  return ec == std::errc() && p == end;
}

// ---------------------------------------------------------------------------
// Words of one line, split at spaces and tabs only (OBJ lines, the PLY header):
// the split tinyobjloader makes.

inline bool is_space_or_tab(char c) { return c == ' ' || c == '\t'; }

template <class F>
void for_each_word(std::string_view s, F&& f) {
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_space_or_tab(s[i])) ++i;
    std::size_t b = i;
    while (i < s.size() && !is_space_or_tab(s[i])) ++i;
    if (i > b) f(s.substr(b, i - b));
  }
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

}  // namespace bmd::io
