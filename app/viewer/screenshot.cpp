#include "screenshot.h"

#include "core/atomic_file.h"
#include "core/errors.h"

#include <stb_image_write.h>  // the implementation is inside Debian's libstb.so

#include <cstdio>
#include <string>

namespace bmd::viewer {

bool write_png(const std::filesystem::path& path, int w, int h, std::vector<std::uint8_t>& rgba, bool keep_alpha,
               std::string& error) {
  if (!keep_alpha)
    for (std::size_t i = 3; i < rgba.size(); i += 4) rgba[i] = 255;
  // Encoded in memory, then written by core's atomic writer: a reader never
  // sees half a PNG, and a failed write leaves nothing behind.
  std::string png;
  auto append = [](void* ctx, void* data, int n) {
    static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), static_cast<std::size_t>(n));
  };
  if (!stbi_write_png_to_func(append, &png, w, h, 4, rgba.data(), w * 4)) {
    error = path.string() + ": cannot encode PNG";
    return false;
  }
  try {
    bmd::write_file_atomically(path, png, /*overwrite=*/true);
  } catch (const bmd::IoError& e) {
    error = e.what();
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
