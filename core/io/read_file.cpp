// Reading a whole file into memory, with the messages a user needs when it
// is missing, a directory, not a regular file, unreadable or empty.
#include "core/io/readers.h"
#include "core/io/text_scan.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>

namespace bmd::io {

namespace {

const char* kind_of(mode_t m) {
  if (S_ISDIR(m)) return "is a directory";
  if (S_ISFIFO(m)) return "is not a regular file (a FIFO)";
  if (S_ISSOCK(m)) return "is not a regular file (a socket)";
  if (S_ISCHR(m)) return "is not a regular file (a character device)";
  if (S_ISBLK(m)) return "is not a regular file (a block device)";
  return "is not a regular file";
}

// Closes the descriptor on every path out.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string read_whole_file(const std::filesystem::path& path) {
  // O_NONBLOCK: opening a FIFO without a writer returns at once instead of
  // waiting forever; fstat on what was opened (not a stat of the name
  // before) then decides, so nothing can be swapped in between.
  Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY)};
  if (f.fd < 0) {
    int e = errno;
    if (e == ENOENT || e == ENOTDIR) throw IoError(path, "no such file");
    if (e == EISDIR) throw IoError(path, "is a directory");
    // A socket cannot be opened at all (ENXIO): say what it is.
    struct stat sb;
    if (::stat(path.c_str(), &sb) == 0 && !S_ISREG(sb.st_mode)) throw IoError(path, kind_of(sb.st_mode));
    throw IoError(path, "cannot open: " + errno_text(e));
  }
  struct stat sb;
  if (::fstat(f.fd, &sb) != 0) throw IoError(path, "cannot open: " + errno_text(errno));
  if (!S_ISREG(sb.st_mode)) throw IoError(path, kind_of(sb.st_mode));
  // Back to blocking reads (no effect on regular files, but say what we mean).
  int fl = ::fcntl(f.fd, F_GETFL);
  if (fl >= 0) ::fcntl(f.fd, F_SETFL, fl & ~O_NONBLOCK);
  // Straight into the string, sized once; the loop still copes with a file
  // that grows or shrinks while it is read.
  std::string data(static_cast<std::size_t>(sb.st_size > 0 ? sb.st_size : 0), '\0');
  std::size_t got = 0;
  char more[1 << 16];  // past the size fstat gave: a file growing meanwhile
  for (;;) {
    const bool inside = got < data.size();
    ssize_t n = inside ? ::read(f.fd, data.data() + got, data.size() - got) : ::read(f.fd, more, sizeof more);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw IoError(path, "read failed: " + errno_text(errno));
    }
    if (n == 0) break;
    if (!inside) data.append(more, static_cast<std::size_t>(n));
    got += static_cast<std::size_t>(n);
  }
  data.resize(got);
  if (data.empty()) throw IoError(path, "file is empty");
  return data;
}

}  // namespace bmd::io
