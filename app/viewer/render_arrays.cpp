// Render arrays from a mesh, in slot order: float positions, the normals and
// the mean curvature the overlay colours.
#include "render_arrays.h"

#include "core/filter/bilateral.h"
#include "core/curvature.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace bmd::viewer {

void to_slot_order(const MeshTopology& topology, std::span<const float> mesh_order, std::size_t components,
                   std::vector<float>& out) {
  const std::size_t n = topology.order.size(), c = components;
  out.resize(n * c);
  for (std::size_t s = 0; s < n; ++s) {
    const float* src = &mesh_order[std::size_t(topology.order[s]) * c];
    for (std::size_t k = 0; k < c; ++k) out[s * c + k] = src[k];
  }
}

std::uint32_t pack_normal(float x, float y, float z) {
  auto field = [](float c) {
    // NaN and out-of-range components clamp (a zero normal stays zero).
    const float q = std::round(std::clamp(std::isfinite(c) ? c : 0.f, -1.f, 1.f) * 511.f);
    return std::uint32_t(std::int32_t(q)) & 0x3ffu;
  };
  return field(x) | field(y) << 10 | field(z) << 20;
}

std::array<float, 3> unpack_normal(std::uint32_t p) {
  std::array<float, 3> n{};
  for (int k = 0; k < 3; ++k) {
    std::int32_t c = std::int32_t((p >> (10 * k)) & 0x3ffu);
    if (c >= 512) c -= 1024;
    n[std::size_t(k)] = std::max(float(c) / 511.f, -1.f);
  }
  return n;
}

void compute_arrays(const Mesh& mesh, VertexArrays& out, bool with_curvature, const MeshTopology* topo,
                    NormalSource normals) {
  const MeshTopology& topology = *topo;
  const std::size_t n = topology.order.size();
  out.positions.resize(3 * n);
  for (std::size_t s = 0; s < n; ++s) {
    const Vec3& p = mesh.point(Mesh::VertexHandle(topology.order[s]));
    for (int k = 0; k < 3; ++k) out.positions[3 * s + k] = float(p[k]);
  }
  // Core gives normals in mesh order only, so they take one permutation here
  // (the filter's own 1-ring normals are parallel and straight into floats;
  // OpenMesh's circulators are several times slower).
  std::vector<float> mesh_order(3 * n);
  if (normals == NormalSource::Filter) {
    area_normals_float(mesh, topology, mesh_order);
  } else {
    std::vector<Vec3> nrm = area_weighted_vertex_normals(mesh);
    for (std::size_t i = 0; i < n && i < nrm.size(); ++i)
      for (int k = 0; k < 3; ++k) mesh_order[3 * i + k] = float(nrm[i][k]);
  }
  out.normals.resize(n);
  for (std::size_t s = 0; s < n; ++s) {
    const float* v = &mesh_order[3 * std::size_t(topology.order[s])];
    out.normals[s] = pack_normal(v[0], v[1], v[2]);
  }
  if (with_curvature) out.curvature = slot_curvature(mesh, topology);
}

std::vector<float> slot_curvature(const Mesh& mesh, const MeshTopology& topology, int threads) {
  std::vector<float> slots;
  to_slot_order(topology, mean_curvature(mesh, topology, threads), 1, slots);
  return slots;
}

std::vector<int> slots_of_vertices(const MeshTopology& topology) {
  std::vector<int> slot(topology.order.size());
  for (std::size_t s = 0; s < topology.order.size(); ++s) slot[std::size_t(topology.order[s])] = int(s);
  return slot;
}

std::vector<std::uint32_t> plain_indices(const MeshTopology& topology) {
  std::vector<std::uint32_t> indices(3 * topology.faces.size());
  for (std::size_t f = 0; f < topology.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) indices[3 * f + std::size_t(k)] = std::uint32_t(topology.faces[f][std::size_t(k)]);
  return indices;
}

DrawIndices draw_indices(const MeshTopology& topology, std::span<const float> positions,
                         std::size_t proxy_triangles) {
  const auto t0 = std::chrono::steady_clock::now();
  DrawIndices d;
  const std::size_t nv = topology.order.size();
  {
    const std::vector<std::uint32_t> plain = plain_indices(topology);
    // meshopt keeps each triangle's corner order, so faces keep their facing.
    // Its FIFO variant: about 3x faster than the full optimiser (2.9 s on 1.1M
    // faces with other work on the machine), and llvmpipe's cache is a plain
    // index cache anyway.
    d.full.resize(plain.size());
    meshopt_optimizeVertexCacheFifo(d.full.data(), plain.data(), plain.size(), nv, 16);
  }  // the plain order freed before the proxy's temporaries
  d.cache_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (topology.faces.size() > proxy_triangles && positions.size() == 3 * nv) {
    const std::size_t stride = 3 * sizeof(float);
    std::vector<std::uint32_t> source;
    if (topology.faces.size() > 4 * proxy_triangles) {
      // On a mesh far above the target the sloppy (clustering) simplifier
      // first cuts it to 4x the target: meshopt_simplify alone took 7 s on
      // 1.1M faces, and would take minutes on 17M.
      source.resize(d.full.size());  // meshopt's worst case: as many indices as given
      const std::size_t n = meshopt_simplifySloppy(source.data(), d.full.data(), d.full.size(), positions.data(),
                                                   nv, stride, 3 * 4 * proxy_triangles, 0.01f, nullptr);
      source.resize(n);
      source.shrink_to_fit();
    } else {
      source = d.full;
    }
    // meshopt_simplify takes ~80 bytes per vertex of the vertex buffer it is
    // given: it gets only the vertices the cut mesh still uses (the proxy's
    // indices are mapped back to the full buffer's below).
    // Numbered in slot order, so the vertices keep their order.
    std::vector<std::uint32_t> used;  // compact index -> slot
    {
      std::vector<std::uint32_t> compact(nv, 0);
      for (std::uint32_t i : source) compact[i] = 1;
      for (std::size_t v = 0; v < nv; ++v)
        if (compact[v]) {
          compact[v] = std::uint32_t(used.size());
          used.push_back(std::uint32_t(v));
        }
      for (std::uint32_t& i : source) i = compact[i];
    }
    std::vector<float> xyz(3 * used.size());
    for (std::size_t i = 0; i < used.size(); ++i)
      for (std::size_t k = 0; k < 3; ++k) xyz[3 * i + k] = positions[3 * std::size_t(used[i]) + k];
    float error = 0;
    std::vector<std::uint32_t> simple(source.size());
    // Up to 2 % of the extent: loose enough to reach the target on a dense
    // scan; the proxy is only seen while the view moves.
    const std::size_t n = meshopt_simplify(simple.data(), source.data(), source.size(), xyz.data(), used.size(),
                                           stride, 3 * proxy_triangles, 0.02f, 0, &error);
    simple.resize(n);
    d.proxy.resize(n);
    meshopt_optimizeVertexCacheFifo(d.proxy.data(), simple.data(), n, used.size(), 16);
    for (std::uint32_t& i : d.proxy) i = used[i];
    d.proxy_error = error;
  }
  d.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return d;
}


}  // namespace bmd::viewer
