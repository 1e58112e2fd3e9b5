#include "state_dump.h"

#include "core/atomic_file.h"
#include "core/errors.h"

#include <cmath>
#include <cstdio>

namespace bmd::viewer {

std::string json_escape(std::string_view s) {
  std::string r;
  r.reserve(s.size() + 2);
  for (char c : s) {
    switch (c) {
      case '"': r += "\\\""; break;
      case '\\': r += "\\\\"; break;
      case '\n': r += "\\n"; break;
      case '\t': r += "\\t"; break;
      case '\r': r += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          r += buf;
        } else {
          r += c;
        }
    }
  }
  return r;
}

void JsonWriter::sep() {
  if (!first_) out_ += ", ";
  first_ = false;
}

JsonWriter& JsonWriter::key(std::string_view k) {
  sep();
  out_ += '"';
  out_ += json_escape(k);
  out_ += "\": ";
  first_ = true;  // the value that follows needs no separator
  return *this;
}

static std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);  // round-trips doubles exactly
  return buf;
}

JsonWriter& JsonWriter::value(double v) {
  sep();
  out_ += num(v);
  return *this;
}
JsonWriter& JsonWriter::value(long long v) {
  sep();
  out_ += std::to_string(v);
  return *this;
}
JsonWriter& JsonWriter::value(bool v) {
  sep();
  out_ += v ? "true" : "false";
  return *this;
}
JsonWriter& JsonWriter::value(std::string_view v) {
  sep();
  out_ += '"';
  out_ += json_escape(v);
  out_ += '"';
  return *this;
}
JsonWriter& JsonWriter::value(const glm::dvec3& v) {
  sep();
  out_ += '[';
  out_ += num(v.x);
  out_ += ", ";
  out_ += num(v.y);
  out_ += ", ";
  out_ += num(v.z);
  out_ += ']';
  return *this;
}
JsonWriter& JsonWriter::value(const std::optional<glm::dvec3>& v) {
  if (v) return value(*v);
  return null();
}
JsonWriter& JsonWriter::null() {
  sep();
  out_ += "null";
  return *this;
}
JsonWriter& JsonWriter::begin_object() {
  sep();
  out_ += "{";
  first_ = true;
  return *this;
}
JsonWriter& JsonWriter::end_object() {
  out_ += "}";
  first_ = false;
  return *this;
}

bool write_file_atomically(const std::filesystem::path& path, const std::string& text, std::string& error) {
  try {
    bmd::write_file_atomically(path, text, /*overwrite=*/true);
  } catch (const bmd::IoError& e) {
    error = e.what();
    return false;
  }
  return true;
}

}  // namespace bmd::viewer
