// AtomicFile: all or nothing at the target, no temporaries left behind, and
// IoError messages that name the file and the reason (never a CLI flag).
#include "core/atomic_file.h"
#include "core/errors.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace bmd;

namespace {

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> r;
  for (auto& e : fs::directory_iterator(dir)) r.push_back(e.path().filename().string());
  std::sort(r.begin(), r.end());
  return r;
}

}  // namespace

TEST(AtomicFile, WritesTheWholeFileAndNothingElse) {
  auto dir = test::scratch_dir("atomic-whole");
  std::string big(3 << 20, 'x');  // beyond the 1 MiB buffer: several flushes
  big[12345] = '\n';
  write_file_atomically(dir / "a.bin", big);
  EXPECT_EQ(test::read_text(dir / "a.bin"), big);
  EXPECT_EQ(entries(dir), std::vector<std::string>{"a.bin"});
}

TEST(AtomicFile, RefusesAnExistingFileUnlessAsked) {
  auto dir = test::scratch_dir("atomic-exists");
  auto p = dir / "t.txt";
  test::write_text(p, "old");
  try {
    write_file_atomically(p, "new");
    ADD_FAILURE() << "no exception";
  } catch (const IoError& e) {
    EXPECT_EQ(e.path(), p);
    EXPECT_EQ(e.reason(), "file exists");
  }
  EXPECT_EQ(test::read_text(p), "old");
  write_file_atomically(p, "new", /*overwrite=*/true);
  EXPECT_EQ(test::read_text(p), "new");
  EXPECT_EQ(entries(dir), std::vector<std::string>{"t.txt"});
}

TEST(AtomicFile, AFileCreatedMeanwhileIsNotReplaced) {
  auto dir = test::scratch_dir("atomic-race");
  auto p = dir / "t.txt";
  AtomicFile f(p);
  f.write("mine");
  test::write_text(p, "theirs");  // appears between the check and the rename
  EXPECT_THROW(f.commit(), IoError);
  EXPECT_EQ(test::read_text(p), "theirs");
}

TEST(AtomicFile, WithoutCommitNothingAppears) {
  auto dir = test::scratch_dir("atomic-abandon");
  test::write_text(dir / "keep.txt", "old");
  {
    AtomicFile f(dir / "new.txt");
    f.write("partial");
  }
  {
    AtomicFile f(dir / "keep.txt", /*overwrite=*/true);
    f.write("partial");
  }
  EXPECT_EQ(entries(dir), std::vector<std::string>{"keep.txt"});
  EXPECT_EQ(test::read_text(dir / "keep.txt"), "old");
}

TEST(AtomicFile, DirectoriesAndMissingDirectoriesAreIoErrors) {
  auto dir = test::scratch_dir("atomic-dirs");
  fs::create_directory(dir / "sub");
  try {
    write_file_atomically(dir / "sub", "x", /*overwrite=*/true);
    ADD_FAILURE() << "no exception";
  } catch (const IoError& e) {
    EXPECT_EQ(e.reason(), "is a directory");
  }
  EXPECT_THROW(write_file_atomically(dir / "missing" / "x.txt", "x"), IoError);
  EXPECT_EQ(entries(dir), std::vector<std::string>{"sub"});
}
