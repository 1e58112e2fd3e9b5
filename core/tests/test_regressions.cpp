// Every file in data/regressions/ is an input a reader must survive: fuzz
// findings (core/fuzz) and hand-made probes of the readers' limits (see the
// README there). Each must load or fail with an IoError naming the file.
#include "core/errors.h"
#include "core/io/io.h"
#include "core/mesh.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

using namespace bmd;
namespace fs = std::filesystem;

TEST(Regressions, EveryFileLoadsOrFailsCleanly) {
  const fs::path dir = test::data_path("regressions");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() != ".md") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty()) << "no regression files in " << dir;
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    const auto t0 = std::chrono::steady_clock::now();
    try {
      LoadReport rep;
      Mesh m = load_mesh(f, &rep);
      for (auto v : m.vertices()) {
        const Vec3& p = m.point(v);
        ASSERT_TRUE(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]));
      }
      (void)summarize(m);
    } catch (const IoError& e) {
      EXPECT_EQ(e.path(), f);
      EXPECT_FALSE(e.reason().empty());
      EXPECT_EQ(std::string(e.what()), f.string() + ": " + e.reason());
    }
    // The fuzzers' limit is 1 s per input; leave room for a sanitizer build.
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  }
}
