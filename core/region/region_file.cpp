// The region sidecar file (region.h): a versioned line format a person can
// write by hand and a script can generate.
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/io/readers.h"
#include "core/io/text_scan.h"
#include "core/region/region.h"

#include <charconv>
#include <cmath>

namespace bmd {

namespace fs = std::filesystem;

namespace {

std::string hex(std::uint64_t x) {
  char b[17];
  auto r = std::to_chars(b, b + 16, x, 16);
  return std::string(b, r.ptr);
}

}  // namespace

RegionSpec read_region(const fs::path& path) {
  const std::string data = io::read_whole_file(path);
  RegionSpec r;
  std::size_t line = 0, pos = 0;
  bool header = false;
  while (pos < data.size()) {
    std::size_t nl = data.find('\n', pos);
    if (nl == std::string::npos) nl = data.size();
    std::string_view l(data.data() + pos, nl - pos);
    pos = nl + 1;
    ++line;
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    if (auto h = l.find('#'); h != std::string_view::npos) l = l.substr(0, h);
    std::vector<std::string_view> w;
    io::for_each_word(l, [&](std::string_view t) { w.push_back(t); });
    if (w.empty()) continue;
    const std::string lp = io::line_prefix(line);
    if (!header) {
      if (w.size() != 2 || w[0] != "bmd-region" || w[1] != "1")
        throw IoError(path, lp + "not a region file (the first line must be 'bmd-region 1')");
      header = true;
      continue;
    }
    auto numbers = [&](std::size_t n, double* out) {
      if (w.size() != n + 1)
        throw IoError(path, lp + "'" + std::string(w[0]) + "' needs " + std::to_string(n) + " numbers, found " +
                                std::to_string(w.size() - 1));
      for (std::size_t i = 0; i < n; ++i)
        if (!io::parse_float(w[i + 1], out[i]) || !std::isfinite(out[i]))
          throw IoError(path, lp + "bad number '" + std::string(w[i + 1]) + "'");
    };
    if (w[0] == "vertices") {
      for (std::size_t i = 1; i < w.size(); ++i) {
        std::int64_t v;
        if (!io::parse_int(w[i], v) || v < 0 || v > INT32_MAX)
          throw IoError(path, lp + "bad vertex index '" + std::string(w[i]) + "'");
        r.vertices.push_back(static_cast<int>(v));
      }
    } else if (w[0] == "sphere") {
      std::array<double, 4> s;
      numbers(4, s.data());
      if (!(s[3] > 0)) throw IoError(path, lp + "a sphere's radius must be positive");
      r.spheres.push_back(s);
    } else if (w[0] == "box") {
      std::array<double, 6> b;
      numbers(6, b.data());
      for (int a = 0; a < 3; ++a)
        if (!(b[a] <= b[a + 3])) throw IoError(path, lp + "a box's minimum corner must not exceed its maximum");
      r.boxes.push_back(b);
    } else if (w[0] == "mesh") {
      std::uint64_t n = 0, h = 0;
      if (w.size() != 3 || !io::parse_count(w[1], n) ||
          std::from_chars(w[2].data(), w[2].data() + w[2].size(), h, 16).ptr != w[2].data() + w[2].size())
        throw IoError(path, lp + "expected 'mesh <vertex count> <positions hash in hex>'");
      r.mesh_vertices = n;
      r.mesh_hash = h;
    } else {
      throw IoError(path, lp + "unknown line '" + std::string(w[0]) + "' (expected vertices, sphere, box or mesh)");
    }
  }
  if (!header) throw IoError(path, "not a region file (the first line must be 'bmd-region 1')");
  return r;
}

void write_region(const fs::path& path, const RegionSpec& r, bool overwrite) {
  std::string t = "bmd-region 1\n";
  if (r.mesh_vertices && r.mesh_hash)
    t += "mesh " + std::to_string(*r.mesh_vertices) + " " + hex(*r.mesh_hash) + "\n";
  auto num = [](double v) {
    char b[32];
    auto e = std::to_chars(b, b + sizeof b, v);
    return std::string(b, e.ptr);
  };
  for (const auto& s : r.spheres) t += "sphere " + num(s[0]) + " " + num(s[1]) + " " + num(s[2]) + " " + num(s[3]) + "\n";
  for (const auto& b : r.boxes) {
    t += "box";
    for (double v : b) {
      t += ' ';
      t += num(v);
    }
    t += "\n";
  }
  for (std::size_t i = 0; i < r.vertices.size(); i += 16) {
    t += "vertices";
    for (std::size_t j = i; j < std::min(r.vertices.size(), i + 16); ++j) {
      t += ' ';
      t += std::to_string(r.vertices[j]);
    }
    t += "\n";
  }
  write_file_atomically(path, t, overwrite);
}

}  // namespace bmd
