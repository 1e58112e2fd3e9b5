#include "screenshot.h"

#include <stb_image_write.h>  // the implementation is inside Debian's libstb.so

#include <cstdio>

namespace bmd::viewer {

bool write_png(const std::filesystem::path& path, int w, int h, std::vector<std::uint8_t>& rgba, bool keep_alpha,
               std::string& error) {
  if (!keep_alpha)
    for (std::size_t i = 3; i < rgba.size(); i += 4) rgba[i] = 255;
  // Write beside the target and rename, so a reader never sees half a PNG.
  std::filesystem::path tmp = path;
  tmp += ".part";
  if (!stbi_write_png(tmp.c_str(), w, h, 4, rgba.data(), w * 4)) {
    error = path.string() + ": cannot write PNG";
    return false;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    error = path.string() + ": " + ec.message();
    std::filesystem::remove(tmp, ec);
    return false;
  }
  return true;
}

std::filesystem::path numbered_screenshot_path(const std::filesystem::path& dir) {
  for (int i = 1; i < 100000; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "bmd-screenshot-%04d.png", i);
    std::filesystem::path p = dir / name;
    std::error_code ec;
    if (!std::filesystem::exists(p, ec)) return p;
  }
  return dir / "bmd-screenshot-overflow.png";
}

}  // namespace bmd::viewer
