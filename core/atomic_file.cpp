// AtomicFile: POSIX temporary file + fsync + rename (no-replace unless asked).
#include "atomic_file.h"

#include "errors.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <system_error>

namespace bmd {

namespace fs = std::filesystem;

namespace {

constexpr const char* kExists = "file exists";

// Two saves in one process must not pick the same temporary name.
std::atomic<unsigned> g_tmp_counter{0};

std::string errno_text(int e) { return std::generic_category().message(e); }

}  // namespace

AtomicFile::AtomicFile(const fs::path& target, bool overwrite) : target_(target), overwrite_(overwrite) {
  std::error_code ec;
  auto st = fs::status(target, ec);
  if (!ec && fs::exists(st)) {
    if (fs::is_directory(st)) throw IoError(target, "is a directory");
    if (!overwrite) throw IoError(target, kExists);
  }
  // Same directory as the target: rename() is atomic only within a file system.
  fs::path dir = target.parent_path();
  // Appended piecewise: GCC 12 warns (-Wrestrict, wrongly) on "." + string.
  std::string name(".");
  name += target.filename().string();
  name += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(g_tmp_counter++);
  tmp_ = (dir.empty() ? fs::path(".") : dir) / name;
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd_ < 0) throw IoError(target, "cannot create file in directory: " + errno_text(errno));
  buf_.reserve(kBufferSize);
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_) ::unlink(tmp_.c_str());
}

void AtomicFile::fail(const char* what) { throw IoError(target_, what + errno_text(errno)); }

void AtomicFile::flush() {
  const char* p = buf_.data();
  std::size_t n = buf_.size();
  while (n) {
    ssize_t w = ::write(fd_, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      fail("write failed: ");
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  buf_.clear();
}

void AtomicFile::commit() {
  flush();
  // Data on disk before the name points at it, or a crash could leave an
  // empty file where the old one was.
  if (::fsync(fd_) != 0) fail("write failed: ");
  int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("write failed: ");
  if (overwrite_) {
    std::error_code ec;
    fs::rename(tmp_, target_, ec);
    if (ec) throw IoError(target_, "cannot replace file: " + ec.message());
  } else {
    // No-replace rename closes the race with a file created meanwhile.
    if (::renameat2(AT_FDCWD, tmp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_NOREPLACE) != 0) {
      int e = errno;
      if (e == EEXIST) throw IoError(target_, kExists);
      if (e != EINVAL && e != ENOSYS) throw IoError(target_, "cannot create file: " + errno_text(e));
      // File systems without RENAME_NOREPLACE: check, then rename.
      std::error_code ec;
      if (fs::exists(target_, ec)) throw IoError(target_, kExists);
      fs::rename(tmp_, target_, ec);
      if (ec) throw IoError(target_, "cannot create file: " + ec.message());
    }
  }
  committed_ = true;
  // Make the rename itself durable; failure here loses nothing already written.
  fs::path dir = target_.parent_path();
  int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void write_file_atomically(const fs::path& target, std::string_view bytes, bool overwrite) {
  AtomicFile f(target, overwrite);
  f.write(bytes);
  f.commit();
}

}  // namespace bmd
