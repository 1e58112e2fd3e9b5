// The fast step (internal header, not installed): what BilateralFilter and
// bilateral_denoise (filter/bilateral.cpp) run. Model units; parameters
// already resolved (resolve_params: no zero sigmas).
#pragma once

#include "core/filter/bilateral.h"
#include "core/filter/lists.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace bmd::detail {

// What a filter keeps from step to step.
struct Workspace {
  // What the lists were built for.
  std::uint64_t topology_id = 0;
  double rho = 0;
  bool lists_valid = false;
  std::size_t misses = 0, centres = 0;  // last step: listed centres whose list failed, all centres
  std::vector<ListChunk> chunks;
  // Buffers reused from step to step (no page faults for fresh memory).
  std::vector<Scratch> scratch;
  std::vector<Vec3> p;  // positions in slot order (plus one spare entry)
  // One buffer, two roles: slot v's normal, which only v reads, and then v's
  // new position, which v writes once it has read its normal. Two buffers
  // would cost another pass of memory traffic per step.
  std::vector<Vec3> normal_then_position;
  std::size_t bytes() const {
    std::size_t b = (p.capacity() + normal_then_position.capacity()) * sizeof(Vec3) +
                    chunks.capacity() * sizeof(ListChunk);
    for (const auto& c : chunks) b += c.bytes();
    for (const auto& s : scratch) b += s.bytes();
    return b;
  }
};

// Throws InvalidArgument for out-of-range (resolved) parameters.
void validate(const BilateralParams& params);
// Throws InvalidArgument if `topology` was built for another mesh.
void check_topology(const Mesh& mesh, const MeshTopology& topology);

// Builds the candidate lists for `params` at the mesh's positions (if they
// are not current) and moves nothing.
void prepare_lists(const Mesh& mesh, const BilateralParams& params, const MeshTopology& topo, Workspace& ws,
                   const ProgressFn& progress);

// One step: every vertex's new position from the current ones, then all
// applied. `use_lists`: keep and read candidate lists in `ws`.
BilateralStats step(Mesh& mesh, const BilateralParams& params, const MeshTopology& topo, Workspace& ws,
                    bool use_lists, const ProgressFn& progress);

}  // namespace bmd::detail
