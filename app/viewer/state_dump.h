// The --dump-state file: a small JSON object (nlohmann/json, written by
// Viewer::write_dump) rewritten atomically (temp file + rename) whenever it
// changes, so a test can poll it without seeing half a file.
#pragma once

#include <filesystem>
#include <string>

namespace bmd::viewer {

// Writes `text` to path via a temporary beside it and rename(); false + message on failure.
bool write_file_atomically(const std::filesystem::path& path, const std::string& text, std::string& error);

}  // namespace bmd::viewer
