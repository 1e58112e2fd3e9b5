// Generated test shapes and helpers shared by the core tests.
#pragma once

#include "core/io/attributes.h"
#include "core/mesh.h"
#include "core/noise.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace bmd::test {

// Icosahedron subdivided `level` times, projected onto a sphere of `radius`
// centred at the origin; outward-facing triangles.
Mesh icosphere(int level, double radius = 1.0);

// Axis-aligned cube [-h, h]^3 with each face split into n x n quads (2 triangles each).
Mesh cube(int n, double half = 1.0);

// Open cylinder (no caps) of `radius` and `height` along z: `segments` around, `rows` up.
Mesh open_cylinder(int segments, int rows, double radius = 1.0, double height = 2.0);

// Regular grid in the z = 0 plane, n x n quads over [0, size]^2.
Mesh plane(int n, double size = 1.0);

// `m` with Gaussian noise of `sigma_edges` mean edges along the normals
// (add_noise; its stats into `stats` when given).
Mesh noisy(Mesh m, double sigma_edges, std::uint64_t seed = 7, NoiseStats* stats = nullptr);

// Two noisy parallel 24 x 24 sheets 0.6 mean edges apart: within rho of each
// other in space, but not connected over edges (connected and ball differ).
Mesh two_sheets();

std::filesystem::path data_path(const std::string& name);   // core/tests/data/<name>
std::filesystem::path asset_path(const std::string& name);  // assets/<name>

// A fresh, empty directory for one test (removed and recreated).
std::filesystem::path scratch_dir(const std::string& test_name);

void write_text(const std::filesystem::path& p, const std::string& text);
std::string read_text(const std::filesystem::path& p);
// The lines of `text`, without their ends.
std::vector<std::string> lines_of(const std::string& text);
// load_mesh with what the file carries besides the mesh put into `a`.
Mesh load_with(const std::filesystem::path& p, FileAttributes& a);

// A shell command run to the end with stdin closed; its exit code (-1 when
// killed by a signal) and what it wrote. The CLI tests run `bmd` this way.
struct Run {
  int code = -1;
  std::string out, err;
};
Run run_shell(const std::string& cmd, const std::filesystem::path& dir);
// The path quoted for the shell (single quotes).
std::string shell_quoted(const std::filesystem::path& p);

}  // namespace bmd::test
