// Tests of core/io: round trips per format, real meshes, hostile files with
// their exact messages, non-manifold input, and the safety of save_mesh.
#include "core/errors.h"
#include "core/io/io.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace bmd;
using bmd::test::data_path;
using bmd::test::read_text;
using bmd::test::scratch_dir;
using bmd::test::write_text;

namespace {

const fs::path kAssimp = "/usr/share/assimp/models";

using Tri = std::array<int, 3>;

// Faces as vertex-index triples rotated so the smallest index comes first
// (orientation is kept, the starting corner is not significant).
std::vector<Tri> faces_of(const Mesh& m) {
  std::vector<Tri> out;
  for (auto fh : m.faces()) {
    Tri t{};
    int k = 0;
    for (auto vh : m.fv_range(fh)) t[k++] = vh.idx();
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    out.push_back(t);
  }
  return out;
}

std::set<Tri> face_set(const Mesh& m) {
  auto f = faces_of(m);
  return {f.begin(), f.end()};
}

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream o(p, std::ios::binary);
  o.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(o.good());
}

template <class T>
void put(std::string& s, T v, bool big = false) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
  s.append(b, sizeof(T));
}

// what() of the IoError load_mesh throws, or "" if it does not throw.
std::string load_error(const fs::path& p) {
  try {
    load_mesh(p);
  } catch (const IoError& e) {
    return e.what();
  }
  return "";
}

std::string reason_of_load(const fs::path& p) {
  try {
    load_mesh(p);
  } catch (const IoError& e) {
    EXPECT_EQ(e.path(), p);
    return e.reason();
  }
  return "<no error>";
}

std::vector<std::string> dir_entries(const fs::path& d) {
  std::vector<std::string> v;
  for (auto& e : fs::directory_iterator(d)) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

bool has_note(const LoadReport& r, const std::string& note) {
  return std::find(r.notes.begin(), r.notes.end(), note) != r.notes.end();
}

}  // namespace

// ---------------------------------------------------------------------------
// Round trips

class RoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(RoundTrip, CoordinatesBitExactAndSameFaces) {
  const std::string variant = GetParam();
  auto dir = scratch_dir("io_roundtrip_" + variant);
  Mesh m = test::icosphere(3, 1.2345);
  SaveOptions opt;
  std::string ext = variant;
  if (variant == "ply-ascii") {
    ext = "ply";
    opt.encoding = Encoding::Ascii;
  }
  auto p = dir / ("sphere." + ext);
  save_mesh(m, p, opt);
  LoadReport rep;
  Mesh r = load_mesh(p, &rep);
  ASSERT_EQ(r.n_vertices(), m.n_vertices());
  ASSERT_EQ(r.n_faces(), m.n_faces());
  for (auto vh : m.vertices()) {
    for (int a = 0; a < 3; ++a) EXPECT_EQ(r.point(vh)[a], m.point(vh)[a]) << "vertex " << vh.idx();
  }
  EXPECT_EQ(faces_of(r), faces_of(m));
  EXPECT_EQ(rep.file_vertices, m.n_vertices());
  EXPECT_EQ(rep.file_faces, m.n_faces());
  EXPECT_EQ(rep.faces_on_split_vertices, 0u);
  EXPECT_EQ(rep.unreferenced_vertices, 0u);
  EXPECT_EQ(rep.format, variant == "ply" ? "ply-binary-le" : variant);
  EXPECT_EQ(dir_entries(dir), std::vector<std::string>{"sphere." + ext});
}

INSTANTIATE_TEST_SUITE_P(Formats, RoundTrip, ::testing::Values("obj", "ply", "ply-ascii", "off"));

TEST(RoundTripStl, BinaryAndAsciiGiveFloatRoundedVertices) {
  auto dir = scratch_dir("io_roundtrip_stl");
  Mesh m = test::icosphere(2, 0.7);
  for (bool ascii : {false, true}) {
    SaveOptions opt;
    opt.encoding = ascii ? Encoding::Ascii : Encoding::Binary;
    auto p = dir / (ascii ? "a.stl" : "b.stl");
    save_mesh(m, p, opt);
    LoadReport rep;
    Mesh r = load_mesh(p, &rep);
    EXPECT_EQ(rep.format, ascii ? "stl-ascii" : "stl-binary");
    // Every corner is shared, so welding restores the vertex count.
    ASSERT_EQ(r.n_vertices(), m.n_vertices());
    ASSERT_EQ(r.n_faces(), m.n_faces());
    EXPECT_EQ(rep.faces_on_split_vertices, 0u);
    // Vertices come in first-seen order; compare the faces corner by corner.
    auto fm = m.faces().begin();
    for (auto fr : r.faces()) {
      std::vector<Vec3> a, b;
      for (auto v : m.fv_range(*fm)) a.push_back(m.point(v));
      for (auto v : r.fv_range(fr)) b.push_back(r.point(v));
      // Same cyclic order: rotate b to start at a[0].
      auto same = [](const Vec3& x, const Vec3& y) {
        for (int k = 0; k < 3; ++k)
          if (static_cast<double>(static_cast<float>(x[k])) != y[k]) return false;
        return true;
      };
      int start = -1;
      for (int k = 0; k < 3; ++k)
        if (same(a[0], b[k])) start = k;
      ASSERT_GE(start, 0) << "face " << fr.idx();
      for (int k = 0; k < 3; ++k) EXPECT_TRUE(same(a[k], b[(start + k) % 3])) << "face " << fr.idx();
      ++fm;
    }
  }
  // The binary size is exactly 84 + 50 n.
  EXPECT_EQ(fs::file_size(dir / "b.stl"), 84u + 50u * m.n_faces());
}

TEST(RoundTripStl, AsciiNormalsArePresent) {
  auto dir = scratch_dir("io_stl_ascii_text");
  Mesh m = test::cube(1);
  SaveOptions opt;
  opt.encoding = Encoding::Ascii;
  save_mesh(m, dir / "c.stl", opt);
  std::string t = read_text(dir / "c.stl");
  EXPECT_EQ(t.rfind("solid bmd\n", 0), 0u);
  // The top face (+z) of the cube has normal (0 0 1) somewhere.
  EXPECT_NE(t.find("facet normal 0 0 1\n"), std::string::npos);
  EXPECT_NE(t.find("endsolid bmd\n"), std::string::npos);
}

// ---------------------------------------------------------------------------
// Real meshes

TEST(RealMeshes, StanfordBunny) {
  LoadReport rep;
  Mesh m = load_mesh(data_path("stanford-bunny.obj"), &rep);
  EXPECT_EQ(rep.format, "obj");
  EXPECT_EQ(rep.file_vertices, 35947u);
  EXPECT_EQ(rep.file_faces, 69451u);
  EXPECT_EQ(rep.unreferenced_vertices, 1113u);
  EXPECT_EQ(m.n_faces(), 69451u);
  EXPECT_EQ(m.n_vertices(), 35947u + rep.vertices_added_by_split);
  EXPECT_EQ(rep.vertices_added_by_split, 3 * rep.faces_on_split_vertices);
}

TEST(RealMeshes, SpotAndFandisk) {
  LoadReport rep;
  Mesh spot = load_mesh(data_path("spot.obj"), &rep);  // `f a/b c/d e/f` corners
  EXPECT_EQ(rep.file_vertices, 2930u);
  EXPECT_EQ(spot.n_faces(), 5856u);
  EXPECT_EQ(rep.faces_on_split_vertices, 0u);
  Mesh fan = load_mesh(data_path("fandisk.obj"), &rep);
  EXPECT_EQ(fan.n_vertices(), 6475u);
  EXPECT_EQ(fan.n_faces(), 12946u);
  EXPECT_EQ(rep.unreferenced_vertices, 0u);
  Mesh noisy = load_mesh(data_path("benchmark/Fandisk0.3/Noisy.obj"));
  Mesh orig = load_mesh(data_path("benchmark/Fandisk0.3/Original.obj"));
  EXPECT_EQ(noisy.n_vertices(), orig.n_vertices());
  EXPECT_EQ(faces_of(noisy), faces_of(orig));
  EXPECT_GT(noisy.n_faces(), 0u);
}

TEST(RealMeshes, UnreferencedVerticesSurviveSaveAndLoad) {
  Mesh m = load_mesh(data_path("stanford-bunny.obj"));
  auto dir = scratch_dir("io_bunny_unref");
  for (const char* name : {"b.ply", "b.obj", "b.off"}) {
    save_mesh(m, dir / name);
    LoadReport rep;
    Mesh r = load_mesh(dir / name, &rep);
    ASSERT_EQ(r.n_vertices(), m.n_vertices()) << name;
    EXPECT_EQ(rep.unreferenced_vertices, 1113u) << name;
    bool same = true;
    for (auto vh : m.vertices()) same = same && r.point(vh) == m.point(vh);
    EXPECT_TRUE(same) << name;
    EXPECT_EQ(faces_of(r), faces_of(m)) << name;
  }
}

// ---------------------------------------------------------------------------
// PLY details

namespace {

// 11 vertices; strip "0 1 2 3 3 4 4 5 6 7 -1 8 9 10": triangles (0,1,2),
// (2,1,3), 4 degenerate joints, (4,5,6), (6,5,7), then (8,9,10).
const std::vector<int> kStrip = {0, 1, 2, 3, 3, 4, 4, 5, 6, 7, -1, 8, 9, 10};
const std::set<Tri> kStripFaces = {{0, 1, 2}, {1, 3, 2}, {4, 5, 6}, {5, 7, 6}, {8, 9, 10}};

Vec3 strip_vertex(int i) { return Vec3(i % 4 * 0.5, i / 4 * 0.25, i * 0.125); }

}  // namespace

TEST(Ply, TristripsAscii) {
  auto dir = scratch_dir("io_strips_ascii");
  std::string s = "ply\nformat ascii 1.0\nelement vertex 11\nproperty float x\nproperty float y\nproperty float z\n"
                  "element tristrips 1\nproperty list int int vertex_indices\nend_header\n";
  std::ostringstream os;  // (string concatenation here trips a bogus GCC 12 -Wrestrict)
  for (int i = 0; i < 11; ++i) {
    Vec3 p = strip_vertex(i);
    os << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  }
  os << kStrip.size();
  for (int v : kStrip) os << ' ' << v;
  os << '\n';
  write_text(dir / "s.ply", s + os.str());
  LoadReport rep;
  Mesh m = load_mesh(dir / "s.ply", &rep);
  EXPECT_EQ(rep.format, "ply-ascii");
  EXPECT_EQ(m.n_faces(), 5u);
  EXPECT_EQ(face_set(m), kStripFaces);
  EXPECT_EQ(rep.file_faces, 1u);
  EXPECT_EQ(rep.faces_on_split_vertices, 0u);
  EXPECT_TRUE(has_note(rep, "tristrips: 4 degenerate joint triangles skipped (strip convention)"));
  EXPECT_EQ(m.point(Mesh::VertexHandle(5)), strip_vertex(5));
}

TEST(Ply, TristripsBinaryBigEndianWithSkippedProperties) {
  auto dir = scratch_dir("io_strips_binary");
  // Extra scalar and list properties, and an unrelated element, must be skipped.
  std::string s = "ply\nformat binary_big_endian 1.0\ncomment hand made\nelement vertex 11\n"
                  "property uchar red\nproperty double x\nproperty list uchar short junk\nproperty double y\n"
                  "property double z\nelement material 2\nproperty list ushort float values\n"
                  "element tristrips 1\nproperty uint flags\nproperty list uint int vertex_indices\nend_header\n";
  for (int i = 0; i < 11; ++i) {
    Vec3 p = strip_vertex(i);
    put<std::uint8_t>(s, 200, true);
    put<double>(s, p[0], true);
    put<std::uint8_t>(s, 2, true);
    put<std::int16_t>(s, -7, true);
    put<std::int16_t>(s, 9, true);
    put<double>(s, p[1], true);
    put<double>(s, p[2], true);
  }
  for (int k = 0; k < 2; ++k) {
    put<std::uint16_t>(s, 3, true);
    for (int j = 0; j < 3; ++j) put<float>(s, 1.5f, true);
  }
  put<std::uint32_t>(s, 77, true);
  put<std::uint32_t>(s, static_cast<std::uint32_t>(kStrip.size()), true);
  for (int v : kStrip) put<std::int32_t>(s, v, true);
  write_bytes(dir / "s.ply", s);
  LoadReport rep;
  Mesh m = load_mesh(dir / "s.ply", &rep);
  EXPECT_EQ(rep.format, "ply-binary-be");
  EXPECT_EQ(face_set(m), kStripFaces);
  for (int i = 0; i < 11; ++i) EXPECT_EQ(m.point(Mesh::VertexHandle(i)), strip_vertex(i));
  EXPECT_TRUE(has_note(rep, "tristrips: 4 degenerate joint triangles skipped (strip convention)"));
}

TEST(Ply, BinaryLittleEndianIntegerCoordinatesAndQuads) {
  auto dir = scratch_dir("io_ply_int");
  std::string s = "ply\r\nformat binary_little_endian 1.0\r\nelement vertex 4\r\nproperty int16 x\r\n"
                  "property uint8 y\r\nproperty int32 z\r\nelement face 1\r\nproperty list uint16 uint32 vertex_index\r\n"
                  "end_header\n";
  int xyz[4][3] = {{0, 0, 0}, {-3, 0, 0}, {-3, 250, 0}, {0, 250, 100000}};
  for (auto& p : xyz) {
    put<std::int16_t>(s, static_cast<std::int16_t>(p[0]));
    put<std::uint8_t>(s, static_cast<std::uint8_t>(p[1]));
    put<std::int32_t>(s, p[2]);
  }
  put<std::uint16_t>(s, 4);
  for (std::uint32_t i = 0; i < 4; ++i) put<std::uint32_t>(s, i);
  write_bytes(dir / "q.ply", s);
  LoadReport rep;
  Mesh m = load_mesh(dir / "q.ply", &rep);
  EXPECT_EQ(m.n_faces(), 2u);
  EXPECT_EQ(rep.polygons_triangulated, 1u);
  EXPECT_EQ(m.point(Mesh::VertexHandle(3)), Vec3(0, 250, 100000));
  EXPECT_EQ(m.point(Mesh::VertexHandle(1)), Vec3(-3, 0, 0));
}

// ---------------------------------------------------------------------------
// OBJ details

TEST(Obj, CornerFormsNegativeIndicesPolygonsAndNotes) {
  auto dir = scratch_dir("io_obj_forms");
  write_text(dir / "f.obj",
             "mtllib ../../etc/whatever.mtl\n"
             "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0 1.0\nv 2 1 0 0.5 0.5 0.5\n"
             "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n"
             "usemtl nothing\n"
             "f 1/1 2/2 3/3\n"
             "g second\n"
             "f 1//1 3//1 4//1\n"
             "f -4/1/1 -1/2/1 -3/3/1\n"  // 3 6 4
             "o third\n"
             "f 2 5 6\n"
             "l 1 2 3\nl 3 4\np 5\n");
  LoadReport rep;
  Mesh m = load_mesh(dir / "f.obj", &rep);
  EXPECT_EQ(m.n_vertices(), 6u);
  std::set<Tri> expect = {{0, 1, 2}, {0, 2, 3}, {2, 5, 3}, {1, 4, 5}};
  EXPECT_EQ(face_set(m), expect);
  EXPECT_EQ(rep.faces_on_split_vertices, 0u);
  EXPECT_TRUE(has_note(rep, "materials kept as named (the material library is not opened)"));
  EXPECT_TRUE(has_note(rep, "2 line elements kept, not filtered"));
  EXPECT_TRUE(has_note(rep, "1 point elements kept, not filtered"));
}

TEST(Obj, PolygonsAreFanTriangulatedInFileOrder) {
  auto dir = scratch_dir("io_obj_poly");
  // A hexagon plus a triangle; also CRLF line ends and a forward reference.
  write_text(dir / "p.obj",
             "f 1 2 3 4 5 6\r\nv 0 0 0\r\nv 2 0 0\r\nv 3 1 0\r\nv 2 2 0\r\nv 0 2 0\r\nv -1 1 0\r\nv 0 0 1\r\nf 2 1 7\r\n");
  LoadReport rep;
  Mesh m = load_mesh(dir / "p.obj", &rep);
  EXPECT_EQ(rep.file_faces, 2u);
  EXPECT_EQ(rep.polygons_triangulated, 1u);
  EXPECT_EQ(faces_of(m), (std::vector<Tri>{{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}, {0, 6, 1}}));
}

TEST(Obj, LargePolygonBeyondTinyobjloadersCountType) {
  // tinyobjloader keeps the corner count in an unsigned char.
  auto dir = scratch_dir("io_obj_big_poly");
  std::ostringstream os;
  const int n = 300;
  for (int i = 0; i < n; ++i) os << "v " << std::cos(i * 2 * M_PI / n) << ' ' << std::sin(i * 2 * M_PI / n) << " 0\n";
  os << 'f';
  for (int i = 1; i <= n; ++i) os << ' ' << i;
  os << "\nv 0 0 1\nf 1 302 2\n";
  std::string s = os.str();
  write_text(dir / "big.obj", s);
  LoadReport rep;
  EXPECT_EQ(load_error(dir / "big.obj"),
            (dir / "big.obj").string() + ": line 303: face 1: vertex index 302 is out of range (the file has 301 vertices)");
  // With a valid last face, all 298 fan triangles plus one.
  s.replace(s.rfind("302"), 3, "301");
  write_text(dir / "big.obj", s);
  Mesh m = load_mesh(dir / "big.obj", &rep);
  EXPECT_EQ(m.n_faces(), static_cast<std::size_t>(n - 2 + 1));
}

// ---------------------------------------------------------------------------
// assimp's invalid files

TEST(Assimp, InvalidFilesThrowWithClearMessages) {
  const fs::path inv = kAssimp / "invalid";
  EXPECT_EQ(load_error(inv / "empty.obj"), (inv / "empty.obj").string() + ": file is empty");
  EXPECT_EQ(load_error(inv / "empty.off"), (inv / "empty.off").string() + ": file is empty");
  EXPECT_EQ(load_error(inv / "empty.ply"), (inv / "empty.ply").string() + ": file is empty");
  EXPECT_EQ(reason_of_load(inv / "malformed.obj"),
            "line 23: face 0: vertex index 12 is out of range (the file has 8 vertices)");
  EXPECT_EQ(reason_of_load(inv / "malformed2.obj"), "line 23: face 0: has 0 corners (at least 3 needed)");
  EXPECT_EQ(reason_of_load(inv / "OutOfMemory.off"),
            "header declares 353535235358 vertices but the file has only 288 bytes of data");
  // "3 4": four faces of at least 3 corners cannot fit in the 45 bytes left.
  EXPECT_EQ(reason_of_load(kAssimp / "OFF/invalid.off"), "header declares 4 faces but the file has only 45 bytes of data");
  for (const char* f : {"empty.obj", "empty.off", "empty.ply", "malformed.obj", "malformed2.obj", "OutOfMemory.off"})
    EXPECT_THROW(load_mesh(inv / f), IoError) << f;
}

TEST(Assimp, ValidSamplesLoad) {
  LoadReport rep;
  Mesh cube = load_mesh(kAssimp / "PLY/cube.ply", &rep);
  EXPECT_EQ(rep.format, "ply-ascii");
  EXPECT_EQ(cube.n_vertices(), 8u);
  EXPECT_EQ(cube.n_faces(), 12u);
  EXPECT_EQ(rep.polygons_triangulated, 6u);
  EXPECT_EQ(rep.faces_on_split_vertices, 0u);

  Mesh cb = load_mesh(kAssimp / "PLY/cube_binary.ply", &rep);
  EXPECT_EQ(rep.format, "ply-binary-le");
  EXPECT_EQ(cb.n_vertices(), 8u);
  EXPECT_EQ(cb.n_faces(), 12u);

  LoadReport rb, ra;
  Mesh sb = load_mesh(kAssimp / "STL/Spider_binary.stl", &rb);
  Mesh sa = load_mesh(kAssimp / "STL/Spider_ascii.stl", &ra);
  EXPECT_EQ(rb.format, "stl-binary");
  EXPECT_EQ(ra.format, "stl-ascii");
  EXPECT_EQ(rb.file_faces, 1368u);  // (68484 - 84) / 50
  EXPECT_EQ(sb.n_faces(), 1368u);
  EXPECT_EQ(ra.file_faces, 1368u);
  EXPECT_EQ(sa.n_faces(), sb.n_faces());
  EXPECT_EQ(sa.n_vertices(), sb.n_vertices());
  EXPECT_LT(sb.n_vertices(), 3 * sb.n_faces());  // corners were welded

  Mesh off = load_mesh(kAssimp / "OFF/Cube.off", &rep);
  EXPECT_EQ(rep.format, "off");
  EXPECT_EQ(off.n_vertices(), 8u);
  EXPECT_EQ(off.n_faces(), 12u);
  EXPECT_EQ(rep.faces_on_split_vertices, 0u);
  EXPECT_EQ(off.point(Mesh::VertexHandle(7)), Vec3(0.5, -0.5, -0.5));

  Mesh two = load_mesh(kAssimp / "STL/triangle_with_two_solids.stl");
  EXPECT_EQ(two.n_faces(), 2u);
  Mesh empty_solid = load_mesh(kAssimp / "STL/triangle_with_empty_solid.stl");
  EXPECT_EQ(empty_solid.n_faces(), 1u);
}

// ---------------------------------------------------------------------------
// Our own bad files

TEST(BadFiles, MissingDirectoryEmptyAndUnknownExtension) {
  auto dir = scratch_dir("io_bad_basic");
  EXPECT_EQ(reason_of_load(dir / "nope.obj"), "no such file");
  fs::create_directory(dir / "d.ply");
  EXPECT_EQ(reason_of_load(dir / "d.ply"), "is a directory");
  write_text(dir / "e.stl", "");
  EXPECT_EQ(load_error(dir / "e.stl"), (dir / "e.stl").string() + ": file is empty");
  write_text(dir / "m.xyz", "v 0 0 0\n");
  EXPECT_EQ(reason_of_load(dir / "m.xyz"), "unknown mesh format '.xyz' (expected .obj, .ply, .off or .stl)");
  EXPECT_EQ(mesh_format_of("a/B.OBJ"), "obj");
  EXPECT_EQ(mesh_format_of("x.Stl"), "stl");
  EXPECT_THROW(mesh_format_of("x.gltf"), IoError);
  write_text(dir / "c.obj", "# only a comment\n\n");
  EXPECT_EQ(reason_of_load(dir / "c.obj"), "file contains no vertices");
}

TEST(BadFiles, NonFiniteCoordinates) {
  auto dir = scratch_dir("io_bad_nan");
  write_text(dir / "n.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(reason_of_load(dir / "n.obj"), "line 2: vertex 1: coordinate is not finite (nan)");
  write_text(dir / "i.obj", "v 0 0 0\nv 1 0 0\n# x\nv 0 -inf 0\nf 1 2 3\n");
  EXPECT_EQ(reason_of_load(dir / "i.obj"), "line 4: vertex 2: coordinate is not finite (-inf)");
  write_text(dir / "o.obj", "v 0 0 1e999\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(reason_of_load(dir / "o.obj"), "line 1: vertex 0: coordinate is not finite (1e999)");
  write_text(dir / "g.obj", "v 0 0 0\nv 1 abc 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(reason_of_load(dir / "g.obj"), "line 2: vertex 1: bad coordinate 'abc'");
  write_text(dir / "s.obj", "v 0 0\n");
  EXPECT_EQ(reason_of_load(dir / "s.obj"), "line 1: vertex 0: needs 3 coordinates, found 2");

  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                           "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  write_text(dir / "n.ply", head + "0 0 0\n1 0 0\n0 inf 0\n3 0 1 2\n");
  EXPECT_EQ(reason_of_load(dir / "n.ply"), "line 12: vertex 2: coordinate is not finite (inf)");

  std::string b = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                  "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  for (int i = 0; i < 9; ++i) put<float>(b, i == 4 ? std::numeric_limits<float>::quiet_NaN() : 0.25f * i);
  put<std::uint8_t>(b, 3);
  for (int i = 0; i < 3; ++i) put<std::int32_t>(b, i);
  write_bytes(dir / "b.ply", b);
  EXPECT_EQ(reason_of_load(dir / "b.ply"), "vertex 1: coordinate is not finite (nan)");

  write_text(dir / "n.off", "OFF\n3 1 0\n0 0 0\n1 0 NaN\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(reason_of_load(dir / "n.off"), "line 4: vertex 1: coordinate is not finite (NaN)");
}

TEST(BadFiles, IndicesOutOfRangeAndShortFaces) {
  auto dir = scratch_dir("io_bad_index");
  write_text(dir / "a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n");
  EXPECT_EQ(reason_of_load(dir / "a.obj"), "line 5: face 1: vertex index 4 is out of range (the file has 3 vertices)");
  write_text(dir / "b.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n");
  EXPECT_EQ(reason_of_load(dir / "b.obj"),
            "line 3: face 0: vertex index -3 is out of range (2 vertices defined so far)");
  write_text(dir / "z.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n");
  EXPECT_EQ(reason_of_load(dir / "z.obj"), "line 4: face 0: bad corner '0' (OBJ indices start at 1)");
  write_text(dir / "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n");
  EXPECT_EQ(reason_of_load(dir / "t.obj"), "line 4: face 0: has 2 corners (at least 3 needed)");

  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                           "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n";
  write_text(dir / "r.ply", head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 3\n");
  EXPECT_EQ(reason_of_load(dir / "r.ply"), "line 14: face 1: vertex index 3 is out of range (the file has 3 vertices)");
  write_text(dir / "s.ply", head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n2 0 2\n");
  EXPECT_EQ(reason_of_load(dir / "s.ply"), "line 14: face 1: has 2 corners (at least 3 needed)");

  write_text(dir / "r.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n");
  EXPECT_EQ(reason_of_load(dir / "r.off"), "line 6: face 0: vertex index -1 is out of range (the file has 3 vertices)");
}

TEST(BadFiles, HugeHeaderCountsFailFast) {
  auto dir = scratch_dir("io_bad_huge");
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\n"
                  "property float y\nproperty float z\nend_header\n";
  s += std::string(12, '\0');
  write_bytes(dir / "h.ply", s);
  EXPECT_EQ(reason_of_load(dir / "h.ply"), "header declares 1000000000 vertices but the file has only 12 bytes of data");
  write_text(dir / "h2.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                             "property float z\nelement face 4000000000\nproperty list uchar int vertex_indices\n"
                             "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(reason_of_load(dir / "h2.ply"), "header declares 4000000000 faces but the file has only 26 bytes of data");
  // An element without properties stores nothing, whatever its count.
  write_text(dir / "h3.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                             "property float z\nelement nothing 18000000000000000000\nelement face 1\n"
                             "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(load_mesh(dir / "h3.ply").n_faces(), 1u);
  // A face list length far beyond the file is an end of file at once.
  std::string b = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                  "property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n";
  for (int i = 0; i < 9; ++i) put<float>(b, 0.5f * i);
  put<std::uint32_t>(b, 4000000000u);
  for (int i = 0; i < 3; ++i) put<std::int32_t>(b, i);
  write_bytes(dir / "h4.ply", b);
  EXPECT_EQ(reason_of_load(dir / "h4.ply"), "face 0: unexpected end of file");
  write_text(dir / "h.off", "OFF 3 99999999999999 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(reason_of_load(dir / "h.off"), "header declares 99999999999999 faces but the file has only 26 bytes of data");
}

TEST(BadFiles, TruncatedBinaryPlyAndStl) {
  auto dir = scratch_dir("io_bad_trunc");
  Mesh m = test::icosphere(0);
  save_mesh(m, dir / "full.ply");
  std::string full = read_text(dir / "full.ply");
  // Cut inside the face data: the vertex sizes still fit, face 17 does not.
  write_bytes(dir / "cut.ply", full.substr(0, full.size() - 13 * 2 - 5));
  EXPECT_EQ(reason_of_load(dir / "cut.ply"), "face 17: unexpected end of file");
  // Cut inside the vertices: the size check names the declared count.
  std::size_t header = full.find("end_header\n") + 11;
  write_bytes(dir / "cut2.ply", full.substr(0, header + 24 * 5));
  EXPECT_EQ(reason_of_load(dir / "cut2.ply"), "header declares 12 vertices but the file has only 120 bytes of data");

  save_mesh(m, dir / "full.stl");
  std::string stl = read_text(dir / "full.stl");
  ASSERT_EQ(stl.size(), 84u + 50u * 20u);
  write_bytes(dir / "cut.stl", stl.substr(0, 1000));
  EXPECT_EQ(reason_of_load(dir / "cut.stl"),
            "not an ASCII STL, and as binary STL the header declares 20 triangles (1084 bytes) but the file has "
            "1000 bytes");
  // A binary STL whose header happens to start with "solid" is still binary.
  stl.replace(0, 5, "solid");
  write_bytes(dir / "solid.stl", stl);
  EXPECT_EQ(load_mesh(dir / "solid.stl").n_faces(), 20u);
  write_bytes(dir / "solidcut.stl", stl.substr(0, 1000));
  EXPECT_EQ(reason_of_load(dir / "solidcut.stl"),
            "not an ASCII STL, and as binary STL the header declares 20 triangles (1084 bytes) but the file has "
            "1000 bytes");
  write_text(dir / "tiny.stl", "hello");
  EXPECT_EQ(reason_of_load(dir / "tiny.stl"),
            "too small for a binary STL (5 bytes, the header alone is 84) and not an ASCII STL");
  write_text(dir / "a.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 nan\n"
                            "endloop\nendfacet\nendsolid x\n");
  EXPECT_EQ(reason_of_load(dir / "a.stl"), "line 6: facet 0: coordinate is not finite (nan)");
  write_text(dir / "b.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n");
  EXPECT_EQ(reason_of_load(dir / "b.stl"), "line 6: facet 0: unexpected end of file (expected 'endloop')");
}

TEST(BadFiles, PlyHeaderProblems) {
  auto dir = scratch_dir("io_bad_plyhead");
  write_text(dir / "a.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n");
  EXPECT_EQ(reason_of_load(dir / "a.ply"), "no 'end_header' line in the PLY header");
  write_text(dir / "b.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n");
  EXPECT_EQ(reason_of_load(dir / "b.ply"), "line 3: vertex element has no 'z' property");
  write_text(dir / "c.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n0\n");
  EXPECT_EQ(reason_of_load(dir / "c.ply"), "line 4: unknown property type in 'property quad x'");
  write_text(dir / "d.ply", "PLY?\n");
  EXPECT_EQ(reason_of_load(dir / "d.ply"), "line 1: not a PLY file (first line is not 'ply')");
}

// ---------------------------------------------------------------------------
// Non-manifold input: nothing dropped

TEST(NonManifold, ThreeTrianglesOnOneEdgeAndRepeatedCorners) {
  auto dir = scratch_dir("io_nonmanifold");
  write_text(dir / "fin.obj",
             "v 0 0 0\nv 1 0 0\nv 0.5 1 0\nv 0.5 -1 0\nv 0.5 0 1\n"
             "f 1 2 3\nf 2 1 4\nf 1 2 5\n"  // the third uses edge 1->2 again
             "f 3 3 4\n");                  // repeated corner
  LoadReport rep;
  Mesh m = load_mesh(dir / "fin.obj", &rep);
  EXPECT_EQ(m.n_faces(), 4u);
  EXPECT_EQ(rep.faces_on_split_vertices, 2u);
  EXPECT_EQ(rep.vertices_added_by_split, 6u);
  EXPECT_EQ(m.n_vertices(), 5u + 6u);
  // The copies sit where the originals are, appended in face order.
  EXPECT_EQ(m.point(Mesh::VertexHandle(5)), Vec3(0, 0, 0));
  EXPECT_EQ(m.point(Mesh::VertexHandle(6)), Vec3(1, 0, 0));
  EXPECT_EQ(m.point(Mesh::VertexHandle(7)), Vec3(0.5, 0, 1));
  EXPECT_EQ(m.point(Mesh::VertexHandle(8)), Vec3(0.5, 1, 0));
  EXPECT_EQ(m.point(Mesh::VertexHandle(9)), Vec3(0.5, 1, 0));
  // Vertex 4 (index 5 in the file) is now only used by a copy.
  EXPECT_EQ(rep.unreferenced_vertices, 1u);
  EXPECT_EQ(rep.notes.size(), 1u);
}

TEST(NonManifold, TwoClosedFansTouchingAtAVertex) {
  // Two octahedra sharing vertex 0: the second closes around a vertex that is
  // already interior to the first.
  auto dir = scratch_dir("io_bowtie");
  std::string s = "v 0 0 0\n";
  for (int side : {1, -1}) {
    s += "v " + std::to_string(side) + " 1 0\nv " + std::to_string(side) + " -1 0\nv " + std::to_string(side) +
         " 0 1\nv " + std::to_string(side) + " 0 -1\nv " + std::to_string(2 * side) + " 0 0\n";
  }
  // Each octahedron: apex 0 and apex (base + 4), ring base..base+3 (1-based).
  auto octa = [&](int b) {
    int r[4] = {b, b + 2, b + 1, b + 3};  // ring order around the axis
    for (int k = 0; k < 4; ++k) {
      int a = r[k], c = r[(k + 1) % 4];
      s += "f 1 " + std::to_string(a) + " " + std::to_string(c) + "\n";
      s += "f " + std::to_string(b + 4) + " " + std::to_string(c) + " " + std::to_string(a) + "\n";
    }
  };
  octa(2);
  octa(7);
  write_text(dir / "bow.obj", s);
  LoadReport rep;
  Mesh m = load_mesh(dir / "bow.obj", &rep);
  EXPECT_EQ(m.n_faces(), 16u);
  EXPECT_GT(rep.faces_on_split_vertices, 0u);
  EXPECT_EQ(m.n_vertices(), 11u + rep.vertices_added_by_split);
}

TEST(NonManifold, ClosingOneOfTwoFansIsSplitWithoutOpenMeshComplaints) {
  // Vertex 0 carries two open fans; the last face closes the first fan into a
  // disk, which OpenMesh can only refuse ("patch re-linking failed").
  auto dir = scratch_dir("io_relink");
  write_text(dir / "r.obj",
             "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 1 0\nv 0 0 1\nv 0 1 1\nv 0 1 2\n"
             "f 1 2 3\nf 1 3 4\nf 1 4 5\n"  // fan A
             "f 1 6 7\nf 1 7 8\n"            // fan B
             "f 2 1 5\n");                   // closes fan A
  LoadReport rep;
  testing::internal::CaptureStderr();
  Mesh m = load_mesh(dir / "r.obj", &rep);
  std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(err, "");
  EXPECT_EQ(m.n_faces(), 6u);
  EXPECT_EQ(rep.faces_on_split_vertices, 1u);
  EXPECT_EQ(m.n_vertices(), 11u);
  // The real-world case: assimp's Wuson.stl has 12 such faces.
  testing::internal::CaptureStderr();
  load_mesh(kAssimp / "STL/Wuson.stl", &rep);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(rep.faces_on_split_vertices, 12u);
  EXPECT_EQ(rep.file_faces, 3732u);
}

TEST(Text, ByteOrderMarksAndFreeTextInPlyHeader) {
  auto dir = scratch_dir("io_bom");
  write_text(dir / "b.obj", "\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(load_mesh(dir / "b.obj").n_vertices(), 3u);
  write_text(dir / "u.obj", std::string("\xFE\xFF\0v\0 \0\x31", 8));
  EXPECT_EQ(reason_of_load(dir / "u.obj"), "file is UTF-16 text (only ASCII / UTF-8 is supported)");
  // Without a byte order mark, little- and big-endian: found by the zero bytes beside ASCII ones.
  write_text(dir / "le.obj", std::string("v\0 \0\x30\0 \0\x30\0 \0\x30\0\n\0", 16));
  EXPECT_EQ(reason_of_load(dir / "le.obj"), "file is UTF-16 text (only ASCII / UTF-8 is supported)");
  write_text(dir / "be.off", std::string("\0O\0F\0F\0\n\0\x33\0 ", 14));
  EXPECT_EQ(reason_of_load(dir / "be.off"), "file is UTF-16 text (only ASCII / UTF-8 is supported)");
  write_text(dir / "f.ply", "ply\nformat ascii 1.0\nCreated by some exporter\nelement vertex 3\nproperty float x\n"
                            "property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                            "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  LoadReport rep;
  EXPECT_EQ(load_mesh(dir / "f.ply", &rep).n_faces(), 1u);
  EXPECT_TRUE(has_note(rep, "PLY header line 3 ignored: 'Created by some exporter'"));
}

// ---------------------------------------------------------------------------
// Saving

TEST(Save, RefusesExistingFileUnlessOverwrite) {
  auto dir = scratch_dir("io_save_exist");
  auto p = dir / "m.obj";
  write_text(p, "old content\n");
  Mesh m = test::icosphere(1);
  try {
    save_mesh(m, p);
    ADD_FAILURE() << "no exception";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), p.string() + ": file exists");
  }
  EXPECT_EQ(read_text(p), "old content\n");
  EXPECT_EQ(dir_entries(dir), std::vector<std::string>{"m.obj"});
  SaveOptions o;
  o.overwrite = true;
  save_mesh(m, p, o);
  EXPECT_EQ(load_mesh(p).n_vertices(), m.n_vertices());
  EXPECT_EQ(dir_entries(dir), std::vector<std::string>{"m.obj"});
}

TEST(Save, UnwritableTargetsFailAndLeaveNothing) {
  auto dir = scratch_dir("io_save_fail");
  write_text(dir / "file", "x");
  Mesh m = test::icosphere(1);
  try {
    save_mesh(m, dir / "file" / "m.ply");
    ADD_FAILURE() << "no exception";
  } catch (const IoError& e) {
    EXPECT_EQ(e.reason(), "cannot create file in directory: Not a directory");
  }
  try {
    save_mesh(m, dir / "missing" / "m.stl");
    ADD_FAILURE() << "no exception";
  } catch (const IoError& e) {
    EXPECT_EQ(e.reason(), "cannot create file in directory: No such file or directory");
  }
  fs::create_directory(dir / "sub.off");
  SaveOptions o;
  o.overwrite = true;
  EXPECT_THROW(save_mesh(m, dir / "sub.off", o), IoError);
  EXPECT_EQ(dir_entries(dir), (std::vector<std::string>{"file", "sub.off"}));
  EXPECT_TRUE(fs::is_empty(dir / "sub.off"));
  EXPECT_THROW(save_mesh(m, dir / "x.glb"), IoError);
}

TEST(Save, NonFiniteCoordinateIsRefused) {
  auto dir = scratch_dir("io_save_nan");
  Mesh m = test::icosphere(1);
  m.set_point(Mesh::VertexHandle(3), Vec3(0, std::numeric_limits<double>::infinity(), 0));
  for (const char* name : {"m.obj", "m.ply", "m.off", "m.stl"}) {
    try {
      save_mesh(m, dir / name);
      ADD_FAILURE() << name;
    } catch (const IoError& e) {
      EXPECT_EQ(e.reason(), "vertex 3: coordinate is not finite") << name;
    }
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(Save, AllFormatsKeepUnreferencedVerticesAndLeaveNoTemporaries) {
  auto dir = scratch_dir("io_save_unref");
  Mesh m = test::plane(2);
  m.add_vertex(Vec3(9.5, -1.0 / 3.0, 2));  // unreferenced, last
  std::vector<std::string> names = {"a.obj", "a.ply", "a.off"};
  for (auto& n : names) {
    save_mesh(m, dir / n);
    LoadReport rep;
    Mesh r = load_mesh(dir / n, &rep);
    ASSERT_EQ(r.n_vertices(), m.n_vertices()) << n;
    EXPECT_EQ(rep.unreferenced_vertices, 1u) << n;
    EXPECT_EQ(r.point(Mesh::VertexHandle(static_cast<int>(m.n_vertices() - 1))), Vec3(9.5, -1.0 / 3.0, 2)) << n;
  }
  SaveOptions o;
  o.encoding = Encoding::Ascii;
  save_mesh(m, dir / "b.ply", o);
  EXPECT_EQ(read_text(dir / "b.ply").rfind("ply\nformat ascii 1.0\n", 0), 0u);
  names.push_back("b.ply");
  std::sort(names.begin(), names.end());
  EXPECT_EQ(dir_entries(dir), names);
}

// ---------------------------------------------------------------------------
// OFF variants, progress and cancellation

TEST(Off, CountsOnHeaderLineColoursAndComments) {
  auto dir = scratch_dir("io_off_variants");
  write_text(dir / "c.off",
             "COFF 4 2 0 # counts on the header line\n"
             "0 0 0 255 0 0 255\n1 0 0 255 0 0 255\n# comment\n1 1 0 0 255 0 255\n0 1 0 0 0 255 255\n"
             "3 0 1 2 1.0 0.0 0.0\n"
             "3 0 2 3\n");
  LoadReport rep;
  Mesh m = load_mesh(dir / "c.off", &rep);
  EXPECT_EQ(m.n_vertices(), 4u);
  EXPECT_EQ(faces_of(m), (std::vector<Tri>{{0, 1, 2}, {0, 2, 3}}));
  EXPECT_EQ(m.point(Mesh::VertexHandle(2)), Vec3(1, 1, 0));
  write_text(dir / "x.off", "NOPE\n");
  EXPECT_EQ(reason_of_load(dir / "x.off"), "line 1: not an OFF file (expected 'OFF', found 'NOPE')");
}

TEST(Progress, IsReportedAndCanCancel) {
  std::vector<float> seen;
  LoadOptions o;
  o.progress = [&](float f) {
    seen.push_back(f);
    return true;
  };
  load_mesh(data_path("stanford-bunny.obj"), nullptr, o);
  ASSERT_GE(seen.size(), 3u);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_EQ(seen.back(), 1.0f);
  int calls = 0;
  o.progress = [&](float) { return ++calls < 3; };
  try {
    load_mesh(data_path("stanford-bunny.obj"), nullptr, o);
    ADD_FAILURE() << "not cancelled";
  } catch (const Cancelled& e) {
    EXPECT_STREQ(e.what(), "cancelled");
  }
  EXPECT_EQ(calls, 3);
}
