// The ball neighbourhood's hash grid (the searches are inline in
// neighbourhood.h). Model units.
#include "core/filter/neighbourhood.h"

namespace bmd::detail {

Grid build_grid(const std::vector<Vec3>& p, const MeshTopology& t, double cell) {
  Grid g;
  g.cell = cell;
  double inf = std::numeric_limits<double>::infinity();
  g.origin = Vec3(inf, inf, inf);
  for (std::size_t i = 0; i < t.n_vertices; ++i)
    if (!t.isolated[i]) g.origin.minimize(p[i]);
  std::vector<std::pair<std::uint64_t, int>> keyed;
  keyed.reserve(t.n_vertices);
  for (std::size_t i = 0; i < t.n_vertices; ++i) {
    if (t.isolated[i]) continue;  // unreferenced vertices are not part of the surface
    auto c = g.coord(p[i]);
    keyed.emplace_back(Grid::key(c[0], c[1], c[2]), static_cast<int>(i));
  }
  std::sort(keyed.begin(), keyed.end());
  g.members.resize(keyed.size());
  for (std::size_t i = 0; i < keyed.size(); ++i) {
    g.members[i] = keyed[i].second;
    auto [it, inserted] = g.cells.try_emplace(keyed[i].first, static_cast<int>(i), static_cast<int>(i) + 1);
    if (!inserted) it->second.second = static_cast<int>(i) + 1;
  }
  return g;
}

}  // namespace bmd::detail
