// Which vertices a region holds and how much of a step each keeps
// (region.h): a Dijkstra along the edges from the selection, out to the
// border's width, gives the smooth ramp.
#include "core/errors.h"
#include "core/region/region.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>

namespace bmd {

std::vector<char> select_region(const Mesh& mesh, const RegionSpec& r, const std::string& name) {
  const std::size_t n = mesh.n_vertices();
  if (r.empty()) throw InvalidArgument(name + ": the region is empty (no vertices, spheres or boxes)");
  if (!r.vertices.empty() && r.mesh_vertices && *r.mesh_vertices != n)
    throw InvalidArgument(name + ": the region is of a mesh of " + std::to_string(*r.mesh_vertices) +
                          " vertices, this one has " + std::to_string(n));
  if (!r.vertices.empty() && r.mesh_hash && *r.mesh_hash != positions_hash(mesh))
    throw InvalidArgument(name + ": the region is of another mesh (its positions hash differs): pick it again");
  std::vector<char> sel(n, 0);
  for (int v : r.vertices) {
    if (v < 0 || static_cast<std::size_t>(v) >= n)
      throw InvalidArgument(name + ": vertex " + std::to_string(v) + " is beyond the mesh (" + std::to_string(n) +
                            " vertices)");
    sel[static_cast<std::size_t>(v)] = 1;
  }
  for (auto vh : mesh.vertices()) {
    const Vec3& p = mesh.point(vh);
    char& s = sel[static_cast<std::size_t>(vh.idx())];
    for (const auto& c : r.spheres)
      if ((p - Vec3(c[0], c[1], c[2])).sqrnorm() <= c[3] * c[3]) s = 1;
    for (const auto& b : r.boxes)
      if (p[0] >= b[0] && p[1] >= b[1] && p[2] >= b[2] && p[0] <= b[3] && p[1] <= b[4] && p[2] <= b[5]) s = 1;
  }
  std::size_t any = 0;
  for (auto vh : mesh.vertices())
    any += sel[static_cast<std::size_t>(vh.idx())] && !mesh.is_isolated(vh);
  if (!any) throw InvalidArgument(name + ": the region holds no vertex of the mesh's surface");
  return sel;
}

std::vector<float> region_weights(const Mesh& mesh, const std::vector<char>& selected, const RegionParams& params) {
  const std::size_t n = mesh.n_vertices();
  std::vector<float> w(n, 0.f);
  const double border = params.border_edges > 0 ? params.border_edges * mean_edge_length(mesh) : 0;
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;  // ties broken by index: the same order on every run
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (std::size_t v = 0; v < n; ++v)
    if (selected[v]) {
      dist[v] = 0;
      queue.emplace(0.0, static_cast<int>(v));
    }
  while (!queue.empty() && border > 0) {
    auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[static_cast<std::size_t>(v)]) continue;
    for (auto u : mesh.vv_range(Mesh::VertexHandle(v))) {
      const double du = d + (mesh.point(u) - mesh.point(Mesh::VertexHandle(v))).norm();
      if (du < border && du < dist[static_cast<std::size_t>(u.idx())]) {
        dist[static_cast<std::size_t>(u.idx())] = du;
        queue.emplace(du, u.idx());
      }
    }
  }
  for (std::size_t v = 0; v < n; ++v) {
    double x = 0;
    if (dist[v] == 0) {
      x = 1;
    } else if (dist[v] < border) {
      const double t = dist[v] / border;
      x = 1 - t * t * (3 - 2 * t);
    }
    w[v] = static_cast<float>(params.protect ? 1 - x : x);
  }
  return w;
}

RegionMoves apply_region(Mesh& mesh, const std::vector<Vec3>& before, const std::vector<float>& weights) {
  RegionMoves m;
  double sum = 0;
  for (auto vh : mesh.vertices()) {
    const auto v = static_cast<std::size_t>(vh.idx());
    const float w = weights[v];
    if (w == 0.f) {
      mesh.set_point(vh, before[v]);
      continue;
    }
    if (w != 1.f) mesh.set_point(vh, before[v] + static_cast<double>(w) * (mesh.point(vh) - before[v]));
    const double d = (mesh.point(vh) - before[v]).norm();
    ++m.moved;
    sum += d;
    m.max_displacement = std::max(m.max_displacement, d);
  }
  m.mean_displacement = m.moved ? sum / static_cast<double>(m.moved) : 0;
  return m;
}

RegionCounts count_region(const std::vector<float>& weights) {
  RegionCounts c;
  for (float w : weights) (w == 0.f ? c.outside : w == 1.f ? c.inside : c.border) += 1;
  return c;
}

}  // namespace bmd
