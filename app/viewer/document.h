// The document the viewer edits, without a window or GL: the mesh as loaded
// and two panes, A and B, each with its own method, parameters, result,
// render arrays and undo/redo history (A starts as the mesh as loaded, B as
// the bilateral filter: today's before | after). One pane is active: the
// panel, the keys and the pick act on it. The frame loop reads the document
// to draw; the workers (jobs.h) compute what it adopts. Unit-tested on its
// own in tests/test_document.cpp.
#pragma once

#include "history_codec.h"
#include "jobs.h"
#include "judge.h"
#include "memory_use.h"
#include "method.h"
#include "render_arrays.h"
#include "pane_id.h"

#include "core/filter/bilateral.h"
#include "core/filter/estimate.h"
#include "core/io/io.h"
#include "core/mesh.h"
#include "core/topology.h"

#include <cstddef>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

namespace bmd::viewer {

// Up to this many vertices the filter keeps its candidate lists after every
// step (at most ~18 MB); above, only for Play and for Run N of 8 steps or
// more, where they pay for themselves. At 557K vertices a single step that
// builds them took 1.8 s in the viewer where one searching afresh takes
// about 0.1 s in `bmd denoise`, and they held 178 bytes per vertex after it.
inline constexpr std::size_t kListsAlwaysUpTo = 100'000;

// One history entry: enough to restore a step instantly (no recomputation of
// the curvature, which is the slow part), packed losslessly
// (history_codec.h). The positions are the XOR of the entry's double bits
// against its neighbour towards the present: an undo entry against the state
// after it (the top one against the pane's current positions), a redo entry
// against the state before it. Undo and redo therefore move an entry's
// positions from one stack to the other unchanged, and restore the bits
// exactly.
struct Snapshot {
  PackedArray positions;  // 3 doubles per vertex, mesh order, XOR the neighbour state
  PackedArray curvature;  // signed mean curvature per slot (floats), as the render arrays hold it
  int iteration = 0;
  std::vector<MethodParams> steps;  // the method and parameters of each step that led here
  std::optional<MethodStepStats> stats;  // of the last of them
  // An entry of Flip orientation instead (no positions): undo and redo turn
  // the document's orientation round again.
  bool flip = false;
  // A step's entry whose positions are still being packed by its job
  // (Document::apply_step_undo fills them): undo waits for it.
  bool pending = false;
  std::size_t bytes() const {
    return positions.size_bytes() + curvature.size_bytes() + steps.size() * sizeof(MethodParams);
  }
};

// The budget of one pane's undo and redo history together. The newest
// entries are kept within both limits and nothing beyond them, even when a
// single entry is larger than the byte limit (then the pane has no history
// and says so: Document::history_dropped). Stated budget: 256 MB per pane,
// so both panes' history stays under 512 MB at any mesh size (60 bytes per
// vertex at 8.9M vertices); a packed entry of a filter step takes about
// 10-16 bytes per vertex.
struct HistoryBudget {
  std::size_t max_entries = 64;                  // undo steps
  std::size_t max_bytes = std::size_t(256) << 20;  // undo + redo entries (Snapshot::bytes)
};

// What changed since the viewer last took the changes: it uploads and
// recolours only that.
struct DocumentChanges {
  bool mesh = false;                 // a new mesh: topology, both sides, everything
  bool geometry[2] = {false, false};   // a pane's positions and normals (index: PaneId)
  bool curvature[2] = {false, false};  // a pane's curvature (colours follow)
  bool judged[2] = {false, false};     // a pane's judgement came in (its overlays may follow)
  bool any() const { return mesh || geometry[0] || geometry[1] || curvature[0] || curvature[1]; }
};

// A pane's best state so far, kept outside the undo budget so that it stays
// reachable after any number of steps. Its score is the stop rules' metric:
// theta (degrees) when the pane was judged against a reference, else the
// reference-free estimate (model units); a state scored by theta replaces
// one scored by the estimate, never the other way round.
struct PinnedBest {
  Snapshot state;  // positions XOR the mesh as loaded
  double score = 0;
  bool by_theta = false;
};

// One side of the A | B view.
// Meshes are shared copy-on-write: after a load, both panes' `current` is
// the document's mesh as loaded (one OpenMesh mesh for all three); a pane
// gets a mesh of its own when it first steps or restores a history entry,
// and the loaded one is never written. A step writes the pane's own mesh in
// place (Job::step), so a pane never holds a second mesh.
struct Pane {
  MethodParams method;
  // May be the document's original: read only then. Null while a step job
  // holds the pane's mesh (Document::step_mesh): nothing can read it then.
  std::shared_ptr<Mesh> current = std::make_shared<Mesh>();
  std::shared_ptr<MethodStepper> stepper;   // the methods' cached state, kept across steps
  // Shared like the meshes: the loaded mesh's arrays until the pane steps or
  // restores an entry (then its own, never written once shared).
  std::shared_ptr<VertexArrays> arrays = std::make_shared<VertexArrays>();
  int iteration = 0;
  std::deque<Snapshot> undo;
  std::vector<Snapshot> redo;
  std::size_t history_dropped = 0;  // entries dropped to stay within the budget since the load
  std::vector<MethodParams> steps;
  std::optional<MethodStepStats> last_stats;
  std::uint64_t positions_hash = 0, saved_hash = 0;
  bool saved_flipped = false;  // the document's orientation at the last save (or the load)
  int saved_iteration = -1;
  std::filesystem::path saved_path;
  // Judgements by iteration along the current branch (records[i].iteration
  // == i when iteration i was judged, -1 when not), and the per-face
  // overlays of the state whose positions hash is judged_hash.
  std::vector<IterationRecord> records;
  std::vector<std::uint8_t> intersecting_faces;
  std::vector<float> face_error_deg;
  std::uint64_t judged_hash = 0;
  bool judged_overlays = false;
  std::optional<PinnedBest> pinned;  // set by set_judgement, cleared with the judgements
};

// Why a pick left the parameters unchanged.
enum class PickOutcome { Applied, NoRadius, NoSigmaS };

class Document {
 public:
  // ---- the mesh
  // Adopts a loaded mesh: both panes start afresh from it (A as loaded, B
  // the bilateral filter with the defaults below), and B is active.
  void adopt(LoadResult&& r);
  bool has_mesh() const { return has_mesh_; }
  const std::filesystem::path& path() const { return path_; }
  const LoadReport& report() const { return report_; }
  const Mesh& original() const { return *original_; }
  // Whether pane `s` still shows the very mesh as loaded (shared, no copy of its own).
  bool shares_original(PaneId s) const {
    return (stepping(s) ? lent_[int(s)] : panes_[int(s)].current) == original_;
  }
  const MeshTopology& topology() const { return *topology_; }
  // Vertices and faces of every pane's mesh: a step changes positions only,
  // so these are the mesh as loaded's, readable while a step writes a pane.
  std::size_t n_vertices() const { return original_->n_vertices(); }
  std::size_t n_faces() const { return original_->n_faces(); }
  int slot_of(int vertex) const { return slot_of_[std::size_t(vertex)]; }
  double mean_edge() const { return mean_edge_; }
  // What lengths "in mean edges" are multiples of: the mean edge, or 1 (model
  // units) for a mesh without one.
  double edge_unit() const { return mean_edge_ > 0 ? mean_edge_ : 1.0; }
  double volume0() const { return volume0_; }  // of the mesh as loaded, in the file's orientation

  // ---- orientation (View > Flip orientation)
  // Whether every face counts as wound the other way round from the file.
  // No mesh is rewritten: each method's result is the same under n -> -n,
  // so the steps run on the faces as loaded, and the orientation shows
  // where it matters: the renderer's front faces, the sign of the mean
  // curvature (make_overlay) and the faces written on save and in "Copy as
  // command" (--flip-orientation).
  bool flipped() const { return flipped_; }
  // Turns the orientation round as an entry of the active pane's history
  // (undo turns it back); both panes then hold unsaved work.
  void flip_orientation();
  // The signed volume of the mesh as loaded in the document's orientation:
  // below 0, the faces seen from outside are back faces.
  double oriented_volume0() const { return flipped_ ? -volume0_ : volume0_; }
  // Whether the active pane's next undo (redo) is a Flip orientation entry.
  bool undo_is_flip() const { return !pane().undo.empty() && pane().undo.back().flip; }
  bool redo_is_flip() const { return !pane().redo.empty() && pane().redo.back().flip; }
  const Vec3& bbox_min() const { return bbox_min_; }
  const Vec3& bbox_max() const { return bbox_max_; }

  // ---- panes: A is PaneId::A (left), B is PaneId::B (right)
  PaneId active() const { return active_; }
  void set_active(PaneId s) { active_ = s; }
  const Pane& pane(PaneId s) const { return panes_[int(s)]; }
  const Pane& pane() const { return panes_[int(active_)]; }
  // Pane s's mesh; null while a step job holds it (stepping(s)).
  const Mesh* mesh(PaneId s) const { return panes_[int(s)].current.get(); }
  // The same, to keep alive off the frame loop (the evaluate and reference jobs).
  std::shared_ptr<const Mesh> shared_mesh(PaneId s) const { return panes_[int(s)].current; }
  const VertexArrays& arrays(PaneId s) const { return *panes_[int(s)].arrays; }
  // The same, to keep alive off the frame loop (the draw order's job); the
  // two panes' are the same object while both show the mesh as loaded.
  std::shared_ptr<const VertexArrays> shared_arrays(PaneId s) const { return panes_[int(s)].arrays; }
  const VertexArrays& before() const { return arrays(PaneId::A); }
  const VertexArrays& after() const { return arrays(PaneId::B); }
  // The panes trade places (method, parameters, result, history); the
  // active pane follows its content.
  void swap_panes();
  // The active pane's method and parameters copied to the other pane (its
  // result and history stay).
  void copy_parameters_to_other();

  // ---- parameters of the active pane (or of `s`): edited in place by the panel
  MethodParams& method(PaneId s) { return panes_[int(s)].method; }
  MethodParams& method() { return method(active_); }
  const MethodParams& method() const { return pane().method; }
  BilateralParams& params() { return method().bilateral; }
  const BilateralParams& params() const { return pane().method.bilateral; }
  // the core's default rule (resolve_params): σc = 1 mean edge, ρ = 2σc, σs = 0.35 mean edge,
  // for the active pane's bilateral parameters; every other method's own defaults.
  void default_parameters();
  void default_parameters(PaneId s);
  // False with the reason when the active pane's method cannot run a step.
  bool can_step(std::string& why) const;

  // ---- steps of the active pane: the worker gets these, the results come back in two parts
  int iteration() const { return pane().iteration; }
  int iteration(PaneId s) const { return panes_[int(s)].iteration; }
  // Lends the active pane's mesh to a step job, which writes it in place:
  // the pane's own mesh, or null while the pane still shows the mesh as
  // loaded (its first step: the job then copies original() off the frame
  // loop, 1.3 GB at 8.9M vertices). Until the step's geometry comes back
  // (apply_step_geometry) or end_step() says it failed, the pane has no
  // mesh: mesh(s) and shared_mesh(s) are null, and undo, redo, reset, save
  // and picks on it do nothing or say why.
  std::shared_ptr<Mesh> step_mesh();
  std::shared_ptr<const Mesh> shared_original() const { return original_; }
  // Whether a step job holds pane s's mesh (picks and overlays of that pane
  // wait; save() and estimate_on_face() on it throw InvalidArgument).
  bool stepping(PaneId s) const { return lent_[int(s)] != nullptr; }
  // Pane s's per-face crossing flags when they are of the positions it shows
  // (judged there, no step writing them); null otherwise.
  const std::vector<std::uint8_t>* crossing_faces(PaneId s) const;
  // The lent mesh back to pane s after a failed or cancelled step (the job
  // put its positions back); nothing when the geometry was adopted.
  void end_step(PaneId s);
  // After every message of a step's job is in: when an undo entry's
  // positions never came (the job failed after sending the geometry), pane
  // s's undo history is cleared, since each entry is stored against the
  // state after it; true when it was.
  bool drop_pending_undo(PaneId s);
  // Whether pane s waits for a step's undo entry (apply_step_undo): undo,
  // redo, reset and restore_pinned do nothing meanwhile.
  bool pending_undo(PaneId s) const;
  std::shared_ptr<const MeshTopology> shared_topology() const { return topology_; }
  std::shared_ptr<MethodStepper> stepper();
  // The step's new shape on pane `s` (the pane the step started on): the
  // previous state goes onto its undo history, its redo history is dropped.
  // The curvature of the new shape follows later.
  void apply_step_geometry(PaneId s, StepResult&& r);
  // The undo entry's positions, which the job packs after the geometry
  // (JobStepUndo): until then undo on pane s does nothing.
  void apply_step_undo(PaneId s, PackedArray&& before_packed);
  void apply_step_curvature(PaneId s, std::vector<float>&& curvature);
  const std::optional<MethodStepStats>& last_stats() const { return pane().last_stats; }
  // The method and parameters of every step from the mesh as loaded to the
  // active pane's current mesh (follows undo, redo and reset): what "Copy as
  // command" reproduces.
  const std::vector<MethodParams>& steps() const { return pane().steps; }
  // The last bilateral step moved some vertex by more than half of its ρ
  // (model units): a sign that σs is too large for this mesh (vertices
  // jumping across features). False for adaptive and other methods.
  bool last_step_too_large() const;

  // ---- history of the active pane: false when there is nothing to undo / redo / reset
  bool undo();
  bool redo();
  // Back to the mesh as loaded, as an undoable entry.
  bool reset();
  // The active pane's pinned best state (PinnedBest) made current, as an
  // undoable entry; false when none is pinned or it is the current state.
  bool restore_pinned();
  const std::optional<PinnedBest>& pinned(PaneId s) const { return panes_[int(s)].pinned; }
  std::size_t undo_depth() const { return pane().undo.size(); }
  std::size_t redo_depth() const { return pane().redo.size(); }
  std::size_t history_bytes() const;  // of the active pane: undo and redo entries
  // Entries the active pane dropped to stay within the budget (oldest first);
  // when the newest step's entry alone is over it, undo_depth() stays 0.
  std::size_t history_dropped() const { return pane().history_dropped; }
  const HistoryBudget& budget() const { return budget_; }  // per pane
  void set_budget(HistoryBudget b);

  // ---- saving the active pane's mesh
  std::uint64_t positions_hash() const { return pane().positions_hash; }
  // Either pane holds a result that is not saved, or the selection changed
  // since a PLY or a region file last held it.
  bool unsaved() const { return has_mesh_ && (unsaved(PaneId::A) || unsaved(PaneId::B) || selection_unsaved()); }
  bool selection_unsaved() const {
    return has_mesh_ && selection_version_ != saved_selection_version_ && selection_version_ != region_file_version_;
  }
  bool unsaved(PaneId s) const {
    const Pane& p = panes_[int(s)];
    return has_mesh_ && (p.positions_hash != p.saved_hash || p.saved_flipped != flipped_);
  }
  // The active pane's last save: its iteration and file (-1 and empty: never
  // saved since the mesh was opened).
  int saved_iteration() const { return pane().saved_iteration; }
  const std::filesystem::path& saved_path() const { return pane().saved_path; }
  // Writes the active pane's mesh (throws bmd::Error) with everything the
  // loaded file carries (attributes.h), its faces in the document's
  // orientation and the selection as the PLY vertex property `selected`
  // (another format's note says it is not written); that pane is then saved. `comment`:
  // header lines of the file (how it was made). Returns what the target
  // format could not hold (save_loss's line), if anything.
  std::vector<std::string> save(const std::filesystem::path& path, bool overwrite,
                                std::vector<std::string> comment = {});
  // What a save to `path` would not write of the loaded file (for the save
  // dialog, before saving); empty when it writes everything.
  std::string save_loss(const std::filesystem::path& path) const;
  const FileAttributes& attributes() const { return attributes_; }
  // The file's texture for drawing (null: the file has no texture
  // coordinates); it never changes with steps.
  const DrawTexture* texture() const { return texture_.get(); }

  // ---- picking (the paper's user-assisted selection)
  // The estimate around a point of a face of one pane's mesh (throws bmd::Error).
  EstimatedParams estimate_on_face(PaneId s, int face, const Vec3& barycentric, double radius) const;
  // On the active pane: σc = radius, σs = the estimate's, ρ = 2σc for the
  // bilateral filter; the spatial sigma (radius in mean edges) of Jones and
  // the normal filter; unchanged unless Applied.
  PickOutcome apply_pick(double radius, const EstimatedParams* estimate);
  // The smallest radius around `centre` (model units) that holds `k`
  // vertices of pane `s`'s surface: what a pick too small to reach any
  // vertex is offered instead. 0 when the mesh has fewer.
  double smallest_pick_radius(PaneId s, const Vec3& centre, std::size_t k = 8) const;
  // The same centred on vertex v (the --pick flag); throws InvalidArgument
  // naming the flags when v or the radius give no parameters.
  EstimatedParams pick_vertex(int v, double radius);

  // ---- judging: records per iteration, see Pane
  // Whether the pane's current state lacks its record (or, with `overlays`,
  // the per-face arrays of its current positions).
  bool needs_judgement(PaneId s, bool overlays) const;
  // Adopts a worker's judgement of pane `s` at `iteration` (ignored when the
  // pane has moved on meanwhile); pins the state when it scores best so far.
  void set_judgement(PaneId s, int iteration, std::uint64_t positions_hash, Judgement&& j);
  // Forget every judgement and pinned state (a new reference or probe makes them stale).
  void clear_judgements();
  // The records of pane `s` from iteration 0 to its current one, judged ones only.
  std::vector<IterationRecord> records(PaneId s) const;

  // ---- the region a step is kept to (core/region.h; document_region.cpp)
  // One selection for both panes, per vertex of the mesh as loaded (at load,
  // the file's PLY vertex property `selected`, if it has one). Painting
  // measures on pane `s`'s positions; `add` false removes.
  const std::vector<char>& selection() const { return selection_; }
  std::size_t selected_count() const;
  void paint_selection(PaneId s, const Vec3& centre, double radius, bool add);
  // Adds (or removes) these vertices of the mesh as loaded; returns how many changed.
  std::size_t select_vertices(const std::vector<int>& vertices, bool add);
  void clear_selection();
  void invert_selection();
  void grow_selection();    // by one ring of neighbours
  void shrink_selection();  // by one ring: vertices with an unselected neighbour leave
  void select_connected();  // every vertex connected to a selected one
  struct RegionSettings {
    bool enabled = false;       // steps are kept to the selection
    double border_edges = 2.0;  // soft border, mean edges
    bool protect = false;       // everything but the selection is filtered
  };
  RegionSettings& region_settings() { return region_; }
  const RegionSettings& region_settings() const { return region_; }
  // The selection as a region file (vertex indices and the vertex count),
  // which `bmd denoise --region` reads; from then on "Copy as command"
  // names it, until the selection changes. Throws bmd::Error.
  void save_region(const std::filesystem::path& path, bool overwrite);
  void load_region(const std::filesystem::path& path);
  const std::filesystem::path& region_file() const { return region_file_; }
  // What the active pane's next step runs with: method() and, when the
  // region is enabled, its RegionChoice. A step that continues the last
  // one (same method, settings and selection) shares its weights, as the
  // steps of one `bmd denoise` command do; a new one measures the border
  // on the pane's current positions, as the next command of the chain does.
  // Throws InvalidArgument for an enabled region with nothing selected.
  MethodParams step_params() const;
  // θ (degrees) over the faces with every corner selected and over those
  // with none, from pane `s`'s judged per-face errors (a collapsed face
  // counts 90 degrees); NaN while the pane's current state is not judged or
  // nothing is selected.
  std::pair<double, double> region_theta(PaneId s) const;
  // The reference-free estimate (reference_free.h) of pane s's current mesh
  // over the selection and over the rest, model units; NaN without a
  // selection or an estimator, and while a step writes the pane. Kept until
  // the pane's positions or the selection change.
  std::pair<double, double> region_estimate(PaneId s, const ReferenceFreeEstimator* estimator) const;

  // ---- memory (--benchmark and the README's table)
  // Every buffer the document holds, by what holds it (a mesh shared by
  // several holders counted once, under the first), in bytes.
  std::vector<BufferBytes> buffers() const;

  // What changed since the last call; the flags are then cleared.
  DocumentChanges take_changes();

 private:
  Pane& active_pane() { return panes_[int(active_)]; }
  void enforce_budget(Pane& p);
  void turn_orientation();  // the flag and what it changes, without a history entry
  // The pane's current mesh, made its own (not the original) to be written.
  Mesh& writable_current(Pane& p);
  // Makes a history entry the pane's current state; returns the entry that
  // leads back (its positions are the same delta, its curvature the pane's).
  Snapshot restore(PaneId s, Snapshot&& snap);

  bool has_mesh_ = false;
  std::filesystem::path path_;
  LoadReport report_;
  FileAttributes attributes_;
  std::shared_ptr<const DrawTexture> texture_;
  std::shared_ptr<Mesh> original_ = std::make_shared<Mesh>();  // as loaded, never written: Reset, and the panes until they change
  Pane panes_[2];
  // The meshes lent to step jobs, by pane (step_mesh): held here only to
  // give back on a failure; no accessor reaches them.
  std::shared_ptr<Mesh> lent_[2];
  PaneId active_ = PaneId::B;
  std::shared_ptr<const MeshTopology> topology_;  // adjacency of the loaded mesh, shared by all steps
  std::vector<int> slot_of_;              // mesh vertex -> slot of the render arrays
  std::shared_ptr<VertexArrays> loaded_arrays_ = std::make_shared<VertexArrays>();  // of the mesh as loaded (Reset), shared
  double mean_edge_ = 0;
  double volume0_ = 0;
  bool flipped_ = false;
  Vec3 bbox_min_{0, 0, 0}, bbox_max_{0, 0, 0};
  HistoryBudget budget_;
  DocumentChanges changes_;
  std::vector<char> selection_;  // per vertex of the mesh as loaded
  std::uint64_t selection_version_ = 0, region_file_version_ = ~std::uint64_t{0};
  std::uint64_t saved_selection_version_ = 0;  // the selection's version a PLY save (or the load) holds
  struct RegionEstimate {
    std::uint64_t positions_hash = 0, selection_version = ~std::uint64_t{0};
    const ReferenceFreeEstimator* estimator = nullptr;
    std::pair<double, double> value;
  };
  mutable RegionEstimate region_estimate_[2];  // per pane
  RegionSettings region_;
  std::filesystem::path region_file_;
};

}  // namespace bmd::viewer
