// The --dump-state file: a small JSON object rewritten atomically (temp file +
// rename) whenever it changes, so a test can poll it without seeing half a file.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include <glm/glm.hpp>

namespace bmd::viewer {

// Builds one flat-ish JSON object; keys are written in call order.
class JsonWriter {
 public:
  JsonWriter& key(std::string_view k);
  JsonWriter& value(double v);
  JsonWriter& value(long long v);
  JsonWriter& value(int v) { return value(static_cast<long long>(v)); }
  JsonWriter& value(bool v);
  JsonWriter& value(std::string_view v);
  JsonWriter& value(const char* v) { return value(std::string_view(v)); }
  JsonWriter& value(const glm::dvec3& v);
  JsonWriter& value(const std::optional<glm::dvec3>& v);
  JsonWriter& null();
  JsonWriter& begin_object();
  JsonWriter& end_object();
  std::string str() const { return out_ + "}\n"; }

 private:
  void sep();
  std::string out_ = "{";
  bool first_ = true;
};

std::string json_escape(std::string_view s);

// Writes `text` to path via a temporary beside it and rename(); false + message on failure.
bool write_file_atomically(const std::filesystem::path& path, const std::string& text, std::string& error);

}  // namespace bmd::viewer
