// core/io/read_file.cpp: only regular files are read (a FIFO, a device or a
// socket is refused at once, never waited on); symbolic links are followed.
#include "core/errors.h"
#include "core/io/io.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <string>

namespace fs = std::filesystem;
using namespace bmd;

namespace {

std::string reason_of_load(const fs::path& p) {
  try {
    load_mesh(p);
  } catch (const IoError& e) {
    EXPECT_EQ(e.path(), p);
    return e.reason();
  }
  return "<no error>";
}

}  // namespace

TEST(ReadFile, OnlyRegularFilesAreRead) {
  auto dir = test::scratch_dir("read-file-kinds");
  fs::create_directory(dir / "d.obj");
  EXPECT_EQ(reason_of_load(dir / "d.obj"), "is a directory");
  EXPECT_EQ(reason_of_load(dir / "missing.obj"), "no such file");
  EXPECT_EQ(reason_of_load(dir / "missing" / "m.obj"), "no such file");
  ASSERT_EQ(::mkfifo((dir / "f.obj").c_str(), 0600), 0) << std::strerror(errno);
  EXPECT_EQ(reason_of_load(dir / "f.obj"), "is not a regular file (a FIFO)");
  fs::create_symlink("/dev/null", dir / "null.ply");
  EXPECT_EQ(reason_of_load(dir / "null.ply"), "is not a regular file (a character device)");
  // A socket bound at a mesh's name.
  int s = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(s, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  const std::string sp = (dir / "s.off").string();
  if (sp.size() < sizeof addr.sun_path) {
    std::memcpy(addr.sun_path, sp.c_str(), sp.size() + 1);
    ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0) << std::strerror(errno);
    EXPECT_EQ(reason_of_load(dir / "s.off"), "is not a regular file (a socket)");
  }
  ::close(s);
  // A symbolic link to a mesh is read as the mesh.
  test::write_text(dir / "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  fs::create_symlink("t.obj", dir / "link.obj");
  EXPECT_EQ(load_mesh(dir / "link.obj").n_faces(), 1u);
}
