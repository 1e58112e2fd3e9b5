// PNG output for screenshots.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace bmd::viewer {

// Writes top-down RGBA rows; keeps alpha only when `keep_alpha` (else opaque).
bool write_png(const std::filesystem::path& path, int w, int h, std::vector<std::uint8_t>& rgba, bool keep_alpha,
               std::string& error);

// dir/bmd-screenshot-0001.png, the first number whose file does not exist yet,
// so nothing is ever overwritten.
std::filesystem::path numbered_screenshot_path(const std::filesystem::path& dir);

}  // namespace bmd::viewer
