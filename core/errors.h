// Typed errors of bmd_core. Core throws; the CLI and the viewer catch where the
// action happens and show what() to the user.
#pragma once

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace bmd {

// `s` made safe to print on a terminal: control bytes (C0, DEL, the C1 range
// as UTF-8) and bytes that are not valid UTF-8 become "\xHH"; valid UTF-8 text
// (a path with accents) stays as it is. Idempotent: a backslash is not
// escaped, so a message built from an escaped one is not escaped twice.
// Messages quote bytes of untrusted files: "\033]0;...\007" would retitle the
// terminal, NUL would cut the line short.
inline std::string printable(std::string_view s) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(s.size());
  const auto u = [&](std::size_t i) { return static_cast<unsigned char>(s[i]); };
  auto escape = [&](unsigned char c) {
    out += "\\x";
    out += kHex[c >> 4];
    out += kHex[c & 15];
  };
  std::size_t i = 0;
  while (i < s.size()) {
    const unsigned char c = u(i);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
      ++i;
      continue;
    }
    // Length and smallest code point of a UTF-8 sequence led by c.
    std::size_t n = c >= 0xc2 && c <= 0xdf ? 2 : c >= 0xe0 && c <= 0xef ? 3 : c >= 0xf0 && c <= 0xf4 ? 4 : 0;
    bool ok = n != 0 && i + n <= s.size();
    char32_t cp = 0;
    if (ok) {
      cp = c & (n == 2 ? 0x1f : n == 3 ? 0x0f : 0x07);
      for (std::size_t k = 1; k < n && ok; ++k) {
        ok = (u(i + k) & 0xc0) == 0x80;
        cp = (cp << 6) | (u(i + k) & 0x3f);
      }
      const char32_t min = n == 2 ? 0x80 : n == 3 ? 0x800 : 0x10000;
      // Overlong forms, surrogates, beyond U+10FFFF, and the C1 controls.
      ok = ok && cp >= min && !(cp >= 0xd800 && cp <= 0xdfff) && cp <= 0x10ffff && !(cp <= 0x9f);
    }
    if (!ok) {
      escape(c);
      ++i;
      continue;
    }
    out.append(s.substr(i, n));
    i += n;
  }
  return out;
}

class Error : public std::runtime_error {
 public:
  // Every message is made printable here, once, so no reader or caller can
  // let a file's raw bytes reach a terminal.
  explicit Error(const std::string& what) : std::runtime_error(printable(what)) {}
  explicit Error(const char* what) : Error(std::string(what)) {}
};

// A file could not be read or written. what() = "<path>: <reason>", made
// printable (see printable()); reason() is the printable reason.
class IoError : public Error {
 public:
  IoError(const std::filesystem::path& path, const std::string& reason)
      : Error(path.string() + ": " + reason), path_(path), reason_(printable(reason)) {}
  const std::filesystem::path& path() const { return path_; }
  const std::string& reason() const { return reason_; }

 private:
  std::filesystem::path path_;
  std::string reason_;
};

// The mesh (or a request on it) cannot be processed as it stands.
class InvalidMesh : public Error {
 public:
  using Error::Error;
};

// The caller's progress callback returned false: the operation stopped and
// changed nothing (a load returns no mesh, a step moves no vertex).
class Cancelled : public Error {
 public:
  Cancelled() : Error("cancelled") {}
};

// A parameter is out of its documented range.
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

}  // namespace bmd
