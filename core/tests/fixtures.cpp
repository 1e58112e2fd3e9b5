#include "fixtures.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

#include "core/io/io.h"
#include "core/noise.h"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <utility>
#include <vector>

namespace bmd::test {

Mesh icosphere(int level, double radius) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& q : p) q.normalize();
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      Vec3 m = (p[a] + p[b]).normalized();
      p.push_back(m);
      mid[key] = static_cast<int>(p.size()) - 1;
      return static_cast<int>(p.size()) - 1;
    };
    std::vector<std::array<int, 3>> nf;
    for (auto& tri : f) {
      int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      nf.push_back({tri[0], a, c});
      nf.push_back({tri[1], b, a});
      nf.push_back({tri[2], c, b});
      nf.push_back({a, b, c});
    }
    f = std::move(nf);
  }
  Mesh m;
  std::vector<Mesh::VertexHandle> vh;
  for (auto& q : p) vh.push_back(m.add_vertex(q * radius));
  for (auto& tri : f) m.add_face(vh[tri[0]], vh[tri[1]], vh[tri[2]]);
  return m;
}

Mesh cube(int n, double h) {
  Mesh m;
  std::map<std::array<long, 3>, Mesh::VertexHandle> index;
  auto vertex = [&](const Vec3& q) -> Mesh::VertexHandle {
    // Key on the grid position so cube edges share vertices exactly.
    std::array<long, 3> key{std::lround(q[0] / h * n), std::lround(q[1] / h * n), std::lround(q[2] / h * n)};
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    auto v = m.add_vertex(q);
    index[key] = v;
    return v;
  };
  // For each axis and sign, a face with outward normal.
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      int u = (axis + 1) % 3, w = (axis + 2) % 3;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          auto corner = [&](int a, int b) {
            Vec3 q(0, 0, 0);
            q[axis] = sign * h;
            q[u] = -h + 2 * h * a / n;
            q[w] = -h + 2 * h * b / n;
            return vertex(q);
          };
          auto v00 = corner(i, j), v10 = corner(i + 1, j), v11 = corner(i + 1, j + 1), v01 = corner(i, j + 1);
          if (sign > 0) {
            m.add_face(v00, v10, v11);
            m.add_face(v00, v11, v01);
          } else {
            m.add_face(v00, v11, v10);
            m.add_face(v00, v01, v11);
          }
        }
      }
    }
  }
  return m;
}

Mesh open_cylinder(int segments, int rows, double radius, double height) {
  Mesh m;
  std::vector<Mesh::VertexHandle> vh;
  for (int r = 0; r <= rows; ++r) {
    for (int s = 0; s < segments; ++s) {
      double a = 2 * M_PI * s / segments;
      vh.push_back(m.add_vertex(Vec3(radius * std::cos(a), radius * std::sin(a), height * r / rows - height / 2)));
    }
  }
  auto id = [&](int r, int s) { return vh[r * segments + (s % segments)]; };
  for (int r = 0; r < rows; ++r) {
    for (int s = 0; s < segments; ++s) {
      m.add_face(id(r, s), id(r, s + 1), id(r + 1, s + 1));
      m.add_face(id(r, s), id(r + 1, s + 1), id(r + 1, s));
    }
  }
  return m;
}

Mesh plane(int n, double size) {
  Mesh m;
  std::vector<Mesh::VertexHandle> vh;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) vh.push_back(m.add_vertex(Vec3(size * i / n, size * j / n, 0)));
  auto id = [&](int i, int j) { return vh[j * (n + 1) + i]; };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      m.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      m.add_face(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  }
  return m;
}

std::filesystem::path data_path(const std::string& name) { return std::filesystem::path(BMD_TEST_DATA) / name; }
std::filesystem::path asset_path(const std::string& name) { return std::filesystem::path(BMD_ASSETS) / name; }

namespace {
std::vector<std::filesystem::path>* scratch_dirs_made() {
  static auto* v = new std::vector<std::filesystem::path>;  // never destroyed: used from atexit
  return v;
}
}  // namespace

// One folder per test and process: two checkouts (or ctest -j) running the
// same test at once must not share files. Removed when the process ends.
std::filesystem::path scratch_dir(const std::string& test_name) {
  static const bool cleanup = [] {
    return std::atexit([] {
      std::error_code ec;
      for (const auto& d : *scratch_dirs_made()) std::filesystem::remove_all(d, ec);
    }) == 0;
  }();
  (void)cleanup;
  auto dir = std::filesystem::temp_directory_path() /
             ("bmd-test-" + test_name + "-" + std::to_string(static_cast<long>(getpid())));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  scratch_dirs_made()->push_back(dir);
  return dir;
}

void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Mesh noisy(Mesh m, double sigma_edges, std::uint64_t seed, NoiseStats* stats) {
  NoiseParams p;
  p.sigma = sigma_edges;
  p.seed = seed;
  const NoiseStats s = add_noise(m, p);
  if (stats) *stats = s;
  return m;
}

Mesh two_sheets() {
  Mesh a = noisy(plane(24, 24.0), 0.1, 11), b = noisy(plane(24, 24.0), 0.1, 12);
  std::vector<Mesh::VertexHandle> vb;
  for (auto v : b.vertices()) vb.push_back(a.add_vertex(b.point(v) + Vec3(0.3, 0.2, 0.6)));
  for (auto f : b.faces()) {
    std::vector<Mesh::VertexHandle> c;
    for (auto v : b.fv_range(f)) c.push_back(vb[v.idx()]);
    a.add_face(c);
  }
  return a;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

Mesh load_with(const std::filesystem::path& p, FileAttributes& a) {
  LoadOptions o;
  o.attributes = &a;
  return load_mesh(p, nullptr, o);
}

Run run_shell(const std::string& cmd, const std::filesystem::path& dir) {
  const std::filesystem::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string full = "(" + cmd + ") >" + shell_quoted(out) + " 2>" + shell_quoted(err) + " </dev/null";
  const int status = std::system(full.c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

std::string shell_quoted(const std::filesystem::path& p) {
  std::string s(1, '\'');  // appended, not "'" + s + "'": GCC 12 warns falsely on that (-Wrestrict)
  for (char c : p.string()) {
    if (c == '\'') s += "'\\''";
    else s += c;
  }
  s += '\'';
  return s;
}

}  // namespace bmd::test
