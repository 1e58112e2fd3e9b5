// Reading a whole file into memory, with the messages a user needs when it
// is missing, a directory, unreadable or empty.
#include "core/io/readers.h"
#include "core/io/text_scan.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <system_error>

namespace bmd::io {

namespace fs = std::filesystem;

std::string read_whole_file(const fs::path& path) {
  std::error_code ec;
  auto st = fs::status(path, ec);
  if (ec || !fs::exists(st)) {
    if (ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory)
      throw IoError(path, "cannot open: " + ec.message());
    throw IoError(path, "no such file");
  }
  if (fs::is_directory(st)) throw IoError(path, "is a directory");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw IoError(path, "cannot open: " + errno_text(errno));
  std::string data;
  struct stat sb;
  // One allocation for regular files; the loop below still copes with a file
  // that changes size while it is read.
  if (::fstat(::fileno(f), &sb) == 0 && S_ISREG(sb.st_mode) && sb.st_size > 0)
    data.reserve(static_cast<std::size_t>(sb.st_size) + 1);
  char buf[1 << 16];
  for (;;) {
    std::size_t n = std::fread(buf, 1, sizeof buf, f);
    data.append(buf, n);
    if (n < sizeof buf) break;
  }
  bool bad = std::ferror(f);
  int e = errno;
  std::fclose(f);
  if (bad) throw IoError(path, "read failed: " + errno_text(e));
  if (data.empty()) throw IoError(path, "file is empty");
  return data;
}

}  // namespace bmd::io
