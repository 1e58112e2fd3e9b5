// The document the viewer edits, without a window or GL: the mesh as loaded
// and as filtered, the render arrays of both, the undo/redo history with its
// budget, the filter parameters and the pick that sets them. The frame loop
// reads it to draw; the workers (jobs.h) compute what it adopts. Unit-tested
// on its own in tests/test_document.cpp.
#pragma once

#include "jobs.h"
#include "render_arrays.h"
#include "slot.h"

#include "core/bilateral.h"
#include "core/estimate.h"
#include "core/io.h"
#include "core/mesh.h"
#include "core/topology.h"

#include <cstddef>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

namespace bmd::viewer {

// One history entry: enough to restore a step instantly (no recomputation of
// the curvature, which is the slow part).
struct Snapshot {
  std::vector<Vec3> positions;   // mesh order, as the mesh stores them
  std::vector<float> curvature;  // slot order, as the render arrays hold it
  int iteration = 0;
  std::vector<BilateralParams> steps;  // the parameters of each step that led here
  std::optional<BilateralStats> stats;  // of the last of them
  std::size_t bytes() const {
    return positions.size() * sizeof(Vec3) + curvature.size() * sizeof(float) + steps.size() * sizeof(BilateralParams);
  }
};

// The undo history keeps the newest entries within both limits (at least one).
struct HistoryBudget {
  std::size_t max_entries = 64;
  std::size_t max_bytes = std::size_t(512) << 20;
};

// What changed since the viewer last took the changes: it uploads and
// recolours only that.
struct DocumentChanges {
  bool mesh = false;             // a new mesh: topology, both sides, everything
  bool after_geometry = false;   // the "after" positions and normals
  bool after_curvature = false;  // the "after" curvature (colours follow)
  bool any() const { return mesh || after_geometry || after_curvature; }
};

// Why a pick left the parameters unchanged.
enum class PickOutcome { Applied, NoRadius, NoSigmaS };

class Document {
 public:
  // ---- the mesh
  // Adopts a loaded mesh: history, iteration and pick-derived parameters
  // start afresh (the parameters get the defaults below).
  void adopt(LoadResult&& r);
  bool has_mesh() const { return has_mesh_; }
  const std::filesystem::path& path() const { return path_; }
  const LoadReport& report() const { return report_; }
  const Mesh& original() const { return original_; }
  const Mesh& current() const { return *current_; }
  const Mesh& mesh(Slot s) const { return s == Slot::Before ? original_ : *current_; }
  const std::vector<std::uint32_t>& triangles() const { return triangles_; }
  // Render arrays of both sides, in the renderer's slot order (render_arrays.h).
  const VertexArrays& before() const { return before_; }
  const VertexArrays& after() const { return after_; }
  const MeshTopology& topology() const { return *topology_; }
  int slot_of(int vertex) const { return slot_of_[std::size_t(vertex)]; }
  double mean_edge() const { return mean_edge_; }
  const Vec3& bbox_min() const { return bbox_min_; }
  const Vec3& bbox_max() const { return bbox_max_; }

  // ---- parameters: edited in place by the panel
  BilateralParams params;
  // the core's default rule (resolve_params): σc = 1 mean edge, ρ = 2σc, σs = 0.35 mean edge
  // (enough neighbours to be stable), half of σc where that gives none.
  void default_parameters();
  // False with the reason when the parameters cannot run a step.
  bool can_step(std::string& why) const;

  // ---- steps: the worker gets these, the results come back in two parts
  int iteration() const { return iteration_; }
  std::shared_ptr<Mesh> work_mesh() const { return work_; }
  std::shared_ptr<const MeshTopology> shared_topology() const { return topology_; }
  std::shared_ptr<BilateralFilter> workspace() const { return workspace_; }
  // The step's new shape: the previous state goes onto the undo history, the
  // redo history is dropped. The curvature of the new shape follows later.
  void apply_step_geometry(StepResult&& r);
  void apply_step_curvature(std::vector<float>&& curvature);
  const std::optional<BilateralStats>& last_stats() const { return last_stats_; }
  // The parameters of every step from the mesh as loaded to the current one
  // (follows undo, redo and reset): what "Copy as command" reproduces.
  const std::vector<BilateralParams>& steps() const { return steps_; }
  // The last step moved some vertex by more than half of its ρ (model units):
  // a sign that σs is too large for this mesh (vertices jumping across
  // features), said in the panel. False for adaptive steps (ρ per vertex).
  bool last_step_too_large() const;

  // ---- history: false when there is nothing to undo / redo / reset
  bool undo();
  bool redo();
  // Back to the mesh as loaded, as an undoable entry.
  bool reset();
  std::size_t undo_depth() const { return undo_.size(); }
  std::size_t redo_depth() const { return redo_.size(); }
  std::size_t history_bytes() const;
  const HistoryBudget& budget() const { return budget_; }
  void set_budget(HistoryBudget b);

  // ---- saving
  std::uint64_t positions_hash() const { return positions_hash_; }
  bool unsaved() const { return has_mesh_ && positions_hash_ != saved_hash_; }
  // The last save of this mesh: its iteration and file (-1 and empty: never
  // saved since it was opened).
  int saved_iteration() const { return saved_iteration_; }
  const std::filesystem::path& saved_path() const { return saved_path_; }
  // Writes the current mesh (throws bmd::Error); the document is then saved.
  void save(const std::filesystem::path& path, bool overwrite);

  // ---- picking (the paper's user-assisted selection)
  // The estimate around a point of a face of one side's mesh (throws bmd::Error).
  EstimatedParams estimate_on_face(Slot s, int face, const Vec3& barycentric, double radius) const;
  // σc = radius, σs = the estimate's, ρ = 2σc; unchanged unless Applied.
  PickOutcome apply_pick(double radius, const EstimatedParams* estimate);
  // The same centred on vertex v (the --pick flag); throws InvalidArgument
  // naming the flags when v or the radius give no parameters.
  EstimatedParams pick_vertex(int v, double radius);

  // What changed since the last call; the flags are then cleared.
  DocumentChanges take_changes();

 private:
  Snapshot snapshot_current() const;
  void push_undo(Snapshot s);
  void restore(Snapshot&& s);

  bool has_mesh_ = false;
  std::filesystem::path path_;
  LoadReport report_;
  Mesh original_;  // as loaded: the "before" view and Reset
  // After `iteration_` steps. A step's mesh becomes current_ while its worker
  // still reads it for the curvature; the frame loop only writes current_
  // (undo, redo, reset, load) when no job runs.
  std::shared_ptr<Mesh> current_ = std::make_shared<Mesh>();
  // The next step's mesh (same connectivity), the two swapping after each
  // step; only a job touches it.
  std::shared_ptr<Mesh> work_;
  std::shared_ptr<const MeshTopology> topology_;  // adjacency of the loaded mesh, shared by all steps
  std::shared_ptr<BilateralFilter> workspace_;  // the filter's candidate lists, kept across steps
  std::vector<std::uint32_t> triangles_;  // mesh vertex indices, for picking
  std::vector<int> slot_of_;              // mesh vertex -> slot of the render arrays
  VertexArrays before_, after_;
  double mean_edge_ = 0;
  Vec3 bbox_min_{0, 0, 0}, bbox_max_{0, 0, 0};

  int iteration_ = 0;
  std::deque<Snapshot> undo_;
  std::vector<Snapshot> redo_;
  HistoryBudget budget_;
  std::optional<BilateralStats> last_stats_;
  std::uint64_t positions_hash_ = 0, saved_hash_ = 0;
  int saved_iteration_ = -1;
  std::filesystem::path saved_path_;
  std::vector<BilateralParams> steps_;
  DocumentChanges changes_;
};

}  // namespace bmd::viewer
