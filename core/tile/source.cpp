// What the cut reads, as flat arrays: the file's soup when the loader would
// build it as it stands (io::builds_directly), with the edge lengths and the
// positions hash computed over it as the Mesh functions compute them on the
// loaded mesh: same edges, same order, same arithmetic, so the resolved
// options and the cut id keep their bits.
#include "core/tile/tile_files.h"

#include "core/errors.h"
#include "core/io/load_progress.h"
#include "core/io/mesh_build.h"
#include "core/io/readers.h"

#include <algorithm>
#include <cmath>

namespace bmd {

TileSource tile_source(const Mesh& mesh) {
  TileSource s;
  s.positions = positions(mesh);
  s.triangles.reserve(mesh.n_faces());
  for (auto f : mesh.faces()) {
    std::array<int, 3> c{};
    int k = 0;
    for (auto v : mesh.fv_range(f)) {
      if (k == 3) throw InvalidMesh("bmd tile needs a triangle mesh");
      c[static_cast<std::size_t>(k++)] = v.idx();
    }
    s.triangles.push_back(c);
  }
  s.mean_edge = mean_edge_length(mesh);
  s.longest_edge = longest_edge_length(mesh);
  s.positions_hash = positions_hash(mesh);
  return s;
}

std::optional<TileSource> read_tile_source(const std::filesystem::path& path, const ProgressFn& progress) {
  LoadReport rep;
  LoadOptions opt;
  if (progress) opt.progress = [&](float f) { return progress(0.9f * f); };
  io::Soup soup = io::load_soup(path, rep, opt);
  std::vector<char> first;
  if (!io::builds_directly(soup, &first)) return std::nullopt;
  TileSource s;
  s.positions = std::move(soup.vertices);
  s.triangles = std::move(soup.triangles);
  const auto& p = s.positions;
  // mean_edge_length sums calc_edge_length over the edges in index order:
  // the norm of halfedge 0's vector, to minus from; the edges are the first
  // uses, in slot order, each directed as that slot (builds_directly).
  std::size_t edges = 0;
  double sum = 0, l2 = 0;
  for (std::size_t f = 0; f < s.triangles.size(); ++f)
    for (std::size_t i = 0; i < 3; ++i)
      if (first[3 * f + i]) {
        const auto& t = s.triangles[f];
        const Vec3 d = p[static_cast<std::size_t>(t[(i + 1) % 3])] - p[static_cast<std::size_t>(t[i])];
        sum += d.norm();
        l2 = std::max(l2, d.sqrnorm());
        ++edges;
      }
  s.mean_edge = edges ? sum / static_cast<double>(edges) : 0;
  s.longest_edge = std::sqrt(l2);
  s.positions_hash = positions_hash(p);
  if (progress && !progress(1.0f)) throw Cancelled();
  return s;
}

}  // namespace bmd
