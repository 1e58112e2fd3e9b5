#include "state_dump.h"

#include "core/atomic_file.h"
#include "core/errors.h"

namespace bmd::viewer {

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
