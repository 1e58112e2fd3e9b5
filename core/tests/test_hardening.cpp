// Hardening: bad geometry through every core operation the CLI runs, saves
// that cannot succeed (read-only folder, full disk, over the input), files that
// vanish while being read, and OBJ material paths that must never be opened.
#include "core/filter/bilateral.h"
#include "core/curvature.h"
#include "core/errors.h"
#include "core/filter/estimate.h"
#include "core/io/io.h"
#include "core/eval/evaluate.h"
#include "core/noise.h"
#include "core/volume.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <future>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace bmd;
namespace fs = std::filesystem;

namespace {

bool finite(const Vec3& p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

void expect_finite_positions(const Mesh& m, const std::string& what) {
  std::size_t bad = 0;
  for (auto v : m.vertices())
    if (!finite(m.point(v))) ++bad;
  EXPECT_EQ(bad, 0u) << what << ": non-finite positions";
}

// Stage name -> what() of the bmd::Error it threw; stages that worked are absent.
using Failures = std::map<std::string, std::string>;

// Runs what `bmd info`, `estimate`, `denoise` (fixed and adaptive), `noise`,
// `metrics` and the save of each do, on the mesh in `file`, and checks every
// output of every stage that worked for NaN / Inf.
Failures run_everything(const fs::path& file, const fs::path& dir) {
  Failures f;
  auto stage = [&](const std::string& name, const std::function<void()>& fn) {
    SCOPED_TRACE(name);
    try {
      fn();
      return true;
    } catch (const Error& e) {
      f[name] = e.what();
      return false;
    }
  };
  Mesh clean;
  LoadReport rep;
  if (!stage("load", [&] { clean = load_mesh(file, &rep); })) return f;
  const std::size_t nv = clean.n_vertices();
  double edge = 0;
  stage("info", [&] {
    auto s = summarize(clean);
    auto v = signed_volume(clean);
    edge = s.mean_edge;
    EXPECT_TRUE(std::isfinite(s.mean_edge));
    EXPECT_TRUE(finite(s.bbox_min) && finite(s.bbox_max));
    EXPECT_TRUE(std::isfinite(v.volume));
    EXPECT_TRUE(std::isfinite(bbox_diagonal(clean)));
    for (const auto& n : area_weighted_vertex_normals(clean)) EXPECT_TRUE(finite(n));
  });
  stage("curvature", [&] {
    auto h = mean_curvature(clean);
    ASSERT_EQ(h.size(), nv);
    for (float x : h) ASSERT_TRUE(std::isfinite(x));
  });
  stage("estimate", [&] {
    auto e = estimate_parameters(clean, 0, 2 * edge);
    EXPECT_TRUE(std::isfinite(e.sigma_s) && std::isfinite(e.sigma_c) && std::isfinite(e.rho));
    EXPECT_TRUE(finite(e.normal) && finite(e.centre));
  });
  Mesh noisy = clean;
  stage("noise", [&] {
    NoiseParams np;
    np.sigma = 0.2;
    np.seed = 7;
    auto s = add_noise(noisy, np);
    EXPECT_TRUE(std::isfinite(s.sigma_model));
    expect_finite_positions(noisy, "noise");
  });
  auto check_stats = [&](const BilateralStats& s) {
    EXPECT_TRUE(std::isfinite(s.mean_neighbours) && std::isfinite(s.max_displacement) &&
                std::isfinite(s.mean_displacement) && std::isfinite(s.volume_before) &&
                std::isfinite(s.volume_after) && std::isfinite(s.volume_scale));
  };
  Mesh fixed = noisy;
  stage("denoise", [&] {
    BilateralParams p;
    p.sigma_c = edge;
    p.sigma_s = 0.35 * edge;
    p.rho = 2 * edge;
    p.threads = 2;
    check_stats(bilateral_denoise(fixed, p, 3));
    expect_finite_positions(fixed, "denoise");
    EXPECT_EQ(fixed.n_vertices(), nv);
  });
  stage("denoise-volume", [&] {
    Mesh m = noisy;
    BilateralParams p;
    p.sigma_c = edge;
    p.sigma_s = 0.35 * edge;
    p.preserve_volume = true;
    p.neighbourhood = Neighbourhood::Ball;
    p.threads = 1;
    check_stats(bilateral_denoise(m, p, 2));
    expect_finite_positions(m, "denoise-volume");
  });
  stage("adaptive", [&] {
    Mesh m = noisy;
    BilateralParams p;
    p.adaptive = true;
    p.threads = 2;
    check_stats(bilateral_denoise(m, p, 3));
    expect_finite_positions(m, "adaptive");
  });
  stage("metrics", [&] {
    auto m = Evaluator(clean).evaluate(fixed);
    // Ev is NaN, by definition, when the result has no area to weigh by.
    double area = 0;
    for (auto f : fixed.faces()) area += fixed.calc_face_area(f);
    const bool ev_ok = std::isfinite(m.ev) || area == 0;
    EXPECT_TRUE(std::isfinite(m.theta_deg) && ev_ok && std::isfinite(m.mean_vertex_distance) &&
                std::isfinite(m.volume_ratio))
        << m.theta_deg << " " << m.ev << " " << m.mean_vertex_distance << " " << m.volume_ratio;
  });
  stage("save", [&] {
    for (const char* ext : {".ply", ".obj", ".off"}) {
      fs::path out = dir / (std::string("out") + ext);
      fs::remove(out);
      save_mesh(fixed, out);
      Mesh back = load_mesh(out);
      EXPECT_EQ(back.n_vertices(), nv) << ext;
      EXPECT_EQ(back.n_faces(), fixed.n_faces()) << ext;
      EXPECT_EQ(positions_hash(back), positions_hash(fixed)) << ext;
    }
  });
  return f;
}

std::string obj_of(const std::vector<Vec3>& v, const std::vector<std::vector<int>>& faces) {
  std::ostringstream o;
  o.precision(17);
  for (const auto& p : v) o << "v " << p[0] << " " << p[1] << " " << p[2] << "\n";
  for (const auto& f : faces) {
    o << "f";
    for (int i : f) o << " " << i + 1;
    o << "\n";
  }
  return o.str();
}

// A 4 x 4 grid of quads (z = 0, with a bump so normals are not all equal).
void grid(std::vector<Vec3>& v, std::vector<std::vector<int>>& f, int n = 4, double dx = 0) {
  int base = static_cast<int>(v.size());
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) v.emplace_back(dx + i, j, (i == 2 && j == 2) ? 0.5 : 0.0);
  auto id = [&](int i, int j) { return base + j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      f.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      f.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
}

class BadGeometry : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::scratch_dir(std::string("hardening-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  Failures run_obj(const std::string& text) {
    fs::path p = dir_ / "in.obj";
    test::write_text(p, text);
    return run_everything(p, dir_);
  }
  fs::path dir_;
};

}  // namespace

TEST_F(BadGeometry, ZeroAreaAndDegenerateTriangles) {
  std::vector<Vec3> v;
  std::vector<std::vector<int>> f;
  grid(v, f);
  int n = static_cast<int>(v.size());
  // A sliver of three collinear points hanging off the grid, and a triangle
  // with two corners at the same place.
  v.emplace_back(4, 0, 0);
  v.emplace_back(5, 0, 0);
  v.emplace_back(6, 0, 0);
  f.push_back({4, n, n + 1});
  f.push_back({n, n + 2, n + 1});
  v.emplace_back(0, 4, 0);
  f.push_back({20, n + 3, 21});
  EXPECT_EQ(run_obj(obj_of(v, f)), Failures{});
}

// What the filter says when its defaults, relative to the mean edge, are undefined.
const char* const kNoEdge =
    "the mesh has no edge of non-zero length, so sigmas relative to the mean edge are undefined: give sigma_c and "
    "sigma_s in model units";

TEST_F(BadGeometry, AllFacesZeroArea) {
  // Every face collapsed to a point: the mean edge is 0, so parameters taken
  // from it are refused (the CLI says so in its own words, see test_cli);
  // adaptive, noise and the rest leave the points where they are.
  std::vector<Vec3> v(4, Vec3(1, 2, 3));
  const Failures zero_edge{{"estimate", "radius must be a positive number (got 0.000000)"},
                           {"denoise", kNoEdge},
                           {"denoise-volume", kNoEdge}};
  EXPECT_EQ(run_obj(obj_of(v, {{0, 1, 2}, {0, 2, 3}})), zero_edge);
  // With a real radius the estimate finds no tangent plane.
  Mesh m = load_mesh(dir_ / "in.obj");
  try {
    estimate_parameters(m, 0, 1.0);
    FAIL();
  } catch (const InvalidMesh& e) {
    EXPECT_STREQ(e.what(), "vertex 0 has a degenerate normal (zero-area faces)");
  }
  try {
    estimate_parameters(m, 1, Vec3(1, 0, 0), 1.0);
    FAIL();
  } catch (const InvalidMesh& e) {
    EXPECT_STREQ(e.what(), "face 1 has no defined normal");
  }
}

TEST_F(BadGeometry, DuplicateVertices) {
  // Two grids side by side whose touching columns are separate vertices at the
  // same positions (a seam), plus an exact duplicate of every vertex of one face.
  std::vector<Vec3> v;
  std::vector<std::vector<int>> f;
  grid(v, f);
  grid(v, f, 4, 4.0);
  int n = static_cast<int>(v.size());
  v.push_back(v[0]);
  v.push_back(v[1]);
  v.push_back(v[6]);
  f.push_back({n, n + 1, n + 2});
  EXPECT_EQ(run_obj(obj_of(v, f)), Failures{});
}

TEST_F(BadGeometry, NonManifoldEdgesAndVertices) {
  std::vector<Vec3> v;
  std::vector<std::vector<int>> f;
  grid(v, f);
  int n = static_cast<int>(v.size());
  // Two fins on the interior edge (6, 7): three and four faces on one edge.
  v.emplace_back(1.5, 1, 1);
  v.emplace_back(1.5, 1, -1);
  f.push_back({6, 7, n});
  f.push_back({7, 6, n + 1});
  // A bow tie: a fan touching the grid only at corner vertex 24.
  v.emplace_back(5, 5, 0);
  v.emplace_back(5, 4.5, 0);
  v.emplace_back(4.5, 5, 1);
  f.push_back({24, n + 3, n + 2});
  f.push_back({24, n + 2, n + 4});
  EXPECT_EQ(run_obj(obj_of(v, f)), Failures{});
}

TEST_F(BadGeometry, IsolatedVertices) {
  std::vector<Vec3> v;
  std::vector<std::vector<int>> f;
  v.emplace_back(100, 100, 100);  // vertex 0 belongs to no face
  grid(v, f);  // its indices start after vertex 0
  v.emplace_back(-7, 3, 1e3);
  EXPECT_EQ(run_obj(obj_of(v, f)),
            (Failures{{"estimate", "vertex 0 belongs to no face: it has no tangent plane"}}));
}

TEST_F(BadGeometry, OnlyIsolatedVertices) {
  EXPECT_EQ(run_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\n"),
            (Failures{{"estimate", "radius must be a positive number (got 0.000000)"},
                      {"denoise", kNoEdge},
                      {"denoise-volume", kNoEdge},
                      // metrics against a mesh without faces: no normals, no surface to measure to
                      {"metrics", "the reference mesh has no faces"}}));
  try {
    estimate_parameters(load_mesh(dir_ / "in.obj"), 0, 1.0);
    FAIL();
  } catch (const InvalidMesh& e) {
    EXPECT_STREQ(e.what(), "vertex 0 belongs to no face: it has no tangent plane");
  }
}

TEST_F(BadGeometry, ManyBoundaryLoops) {
  // 300 separate triangles: 300 boundary loops, and a plane with 50 holes.
  std::vector<Vec3> v;
  std::vector<std::vector<int>> f;
  for (int i = 0; i < 300; ++i) {
    int b = static_cast<int>(v.size());
    v.emplace_back(i * 2.0, 0, 0);
    v.emplace_back(i * 2.0 + 1, 0, 0.1 * (i % 3));
    v.emplace_back(i * 2.0, 1, 0);
    f.push_back({b, b + 1, b + 2});
  }
  EXPECT_EQ(run_obj(obj_of(v, f)), Failures{});
  Mesh m = load_mesh(dir_ / "in.obj");
  EXPECT_EQ(summarize(m).boundary_loops, 300u);

  Mesh holes = test::plane(20, 20.0);
  int removed = 0;
  holes.request_vertex_status();  // deleting needs the flags, which bmd::Mesh does not carry
  holes.request_edge_status();
  holes.request_face_status();
  for (auto fh : holes.faces()) {
    int i = fh.idx() / 2 % 20, j = fh.idx() / 40;
    if (i % 3 == 1 && j % 3 == 1 && i < 19 && j < 19) {
      holes.delete_face(fh, false);
      ++removed;
    }
  }
  holes.garbage_collection();
  ASSERT_GT(removed, 0);
  fs::path p = dir_ / "holes.ply";
  save_mesh(holes, p);
  EXPECT_GE(summarize(load_mesh(p)).boundary_loops, 37u);
  EXPECT_EQ(run_everything(p, dir_), Failures{});
}

TEST_F(BadGeometry, SingleTriangle) {
  EXPECT_EQ(run_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), Failures{});
}

TEST_F(BadGeometry, AbsurdScales) {
  for (double extent : {1e-9, 1e9}) {
    SCOPED_TRACE(extent);
    Mesh m = test::icosphere(2, extent / 2);
    fs::path p = dir_ / "sphere.ply";
    fs::remove(p);
    save_mesh(m, p);
    EXPECT_EQ(run_everything(p, dir_), Failures{});
    Mesh back = load_mesh(p);
    auto s = summarize(back);
    EXPECT_NEAR((s.bbox_max - s.bbox_min).max(), extent, extent * 1e-9);
    // The filter acts at the mesh's own scale: a sphere of noise smooths the
    // same relative amount however large or small it is.
    auto h = mean_curvature(back);
    EXPECT_NEAR(h[0], 2 / extent, 0.1 * (2 / extent));
    EXPECT_NEAR(signed_volume(back).volume, 4.0 / 3.0 * M_PI * std::pow(extent / 2, 3), 0.1 * std::pow(extent, 3));
  }
}

TEST_F(BadGeometry, NonFiniteCoordinatesAreRejectedAtLoad) {
  struct Case {
    std::string name, text, message;
  };
  const std::string tail = "f 1 2 3\n";
  std::vector<Case> cases = {
      {"nan.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\n" + tail, "line 2: vertex 1: coordinate is not finite (nan)"},
      {"inf.obj", "v 0 0 0\nv 1 0 0\nv 0 1 -inf\n" + tail, "line 3: vertex 2: coordinate is not finite (-inf)"},
      {"overflow.obj", "v 0 0 0\nv 1e999 0 0\nv 0 1 0\n" + tail,
       "line 2: vertex 1: coordinate is not finite (1e999)"},
      {"nan.off", "OFF\n3 1 0\n0 0 0\nNaN 0 0\n0 1 0\n3 0 1 2\n", "line 4: vertex 1: coordinate is not finite (NaN)"},
      {"inf.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n",
       "line 11: vertex 1: coordinate is not finite (inf)"},
      {"nan.stl",
       "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 nan 0\nendloop\nendfacet\n"
       "endsolid x\n",
       "line 6: facet 0: coordinate is not finite (nan)"},
  };
  for (const auto& c : cases) {
    fs::path p = dir_ / c.name;
    test::write_text(p, c.text);
    EXPECT_EQ(run_everything(p, dir_), (Failures{{"load", p.string() + ": " + c.message}})) << c.name;
  }
  // Binary PLY with a NaN double.
  std::string bin =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty double x\nproperty double y\n"
      "property double z\nend_header\n";
  double xyz[3] = {0, std::nan(""), 1};
  bin.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
  fs::path p = dir_ / "nan-binary.ply";
  test::write_text(p, bin);
  EXPECT_EQ(run_everything(p, dir_), (Failures{{"load", p.string() + ": vertex 0: coordinate is not finite (nan)"}}));
}

// ---------------------------------------------------------------------------
// Nothing lost: saves that cannot succeed leave the old file as it was and no
// temporary beside it.

namespace {

// A tmpfs mounted on `dir` for the test's lifetime (tests run as root, so
// permissions would not stop a write; a mount does).
class TmpfsMount {
 public:
  TmpfsMount(const fs::path& dir, const std::string& opts, unsigned long flags = 0) : dir_(dir) {
    fs::create_directories(dir);
    if (::mount("tmpfs", dir.c_str(), "tmpfs", flags, opts.c_str()) == 0)
      mounted_ = true;
    else
      error_ = std::strerror(errno);
  }
  ~TmpfsMount() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  bool ok() const { return mounted_; }
  const std::string& error() const { return error_; }
  // Remounts read-only (after files were put there).
  bool make_read_only() {
    return ::mount("tmpfs", dir_.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, nullptr) == 0;
  }

 private:
  fs::path dir_;
  bool mounted_ = false;
  std::string error_;
};

// Entries of dir other than `keep`.
std::vector<std::string> others(const fs::path& dir, const std::string& keep) {
  std::vector<std::string> r;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename() != keep) r.push_back(e.path().filename().string());
  return r;
}

// The scratch folder is per process (fixtures.cpp), so a mount left behind
// by a killed run cannot be in it.
fs::path fresh_dir(const std::string& name) { return test::scratch_dir(name); }

}  // namespace

TEST(NothingLost, ReadOnlyFolder) {
  fs::path dir = fresh_dir("lost-ro");
  TmpfsMount mnt(dir / "ro", "size=1m");
  if (!mnt.ok()) GTEST_SKIP() << "cannot mount a tmpfs here (" << mnt.error() << "); read-only target not testable as root";
  const fs::path old = dir / "ro" / "old.obj";
  test::write_text(old, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  ASSERT_TRUE(mnt.make_read_only()) << std::strerror(errno);
  Mesh m = test::icosphere(1);
  try {
    save_mesh(m, dir / "ro" / "new.ply");
    FAIL() << "saved into a read-only folder";
  } catch (const IoError& e) {
    EXPECT_EQ(e.reason(), "cannot create file in directory: Read-only file system");
  }
  SaveOptions ow;
  ow.overwrite = true;
  try {
    save_mesh(m, old, ow);
    FAIL() << "replaced a file in a read-only folder";
  } catch (const IoError& e) {
    EXPECT_EQ(e.reason(), "cannot create file in directory: Read-only file system");
  }
  EXPECT_EQ(test::read_text(old), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(others(dir / "ro", "old.obj"), std::vector<std::string>{});
}

TEST(NothingLost, ParentIsARegularFile) {
  fs::path dir = test::scratch_dir("lost-parent-file");
  test::write_text(dir / "file", "x");
  try {
    save_mesh(test::icosphere(1), dir / "file" / "out.ply");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(e.reason(), "cannot create file in directory: Not a directory");
  }
  EXPECT_EQ(test::read_text(dir / "file"), "x");
  EXPECT_EQ(others(dir, "file"), std::vector<std::string>{});
}

TEST(NothingLost, FullDisk) {
  fs::path dir = fresh_dir("lost-full");
  TmpfsMount mnt(dir / "mnt", "size=64k");
  if (!mnt.ok()) GTEST_SKIP() << "cannot mount a tmpfs here (" << mnt.error() << ")";
  const fs::path old = dir / "mnt" / "old.ply";
  Mesh small = test::icosphere(0);
  save_mesh(small, old);
  const std::string before = test::read_text(old);
  Mesh big = test::icosphere(4);  // 2562 vertices: ~60 KiB of doubles plus faces, more as OBJ text
  SaveOptions ow;
  ow.overwrite = true;
  for (const char* ext : {".ply", ".obj", ".off", ".stl"}) {
    SCOPED_TRACE(ext);
    for (bool over : {false, true}) {
      fs::path target = over ? old : dir / "mnt" / (std::string("new") + ext);
      if (over && std::string(ext) != ".ply") continue;
      try {
        save_mesh(big, target, ow);
        FAIL() << "a mesh bigger than the disk was saved";
      } catch (const IoError& e) {
        EXPECT_EQ(e.reason(), "write failed: No space left on device");
      }
      EXPECT_EQ(test::read_text(old), before);
      EXPECT_EQ(others(dir / "mnt", "old.ply"), std::vector<std::string>{});
    }
  }
  // The disk is usable again afterwards: nothing was left to fill it.
  save_mesh(small, dir / "mnt" / "small.obj");
  EXPECT_EQ(load_mesh(dir / "mnt" / "small.obj").n_vertices(), small.n_vertices());
}

TEST(NothingLost, SaveOverTheInput) {
  fs::path dir = test::scratch_dir("lost-over-input");
  fs::path in = dir / "in.ply";
  save_mesh(test::icosphere(2), in);
  const std::string before = test::read_text(in);
  Mesh m = load_mesh(in);
  NoiseParams np;
  add_noise(m, np);
  try {
    save_mesh(m, in);
    FAIL() << "overwrote the input without overwrite";
  } catch (const IoError& e) {
    EXPECT_EQ(e.reason(), "file exists");
  }
  EXPECT_EQ(test::read_text(in), before);
  // A mesh that cannot be written (a NaN) must not replace the input either,
  // even with overwrite.
  SaveOptions ow;
  ow.overwrite = true;
  Mesh broken = m;
  broken.set_point(broken.vertex_handle(5), Vec3(0, std::nan(""), 0));
  try {
    save_mesh(broken, in, ow);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(e.reason(), "vertex 5: coordinate is not finite");
  }
  EXPECT_EQ(test::read_text(in), before);
  EXPECT_EQ(others(dir, "in.ply"), std::vector<std::string>{});
  // With overwrite it is replaced in one step, by the new content.
  save_mesh(m, in, ow);
  EXPECT_EQ(positions_hash(load_mesh(in)), positions_hash(m));
  EXPECT_EQ(others(dir, "in.ply"), std::vector<std::string>{});
}

// load_mesh reads the whole file in one pass after its first progress report;
// the callback is where the file can be pulled away at a known moment.
TEST(NothingLost, FileDisappearsBeforeItIsRead) {
  fs::path dir = test::scratch_dir("lost-vanish");
  fs::path p = dir / "m.ply";
  save_mesh(test::icosphere(2), p);
  LoadOptions o;
  o.progress = [&](float f) {
    if (f == 0) fs::remove(p);
    return true;
  };
  try {
    load_mesh(p, nullptr, o);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(e.path(), p);
    EXPECT_EQ(e.reason(), "no such file");
  }
}

TEST(NothingLost, FileTruncatedWhileBeingOpened) {
  fs::path dir = test::scratch_dir("lost-truncate");
  for (const char* ext : {".ply", ".stl", ".obj", ".off"}) {
    SCOPED_TRACE(ext);
    fs::path p = dir / (std::string("m") + ext);
    save_mesh(test::icosphere(2), p);
    const auto full = fs::file_size(p);
    for (std::uintmax_t keep : {std::uintmax_t{0}, full / 2}) {
      fs::path q = dir / (std::string("copy") + ext);
      fs::copy_file(p, q, fs::copy_options::overwrite_existing);
      LoadOptions o;
      o.progress = [&](float f) {
        if (f == 0) fs::resize_file(q, keep);
        return true;
      };
      try {
        Mesh m = load_mesh(q, nullptr, o);
        // Text cut at a line end can still be a (smaller) valid mesh; it must be
        // a clean one.
        EXPECT_NE(keep, 0u);
        expect_finite_positions(m, ext);
      } catch (const IoError& e) {
        EXPECT_EQ(e.path(), q);
        EXPECT_FALSE(e.reason().empty());
        if (keep == 0) {
          EXPECT_EQ(e.reason(), "file is empty");
        }
      }
    }
  }
}

TEST(NothingLost, AFifoIsRefusedNotWaitedOn) {
  // A FIFO without a writer once made load_mesh wait forever (and one with a
  // writer was read as a stream); a mesh must be a regular file.
  fs::path dir = test::scratch_dir("lost-pipe");
  fs::path fifo = dir / "pipe.stl";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  auto done = std::async(std::launch::async, [&]() -> std::string {
    try {
      load_mesh(fifo);
    } catch (const IoError& e) {
      return e.what();
    }
    return "<no error>";
  });
  if (done.wait_for(std::chrono::seconds(20)) != std::future_status::ready) {
    int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);  // unblock the reader so the test can end
    if (fd >= 0) ::close(fd);
    done.wait();
    FAIL() << "load_mesh waited for a writer";
  }
  EXPECT_EQ(done.get(), fifo.string() + ": is not a regular file (a FIFO)");
}

// ---------------------------------------------------------------------------
// Untrusted paths in an OBJ: material libraries are never opened. Each one is
// a FIFO, so opening it would block until a writer comes.

TEST(UntrustedPaths, MtllibIsNeverOpened) {
  fs::path dir = test::scratch_dir("untrusted-mtl");
  fs::create_directories(dir / "a" / "b");
  ASSERT_EQ(::mkfifo((dir / "local.mtl").c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo((dir / "x.mtl").c_str(), 0600), 0);  // ../../x.mtl seen from a/b
  const fs::path obj = dir / "a" / "b" / "m.obj";
  test::write_text(obj,
                   "mtllib /etc/passwd\nmtllib ../../x.mtl\nmtllib local.mtl ../../local.mtl\n"
                   "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl evil\nf 1 2 3\n");
  auto done = std::async(std::launch::async, [&] {
    LoadReport rep;
    Mesh m = load_mesh(obj, &rep);
    return std::make_pair(m.n_faces(), rep.notes);
  });
  if (done.wait_for(std::chrono::seconds(20)) != std::future_status::ready) {
    // Unblock the reader so the test can end, then fail.
    for (const char* f : {"local.mtl", "x.mtl"}) {
      int fd = ::open((dir / f).c_str(), O_WRONLY | O_NONBLOCK);
      if (fd >= 0) ::close(fd);
    }
    done.wait();
    FAIL() << "load_mesh opened a material library";
  }
  auto [faces, notes] = done.get();
  EXPECT_EQ(faces, 1u);
  EXPECT_EQ(notes, std::vector<std::string>{"materials kept as named (the material library is not opened)"});
}
